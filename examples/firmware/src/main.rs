//! fixel on emulated Cortex-M: renders the built-in scenes into a static
//! 320x240 Rgb565 framebuffer with a u16 depth buffer, full frame and in
//! 320x16 bands, and prints one line per scene and mode through semihosting:
//! `scene=NAME crc32=XXXXXXXX covered=N insns=N`.
//!
//! Instructions are counted with QEMU's `-icount shift=7`: every instruction
//! takes 2^7 ns of guest time and the CMSDK TIMER0 ticks at 25 MHz, so
//! instructions = ticks * 40 / 128.

#![no_std]
#![no_main]

use core::ptr::{read_volatile, write_volatile};
mod exit;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use embedded_graphics_core::pixelcolor::Rgb565;
use exit::fail;

use fixel::Framebuffer;
use fixel::mode::{FloatVertices, IntVertices, VertexPath};
use fixel::{Mesh, VertexCache, internal::vertex::VertexStage};
use fixel_scenes::frame::{self, Scenes, Summary};
use fixel_scenes::sphere_floor::SceneCaches;

const TIMER0: *mut u32 = 0x4000_0000 as *mut u32;

fn timer_start() {
    // SAFETY: CMSDK TIMER0 registers on mps2 boards: CTRL, VALUE, RELOAD.
    unsafe {
        write_volatile(TIMER0.add(2), u32::MAX);
        write_volatile(TIMER0.add(1), u32::MAX);
        write_volatile(TIMER0, 1);
    }
}

fn ticks() -> u32 {
    // SAFETY: reading the VALUE register of TIMER0.
    unsafe { read_volatile(TIMER0.add(1)) }
}

/// Prints the instructions the vertex stage `V` takes for every vertex of
/// sphere_floor, once each.
fn vertex_stage<V: VertexPath>(name: &str) {
    let sf = fixel_scenes::sphere_floor::SphereFloor::new();
    let mut n = 0u32;
    let t0 = ticks();
    if let (Ok(floor), Ok(sphere)) = (sf.floor.mesh(), sf.sphere.mesh()) {
        let mvp = sf.view_projection.mul(&sf.sphere_model);
        let meshes: [(Mesh<'_>, _); 2] = [(floor, sf.view_projection), (sphere, mvp)];
        for (mesh, m) in meshes {
            let mut cache = VertexCache::<64>::new();
            let mut stage = VertexStage::<V>::new(&mesh, &m, W, H, &mut cache);
            for i in 0..mesh.positions().len() {
                n += u32::from(stage.get(i as u16).win.is_some());
            }
        }
    }
    let t1 = ticks();
    hprintln!(
        "stage={} vertices=642 inside={} insns={}",
        name,
        n,
        insns(t0, t1)
    );
}

/// Instructions executed between two timer readings (the timer counts down).
fn insns(t0: u32, t1: u32) -> u64 {
    u64::from(t0.wrapping_sub(t1)) * 40 / 128
}

const W: usize = frame::WIDTH;
const H: usize = frame::HEIGHT;
const BAND: usize = 16;
const BLACK: Rgb565 = Rgb565::new(0, 0, 0);

static mut FB: [Rgb565; W * H] = [BLACK; W * H];
static mut DEPTH: [u16; W * H] = [0; W * H];
static mut BAND_FB: [Rgb565; W * BAND] = [BLACK; W * BAND];
static mut BAND_DEPTH: [u16; W * BAND] = [0; W * BAND];
/// Per-band triangle lists (not pixels): about 2.3 entries per triangle.
static mut BINS: [u16; 4096] = [0; 4096];
// The band draws' vertex caches: each vertex transformed once per frame.
static mut CACHES: SceneCaches = SceneCaches::new();

#[entry]
fn main() -> ! {
    timer_start();
    // SAFETY: main runs once and nothing else touches these buffers.
    let (fb_px, fb_depth, band_px, band_depth, bin_storage, caches) = unsafe {
        (
            &mut *core::ptr::addr_of_mut!(FB),
            &mut *core::ptr::addr_of_mut!(DEPTH),
            &mut *core::ptr::addr_of_mut!(BAND_FB),
            &mut *core::ptr::addr_of_mut!(BAND_DEPTH),
            &mut *core::ptr::addr_of_mut!(BINS),
            &mut *core::ptr::addr_of_mut!(CACHES),
        )
    };
    let t0 = ticks();
    let scenes = Scenes::new();
    let build = insns(t0, ticks());
    hprintln!("build_insns={}", build);
    // The vertex stage alone: transform, outcode and divide every vertex of
    // sphere_floor once (what a frame pays per vertex before any set-up),
    // in each vertex path.
    vertex_stage::<FloatVertices>("vertex");
    vertex_stage::<IntVertices>("vertex_int");
    for &scene in frame::SCENES {
        // Full frame: clear and render timed separately.
        let Ok(fb) = Framebuffer::new(&mut fb_px[..], W, H, W) else {
            fail("framebuffer")
        };
        let Ok(mut fb) = fb.with_depth(&mut fb_depth[..]) else {
            fail("depth buffer")
        };
        let t0 = ticks();
        fb.clear(BLACK);
        let t1 = ticks();
        bench_start();
        scenes.draw(scene, &mut fb);
        bench_stop();
        let t2 = ticks();
        let mut full = Summary::new();
        full.add(&fb_px[..], &fb_depth[..]);
        let full = full.finish();

        // Bands of 16 rows through one 320x16 buffer, triangles binned once.
        let mut band = Summary::new();
        let t3 = ticks();
        let Ok(bins) = scenes.bin(scene, &mut bin_storage[..], caches, BAND) else {
            fail("bins")
        };
        let mut band_insns = insns(t3, ticks());
        for y0 in (0..H).step_by(BAND) {
            let Ok(fb) = Framebuffer::band(&mut band_px[..], W, H, W, y0, BAND) else {
                fail("band")
            };
            let Ok(mut fb) = fb.with_depth(&mut band_depth[..]) else {
                fail("band depth")
            };
            fb.clear(BLACK);
            let t3 = ticks();
            scenes.draw_band(scene, &mut fb, &bins, caches);
            band_insns += insns(t3, ticks());
            band.add(&band_px[..], &band_depth[..]);
        }
        let band = band.finish();
        hprintln!(
            "scene={} crc32={:08X} covered={} insns={} clear_insns={} band16_insns={} band16_crc32={:08X}",
            scene.name(),
            full.crc,
            full.covered,
            insns(t1, t2),
            insns(t0, t1),
            band_insns,
            band.crc,
        );
        if band != full {
            fail("band16 frame differs from the full frame");
        }
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}

/// Start of a region for an instruction profiler (QEMU TCG plugin; one region per scene's
/// full-frame draw, numbered in the order of `SCENES`).
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn bench_start() {
    // Different bodies, so the two markers are never folded into one.
    core::hint::black_box(1u32);
}

/// End of the region started by [`bench_start`].
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn bench_stop() {
    core::hint::black_box(2u32);
}
