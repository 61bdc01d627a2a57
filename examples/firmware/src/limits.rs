//! Size checks on a 32-bit `usize`: the constructors whose size
//! arithmetic wrapped on thumbv7em, called with the sizes that broke them,
//! in a build with overflow checks and debug assertions on (profile
//! `limits`), so an unchecked product is a panic here and a wrong `Ok` a
//! failed check. Prints one line per failed check and
//! `limits: N passed, M failed`, then exits through semihosting with a
//! failing status if anything failed or panicked.
//!
//! ```text
//! cargo build --profile limits --bin limits      # thumbv7em-none-eabihf
//! qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none \
//!   -semihosting-config enable=on,target=native -kernel target/thumbv7em-none-eabihf/limits/limits
//! ```

#![no_std]
#![no_main]

mod exit;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use embedded_graphics_core::pixelcolor::{Gray8, GrayColor};

use fixel::material::{Texture, Volume};
use fixel::{Bins, DrawOptions, Error, Framebuffer, Mat4, Mesh, MeshBuf, Stats};
use fixel::{DEPTH_FAR, MAX_SCREEN};

struct Tally {
    passed: u32,
    failed: u32,
}

impl Tally {
    fn check(&mut self, what: &str, ok: bool) {
        if ok {
            self.passed += 1;
        } else {
            self.failed += 1;
            hprintln!("limits: FAILED {}", what);
        }
    }
}

