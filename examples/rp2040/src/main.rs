//! fixel on a real board: an RP2040 (a Raspberry Pi Pico) drives an ST7789
//! 320 x 240 display over SPI through `mipidsi`, drawing a spinning
//! textured cube in 16-row bands. Each band is drawn into one small buffer
//! (320 x 16 Rgb565 and its depth, 20 KiB in all) and sent with one window
//! write (`Framebuffer::flush_to`, a single `fill_contiguous`); the
//! triangles are binned once per frame, so each band walks only its own.
//!
//! Wiring (SPI0): GPIO18 SCK, GPIO19 MOSI (SDA), GPIO17 CS, GPIO16 DC,
//! GPIO20 RESET; backlight to 3V3. Build with `cargo build --release` in
//! this directory (thumbv6m-none-eabi, see `.cargo/config.toml`) and flash
//! the ELF with `elf2uf2-rs` or a debug probe.
//!
//! fixel's 32-bit divisions (the row walk's edge quotients, about 2,100 per
//! frame of the benchmark scene) run on the RP2040's SIO divider with no
//! code here: `rp2040-hal`, with its default features, defines the EABI's
//! division helpers as its SIO routines. The quotient is the exact one
//! either way, so the frame's bits are those of the host and of any other
//! core. `bash check-divider.sh` checks this image for it (CI runs it).

#![no_std]
#![no_main]

use embedded_hal::delay::DelayNs;
use embedded_hal::spi::MODE_0;
use embedded_hal_bus::spi::ExclusiveDevice;
use fixel::VertexCache;
use fixel::draw_binned_cached;
use fixel::material::{Texture, Unfiltered};
use fixel::mode::{DepthTest, IntVertices, Span16};
use fixel::pixelcolor::{Rgb565, RgbColor};
use fixel::{Bins, Camera, Cull, DrawOptions, Framebuffer, Mat4, MeshBuf};
use mipidsi::interface::SpiInterface;
use mipidsi::models::ST7789;
use mipidsi::options::{ColorInversion, Orientation, Rotation};
use panic_halt as _;
use rp2040_hal::fugit::RateExtU32;
use rp2040_hal::{self as hal, Clock, pac};

/// The second-stage bootloader for the Pico's W25Q080 flash.
#[unsafe(link_section = ".boot2")]
#[used]
pub static BOOT2: [u8; 256] = rp2040_boot2::BOOT_LOADER_W25Q080;

/// The Pico's crystal.
const XTAL_HZ: u32 = 12_000_000;
/// Screen size (landscape).
const W: usize = 320;
/// Screen height.
const H: usize = 240;
/// Rows per band.
const BAND: usize = 16;
/// Bands per frame.
const BANDS: usize = H.div_ceil(BAND);
/// Texture side.
const TEX: usize = 32;

/// A 32 x 32 texture made by the compiler: a checker of 8 x 8 squares,
/// orange and blue, with a white border, so the spin and the perspective
/// are easy to see.
static TEXELS: [Rgb565; TEX * TEX] = {
    let mut t = [Rgb565::new(0, 0, 0); TEX * TEX];
    let mut i = 0;
    while i < TEX * TEX {
        let (x, y) = (i % TEX, i / TEX);
        t[i] = if x == 0 || y == 0 || x == TEX - 1 || y == TEX - 1 {
            Rgb565::new(31, 63, 31)
        } else if ((x / 8) + (y / 8)) % 2 == 0 {
            Rgb565::new(31, 40, 0)
        } else {
            Rgb565::new(2, 16, 24)
        };
        i += 1;
    }
    t
};

#[hal::entry]
fn main() -> ! {
    // Nothing below can fail on this board once it has started; if it
    // does, stop here (no panic, no unwrap).
    let _ = run();
    loop {
        cortex_m::asm::wfi();
    }
}

