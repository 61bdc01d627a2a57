//! The smallest useful fixel firmware: `sphere_floor` with one shader
//! (`Unfiltered` nearest), 16-pixel perspective spans and a `u16` depth
//! buffer, nothing else linked, with the vertex path a firmware author
//! would pick: `FloatVertices` on cores with an FPU, `IntVertices` on
//! cores without. It prints one line through semihosting,
//! `scene=sphere_floor_nearest_span16[_int] crc32=... covered=... insns=... stack_peak=...`,
//! and CI holds fixel's share of its `.text` and its `stack_peak` to the
//! budgets of the README (16 KB and 2 KB).
//!
//! `stack_peak` is measured by painting: the stack below this function's
//! frame is filled with a pattern before the draw, and after it the lowest
//! word that changed gives the deepest the draw went.

#![no_std]
#![no_main]

use core::ptr::{read_volatile, write_volatile};
mod exit;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use embedded_graphics_core::pixelcolor::Rgb565;
use exit::fail;

use fixel::VertexCache;
use fixel::material::{Texture, Unfiltered};
use fixel::mode::{DepthTest, Span16};
use fixel::{Cull, DrawOptions, Framebuffer, Mat4, Mesh, Stats, draw_cached};
use fixel_scenes::frame::Summary;
use fixel_scenes::sphere_floor::{HEIGHT, SphereFloor, TEX, TEXTURE, WIDTH};

const TIMER0: *mut u32 = 0x4000_0000 as *mut u32;
const BLACK: Rgb565 = Rgb565::new(0, 0, 0);
/// How far below the caller's frame the stack is painted.
const PAINT: usize = 16 * 1024;
const PATTERN: u32 = 0x5AA5_C33C;

static mut FB: [Rgb565; WIDTH * HEIGHT] = [BLACK; WIDTH * HEIGHT];
static mut DEPTH: [u16; WIDTH * HEIGHT] = [0; WIDTH * HEIGHT];
/// The post-transform cache, in static RAM rather than on the stack.
static mut CACHE: VertexCache<64> = VertexCache::new();

/// The vertex path: `f32` through the FPU where there is one, integers
/// where floats would be library calls.
#[cfg(target_abi = "eabihf")]
type Vertices = fixel::mode::FloatVertices;
#[cfg(not(target_abi = "eabihf"))]
type Vertices = fixel::mode::IntVertices;
/// The scene line the host prints for this path (`fixel-sim crc`).
const SCENE: &str = if cfg!(target_abi = "eabihf") {
    "sphere_floor_nearest_span16"
} else {
    "sphere_floor_nearest_span16_int"
};

fn ticks() -> u32 {
    // SAFETY: reading the VALUE register of the CMSDK TIMER0 of mps2 boards.
    unsafe { read_volatile(TIMER0.add(1)) }
}

/// Fills `PAINT` bytes of stack below `top` with the pattern.
#[inline(never)]
fn paint(top: usize) {
    // Stay clear of this function's own frame, which lies just below `top`.
    let here = cortex_m::register::msp::read() as usize - 64;
    let mut a = (top - PAINT) & !3;
    while a < here {
        // SAFETY: unused stack below the current frame; nothing else runs.
        unsafe { write_volatile(a as *mut u32, PATTERN) };
        a += 4;
    }
}

/// Bytes below `top` that were written since [`paint`].
#[inline(never)]
fn used(top: usize) -> usize {
    let mut a = (top - PAINT) & !3;
    // SAFETY: the same painted words; reading them has no effect.
    while a < top && unsafe { read_volatile(a as *const u32) } == PATTERN {
        a += 4;
    }
    top - a
}

/// The scene's two draws (as `SphereFloor::draw` makes them), with the
/// mode fixed by type and the caller's vertex cache. Out of line, so that
/// the painted stack measures the draws and nothing the caller prepared.
#[inline(never)]
fn draw(
    fb: &mut Framebuffer<'_, Rgb565>,
    cache: &mut VertexCache<64>,
    meshes: &[(Mesh<'_>, Mat4); 2],
    shader: &Unfiltered<'_, Rgb565>,
) -> Stats {
    let opts = DrawOptions {
        interp: Span16,
        cull: Cull::Back,
        depth: DepthTest,
        vertices: Vertices::default(),
    };
    let mut stats = Stats::default();
    for (mesh, mvp) in meshes {
        stats += draw_cached(fb, cache, mesh, mvp, shader, &opts);
    }
    stats
}

#[entry]
fn main() -> ! {
    // SAFETY: CMSDK TIMER0 registers: RELOAD, VALUE, CTRL (enable).
    unsafe {
        write_volatile(TIMER0.add(2), u32::MAX);
        write_volatile(TIMER0.add(1), u32::MAX);
        write_volatile(TIMER0, 1);
    }
    // SAFETY: main runs once and nothing else touches these statics.
    let (px, depth, cache) = unsafe {
        (
            &mut *core::ptr::addr_of_mut!(FB),
            &mut *core::ptr::addr_of_mut!(DEPTH),
            &mut *core::ptr::addr_of_mut!(CACHE),
        )
    };
    let sf = SphereFloor::new();
    let (Ok(floor), Ok(sphere), Ok(tex)) = (
        sf.floor.mesh(),
        sf.sphere.mesh(),
        Texture::new(&TEXTURE[..], TEX, TEX),
    ) else {
        fail("scene")
    };
    let meshes = [
        (floor, sf.view_projection),
        (sphere, sf.view_projection.mul(&sf.sphere_model)),
    ];
    let shader = Unfiltered::new(tex.into());
    let Ok(fb) = Framebuffer::new(&mut px[..], WIDTH, HEIGHT, WIDTH) else {
        fail("framebuffer")
    };
    let Ok(mut fb) = fb.with_depth(&mut depth[..]) else {
        fail("depth buffer")
    };
    fb.clear(BLACK);
    let top = cortex_m::register::msp::read() as usize;
    paint(top);
    let t0 = ticks();
    let stats = core::hint::black_box(draw(&mut fb, cache, &meshes, &shader));
    let t1 = ticks();
    let peak = used(top);
    let mut s = Summary::new();
    s.add(&px[..], &depth[..]);
    let s = s.finish();
    hprintln!(
        "scene={} crc32={:08X} covered={} insns={} stack_peak={} triangles={}",
        SCENE,
        s.crc,
        s.covered,
        u64::from(t0.wrapping_sub(t1)) * 40 / 128,
        peak,
        stats.triangles,
    );
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}
