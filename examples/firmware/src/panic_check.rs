//! Link-time panic check: the same rendering entry points as the firmware,
//! with a panic handler that calls a symbol no library defines. If any panic
//! path survives in `Scenes::new`, `Framebuffer::{new, band, with_depth,
//! clear}` or `fixel::draw` (through `Scenes::draw`, every scene and mode),
//! the link fails with an undefined reference to `fixel_panic_path_left`.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use embedded_graphics_core::pixelcolor::Rgb565;
use fixel::Framebuffer;
use fixel_scenes::frame::{self, Scenes};

const W: usize = frame::WIDTH;
const H: usize = frame::HEIGHT;
const BAND: usize = 16;
const BLACK: Rgb565 = Rgb565::new(0, 0, 0);
static mut BAND_FB: [Rgb565; W * BAND] = [BLACK; W * BAND];
static mut BAND_DEPTH: [u16; W * BAND] = [0; W * BAND];

#[entry]
fn main() -> ! {
    // SAFETY: main runs once and nothing else touches these buffers.
    let (px, depth) = unsafe {
        (
            &mut *core::ptr::addr_of_mut!(BAND_FB),
            &mut *core::ptr::addr_of_mut!(BAND_DEPTH),
        )
    };
    let scenes = Scenes::new();
    let mut sum = 0u64;
    for &scene in frame::SCENES {
        for y0 in (0..H).step_by(BAND) {
            if let Ok(fb) = Framebuffer::band(&mut px[..], W, H, W, y0, BAND) {
                if let Ok(mut fb) = fb.with_depth(&mut depth[..]) {
                    fb.clear(BLACK);
                    sum = sum.wrapping_add(scenes.draw(scene, &mut fb).pixels);
                }
            }
        }
    }
    debug::exit(if sum > 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {}
}

unsafe extern "C" {
    fn fixel_panic_path_left() -> !;
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: never defined; referencing it makes the link fail if this is reachable.
    unsafe { fixel_panic_path_left() }
}