/// Sets up the board and draws frames forever; `Err(())` if a peripheral
/// or the display could not be set up.
fn run() -> Result<(), ()> {
    let mut pac = pac::Peripherals::take().ok_or(())?;
    let mut watchdog = hal::Watchdog::new(pac.WATCHDOG);
    let clocks = hal::clocks::init_clocks_and_plls(
        XTAL_HZ,
        pac.XOSC,
        pac.CLOCKS,
        pac.PLL_SYS,
        pac.PLL_USB,
        &mut pac.RESETS,
        &mut watchdog,
    )
    .map_err(|_| ())?;
    let sio = hal::Sio::new(pac.SIO);
    let pins = hal::gpio::Pins::new(
        pac.IO_BANK0,
        pac.PADS_BANK0,
        sio.gpio_bank0,
        &mut pac.RESETS,
    );
    let sck = pins.gpio18.into_function::<hal::gpio::FunctionSpi>();
    let mosi = pins.gpio19.into_function::<hal::gpio::FunctionSpi>();
    let cs = pins.gpio17.into_push_pull_output();
    let dc = pins.gpio16.into_push_pull_output();
    let rst = pins.gpio20.into_push_pull_output();
    let spi = hal::spi::Spi::<_, _, _, 8>::new(pac.SPI0, (mosi, sck)).init(
        &mut pac.RESETS,
        clocks.peripheral_clock.freq(),
        62_500_000u32.Hz(),
        MODE_0,
    );
    let mut timer = hal::Timer::new(pac.TIMER, &mut pac.RESETS, &clocks);
    let device = ExclusiveDevice::new(spi, cs, timer).map_err(|_| ())?;
    let mut spi_buffer = [0u8; 512];
    let interface = SpiInterface::new(device, dc, &mut spi_buffer);
    let mut display = mipidsi::Builder::new(ST7789, interface)
        .display_size(240, 320)
        .orientation(Orientation::new().rotate(Rotation::Deg90))
        .invert_colors(ColorInversion::Inverted)
        .reset_pin(rst)
        .init(&mut timer)
        .map_err(|_| ())?;

    let cube = MeshBuf::<24, 12>::cube().map_err(|_| ())?;
    let mesh = cube.mesh().map_err(|_| ())?;
    let camera = Camera::look_at_perspective(
        [0.0, 1.6, 3.2],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        60.0,
        W as f32 / H as f32,
        0.5,
        20.0,
    )
    .map_err(|_| ())?;
    let shader = Unfiltered::new(Texture::new(&TEXELS, TEX, TEX).map_err(|_| ())?.into());
    // The mode, the depth test and the vertex stage fixed by type: only that
    // path is linked. The RP2040's Cortex-M0+ has no FPU, so the vertex
    // stage runs in integers (`IntVertices`, no soft-float call per vertex).
    let opts = DrawOptions {
        interp: Span16,
        cull: Cull::Back,
        depth: DepthTest,
        vertices: IntVertices,
    };
    // The post-transform cache (32 entries, 1.3 KB: the cube has 24 vertices),
    // kept here rather than on the stack of every draw.
    let mut cache = VertexCache::<32>::new();

    // One band buffer and its depth: 320 x 16 x (2 + 2) bytes.
    let mut pixels = [Rgb565::BLACK; W * BAND];
    let mut depth = [0u16; W * BAND];
    let mut bin_storage = [0u16; 12 * BANDS];
    let mut angle = 0.0f32;
    loop {
        let mvp = camera
            .view_projection()
            .mul(&Mat4::rotate_y(angle))
            .mul(&Mat4::rotate_x(0.5 * angle));
        let bins = Bins::<'_, BANDS>::new_cached(
            &mut bin_storage,
            &mut cache,
            &mesh,
            &mvp,
            &opts,
            W,
            H,
            BAND,
        )
        .map_err(|_| ())?;
        for band in 0..BANDS {
            let y0 = band * BAND;
            let rows = BAND.min(H - y0);
            let mut fb = Framebuffer::band(&mut pixels[..W * rows], W, H, W, y0, rows)
                .and_then(|fb| fb.with_depth(&mut depth[..W * rows]))
                .map_err(|_| ())?;
            fb.clear(Rgb565::BLACK);
            draw_binned_cached(&mut fb, &mut cache, &mesh, &mvp, &shader, &opts, &bins);
            // One window write for the whole band.
            fb.flush_to(&mut display).map_err(|_| ())?;
        }
        angle += 0.05;
        if angle > core::f32::consts::TAU {
            angle -= core::f32::consts::TAU;
        }
        timer.delay_ms(1);
    }
}