#[entry]
fn main() -> ! {
    let mut t = Tally {
        passed: 0,
        failed: 0,
    };
    t.check("usize is 32 bits", usize::BITS == 32);

    // Case 1 and 4: (rows - 1) * stride + width wrapped to a length that fits.
    let mut px = [Gray8::BLACK; 8];
    for stride in [1usize << 31, (1 << 31) + 1, usize::MAX, usize::MAX / 2 + 1] {
        t.check(
            "band(len 4, width 4, huge stride, rows 3) is an error",
            Framebuffer::band(&mut px[..4], 4, 3, stride, 0, 3).is_err(),
        );
        t.check(
            "band(len 8, width 4, huge stride, rows 3) is an error",
            Framebuffer::band(&mut px, 4, 3, stride, 0, 3).is_err(),
        );
        t.check(
            "new(len 8, 4 x 2, huge stride) is an error",
            Framebuffer::new(&mut px, 4, 2, stride).is_err(),
        );
    }
    t.check(
        "band of one row ignores the stride",
        Framebuffer::band(&mut px[..4], 4, 3, usize::MAX, 2, 1).is_ok(),
    );
    t.check(
        "band(len 8, width 4, stride 4, rows 2) is fine",
        Framebuffer::band(&mut px, 4, 3, 4, 1, 2).is_ok(),
    );

    // Case 4: table sizes: 4096^3 and 4096 * 4096 * 256 (= 2^32) wrapped.
    let texels = [Gray8::BLACK; 2];
    for (w, h, d) in [(4096, 4096, 4096), (4096, 4096, 256), (4096, 256, 4096)] {
        t.check(
            "Volume::new(2 texels, w, h, d) is an error",
            matches!(
                Volume::new(&texels, w, h, d),
                Err(Error::SliceTooShort { len: 2, .. })
            ),
        );
    }
    t.check(
        "Volume::new(2 texels, 2, 1, 1) is fine",
        Volume::new(&texels, 2, 1, 1).is_ok(),
    );
    t.check(
        "Texture::new(2 texels, 16384, 16384) is an error",
        Texture::new(&texels, 1 << 14, 1 << 14).is_err(),
    );
    // Builders: 65536 x 65536 vertices is 2^32.
    t.check(
        "MeshBuf::grid(65535, 65535) is a capacity error",
        matches!(
            MeshBuf::<8, 8>::grid(u16::MAX, u16::MAX, [0.0; 2], [1.0; 2], 0.0, [1.0; 2]),
            Err(Error::Capacity { .. })
        ),
    );
    t.check(
        "MeshBuf::uv_sphere(65535, 65535) is a capacity error",
        matches!(
            MeshBuf::<8, 8>::uv_sphere(u16::MAX, u16::MAX),
            Err(Error::Capacity { .. })
        ),
    );

    // Case 2: Bins past the screen limit (height 2^31 overflowed an i32).
    let pos = [[-0.5f32, 0.95, 0.0], [0.5, 0.95, 0.0], [0.0, 1.0, 0.0]];
    let tri = [[0u16, 1, 2]];
    if let Ok(mesh) = Mesh::new(&pos, &tri) {
        let mut storage = [0u16; 16];
        let opts = DrawOptions::default();
        for (w, h) in [
            (320, 1usize << 31),
            (1 << 31, 240),
            (1 << 31, 1 << 31),
            (320, 100_000),
            (100_000, 240),
            (usize::MAX, usize::MAX),
        ] {
            let r = Bins::<16>::new(&mut storage, &mesh, &Mat4::IDENTITY, &opts, w, h, h);
            t.check(
                "Bins::new past MAX_SCREEN is TooLarge",
                r.err() == Some(Error::TooLarge { max: MAX_SCREEN }),
            );
        }
        let r = Bins::<16>::new(&mut storage, &mesh, &Mat4::IDENTITY, &opts, 320, 240, 16);
        t.check(
            "Bins::new with the top-edge triangle in band 0",
            r.map(|b| b.band(0) == [0]).unwrap_or(false),
        );
    } else {
        t.check("test mesh", false);
    }

    // Case 3: Stats sums saturate.
    let mut s = Stats {
        pixels: u64::MAX - 1,
        ..Stats::default()
    };
    s += Stats {
        pixels: 5,
        ..Stats::default()
    };
    t.check("Stats sums saturate", s.pixels == u64::MAX);

    // Case 5: perspective out of f32 range.
    for (fovy, aspect, near, far) in [
        (60.0, 1.0, 0.5, f32::MAX),
        (1.0e-38, 1.0, 0.5, 100.0),
        (60.0, 1.0e-39, 0.5, 100.0),
    ] {
        t.check(
            "Mat4::perspective out of range is an error",
            Mat4::perspective(fovy, aspect, near, far).is_err(),
        );
    }
    t.check(
        "Mat4::perspective ordinary is fine",
        Mat4::perspective(60.0, 1.0, 0.5, 100.0).is_ok(),
    );

    // Case 6: clear writes only width * rows of the depth slice.
    let mut px = [Gray8::new(1); 3 * 5];
    let mut depth = [7u16; 3 * 2 + 4];
    if let Ok(fb) = Framebuffer::band(&mut px, 3, 8, 5, 2, 2) {
        if let Ok(mut fb) = fb.with_depth(&mut depth) {
            fb.clear(Gray8::WHITE);
        }
    }
    t.check(
        "clear: depth of the band far, the rest untouched",
        depth[..6].iter().all(|&d| d == DEPTH_FAR) && depth[6..].iter().all(|&d| d == 7),
    );
    t.check(
        "clear: stride padding untouched",
        (0..15).all(|i| (px[i] == Gray8::WHITE) == (i % 5 < 3 && i / 5 < 2)),
    );

    // Helpers the fuzzer found unbounded.
    let (sn, cs) = fixel::fmath::sin_cos(f32::MAX);
    t.check(
        "sin_cos(f32::MAX) is bounded",
        sn.abs() <= 1.0 && cs.abs() <= 1.0,
    );
    let r = fixel::fmath::sqrt(core::hint::black_box(1.0e-40f32));
    t.check("sqrt of a subnormal", (r / 1.0e-20 - 1.0).abs() < 1.0e-5);

    hprintln!("limits: {} passed, {} failed", t.passed, t.failed);
    debug::exit(if t.failed == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {}
}
