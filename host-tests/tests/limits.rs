//! The size cases: every bad size is an `Error` when a thing is made, and
//! nothing drawn can wrap a counter or write outside the declared
//! rectangle. (The same size checks on a 32-bit `usize` run in the
//! firmware's `limits` image under QEMU: examples/firmware/src/limits.rs.)

use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb565, RgbColor};
use fixel::material::volume::MAX_VOLUME_SIZE;
use fixel::material::{Texture, Volume};
use fixel::{
    Bins, Camera, DrawOptions, Error, Flat, Framebuffer, Mat4, Mesh, MeshBuf, Stats, draw,
};
use fixel::{DEPTH_FAR, MAX_SCREEN};

/// Case 1: `(rows - 1) * stride + width` overflowed, and a release build
/// accepted rows 0 and 2 aliasing the same 4 pixels.
#[test]
fn band_with_a_huge_stride_is_an_error() {
    let mut px = [Gray8::BLACK; 4];
    let r = Framebuffer::band(&mut px, 4, 3, 1 << 63, 0, 3);
    assert!(
        matches!(r, Err(Error::SliceTooShort { len: 4, .. })),
        "{r:?}"
    );
    for stride in [usize::MAX, usize::MAX / 2, (usize::MAX / 2) + 1, 1 << 62] {
        let r = Framebuffer::band(&mut px, 4, 3, stride, 0, 3);
        assert!(r.is_err(), "stride {stride}: {r:?}");
        let r = Framebuffer::new(&mut px, 4, 2, stride);
        assert!(r.is_err(), "stride {stride}: {r:?}");
    }
    // One row never needs the stride: any stride >= width is fine.
    assert!(Framebuffer::band(&mut px, 4, 3, usize::MAX, 1, 1).is_ok());
    // The 32-bit case (stride 2^31, 3 rows, 8 pixels), here on 64 bits.
    let mut px = [Gray8::BLACK; 8];
    let r = Framebuffer::band(&mut px, 4, 3, 1 << 31, 0, 3);
    assert_eq!(
        r.unwrap_err(),
        Error::SliceTooShort {
            len: 8,
            needed: (1 << 32) + 4
        }
    );
}

fn top_edge_triangle() -> ([[f32; 3]; 3], [[u16; 3]; 1]) {
    // In clip space: a triangle touching the top edge of the screen.
    (
        [[-0.5, 0.95, 0.0], [0.5, 0.95, 0.0], [0.0, 1.0, 0.0]],
        [[0, 1, 2]],
    )
}

/// Case 2: `height as i32 - 1` overflowed for `height = 2^31`, and any
/// width or height was accepted.
#[test]
fn bins_past_the_screen_limit_are_too_large() {
    let (pos, tri) = top_edge_triangle();
    let mesh = Mesh::new(&pos, &tri).unwrap();
    let opts = DrawOptions::default();
    let mut storage = [0u16; 64];
    let big = [1usize << 31, 100_000, MAX_SCREEN + 1, usize::MAX];
    for (w, h) in big
        .iter()
        .map(|&b| (320, b))
        .chain(big.iter().map(|&b| (b, 240)))
        .chain([(1 << 31, 1 << 31)])
    {
        let r = Bins::<16>::new(&mut storage, &mesh, &Mat4::IDENTITY, &opts, w, h, h.max(1));
        assert_eq!(
            r.unwrap_err(),
            Error::TooLarge { max: MAX_SCREEN },
            "{w}x{h}"
        );
    }
    // At the limit it works, and the triangle on the top edge is binned in band 0.
    let bins = Bins::<16>::new(
        &mut storage,
        &mesh,
        &Mat4::IDENTITY,
        &opts,
        MAX_SCREEN,
        MAX_SCREEN,
        MAX_SCREEN / 16,
    )
    .unwrap();
    assert_eq!(bins.band(0), &[0]);
    assert!((1..16).all(|k| bins.band(k).is_empty()));
}

/// Case 3: `Stats::pixels` was a u32; 260 full-screen triangles on
/// 4096 x 4096 are 260 * 2^24 pixels, more than 2^32.
#[test]
fn pixel_counter_does_not_wrap() {
    const N: usize = 260;
    let pos = [[-1.0f32, -1.0, 0.0], [3.0, -1.0, 0.0], [-1.0, 3.0, 0.0]];
    let tris = [[0u16, 1, 2]; N];
    let mesh = Mesh::new(&pos, &tris).unwrap();
    let mut px = vec![Gray8::BLACK; MAX_SCREEN * MAX_SCREEN];
    let mut fb = Framebuffer::new(&mut px, MAX_SCREEN, MAX_SCREEN, MAX_SCREEN).unwrap();
    let stats = draw(
        &mut fb,
        &mesh,
        &Mat4::IDENTITY,
        &Flat(Gray8::WHITE),
        &DrawOptions::default(),
    );
    let full = (MAX_SCREEN * MAX_SCREEN) as u64;
    assert_eq!(stats.pixels, N as u64 * full);
    assert!(stats.pixels > u64::from(u32::MAX));
    assert_eq!(stats.triangles, N as u64);
    // Sums of Stats saturate instead of wrapping.
    let mut sum = Stats {
        pixels: u64::MAX - 1,
        triangles: u64::MAX,
        ..Stats::default()
    };
    sum += stats;
    assert_eq!((sum.pixels, sum.triangles), (u64::MAX, u64::MAX));
}

/// Case 4: sizes are multiplied with checks (a wrapped product on a 32-bit
/// `usize` accepted 2 texels for a 4096^3 volume).
#[test]
fn size_products_are_checked() {
    let t = [Gray8::BLACK; 2];
    for (w, h, d) in [(4096, 4096, 4096), (4096, 4096, 256), (4096, 1, 4096)] {
        let r = Volume::new(&t, w, h, d);
        assert!(
            matches!(r, Err(Error::SliceTooShort { len: 2, .. })),
            "{r:?}"
        );
    }
    assert_eq!(
        Volume::new(&t, MAX_VOLUME_SIZE + 1, 1, 1).unwrap_err(),
        Error::TooLarge {
            max: MAX_VOLUME_SIZE
        }
    );
    assert!(Volume::new(&t, 2, 1, 1).is_ok());
    assert!(Texture::new(&t, 1 << 14, 1 << 14).is_err());
    // Builders: 65536 x 65536 grid cells is too many, not a wrapped count.
    let r = MeshBuf::<16, 16>::grid(u16::MAX, u16::MAX, [0.0; 2], [1.0; 2], 0.0, [1.0; 2]);
    assert!(matches!(r, Err(Error::Capacity { .. })), "{r:?}");
    let r = MeshBuf::<16, 16>::uv_sphere(u16::MAX, u16::MAX);
    assert!(matches!(r, Err(Error::Capacity { .. })), "{r:?}");
}

/// Case 5: a perspective whose entries overflow (or vanish) is an error,
/// never a matrix of inf or NaN that clips everything.
#[test]
fn perspective_out_of_range_is_an_error() {
    let bad = [
        (60.0, 1.0, 0.5, f32::MAX),
        (60.0, 1.0, 0.5, f32::MAX / 2.0 * 1.01),
        (60.0, 1.0, 1.0e30, 3.0e30),   // 2 far near overflows
        (1.0e-38, 1.0, 0.5, 100.0),    // cot(fovy / 2) overflows
        (1.0e-44, 1.0, 0.5, 100.0),    // subnormal fovy
        (60.0, 1.0e-39, 0.5, 100.0),   // f / aspect overflows
        (60.0, 1.0e-44, 0.5, 100.0),   // subnormal aspect
        (60.0, f32::MAX, 0.5, 100.0),  // f / aspect vanishes
        (60.0, 1.0, 1.0e-30, 1.0e-29), // 2 far near underflows
    ];
    for (fovy, aspect, near, far) in bad {
        let r = Mat4::perspective(fovy, aspect, near, far);
        assert!(r.is_err(), "{fovy} {aspect} {near} {far}: {r:?}");
        let c = Camera::look_at_perspective(
            [0.0, 0.0, 5.0],
            [0.0; 3],
            [0.0, 1.0, 0.0],
            fovy,
            aspect,
            near,
            far,
        );
        assert!(c.is_err());
    }
    // A sweep of extremes: whatever is Ok is finite.
    let vals = [
        0.0f32,
        -0.0,
        1.0e-45,
        1.0e-38,
        1.0e-30,
        1.0e-6,
        0.01,
        0.5,
        1.0,
        60.0,
        179.9999,
        1.0e6,
        1.0e30,
        f32::MAX / 2.0,
        f32::MAX,
        f32::INFINITY,
        f32::NAN,
    ];
    let mut ok = 0;
    for &fovy in &vals {
        for &aspect in &vals {
            for &near in &vals {
                for &far in &vals {
                    if let Ok(m) = Mat4::perspective(fovy, aspect, near, far) {
                        ok += 1;
                        assert!(
                            m.cols.iter().flatten().all(|v| v.is_finite()),
                            "{fovy} {aspect} {near} {far}: {m:?}"
                        );
                    }
                }
            }
        }
    }
    assert!(ok > 100, "{ok}");
}

/// Case 6: `clear` wrote the whole depth slice; only `width * rows` is the
/// band's.
#[test]
fn clear_writes_only_the_declared_rectangle() {
    let (w, rows, stride) = (5, 3, 7);
    let mut px = vec![Rgb565::BLUE; stride * rows + 4];
    let mut depth = vec![7u16; w * rows + 9];
    {
        let mut fb = Framebuffer::band(&mut px, w, 10, stride, 2, rows)
            .unwrap()
            .with_depth(&mut depth)
            .unwrap();
        fb.clear(Rgb565::RED);
    }
    assert!(depth[..w * rows].iter().all(|&d| d == DEPTH_FAR));
    assert!(depth[w * rows..].iter().all(|&d| d == 7));
    for (i, &p) in px.iter().enumerate() {
        let inside = i / stride < rows && i % stride < w;
        assert_eq!(p, if inside { Rgb565::RED } else { Rgb565::BLUE }, "{i}");
    }
}

/// Found by the fuzzer: `fmath::sin_cos(5e22)` was `(inf, inf)` (the
/// reduction by pi/2 leaves a huge remainder past 2^24), so
/// `Mat4::rotate_y` of a huge angle gave an infinite matrix.
#[test]
fn sin_cos_of_any_finite_value_is_bounded() {
    let mut x = 1.0f32;
    let mut n = 0;
    while x.is_finite() {
        for v in [
            x,
            -x,
            x * 1.37,
            -x * 0.71,
            f32::from_bits(x.to_bits() + 12_345),
        ] {
            if !v.is_finite() {
                continue;
            }
            let (s, c) = fixel::fmath::sin_cos(v);
            assert!(
                s.abs() <= 1.0 + 1e-6 && c.abs() <= 1.0 + 1e-6,
                "{v}: {s} {c}"
            );
            assert!((s * s + c * c - 1.0).abs() < 1e-5, "{v}: {s} {c}");
            n += 1;
        }
        x *= 1.9;
    }
    assert!(n > 500);
    for v in [f32::MAX, -f32::MAX, 4.98e22, 3.0e38] {
        let (s, c) = fixel::fmath::sin_cos(v);
        assert!(
            s.abs() <= 1.0 + 1e-6 && c.abs() <= 1.0 + 1e-6,
            "{v}: {s} {c}"
        );
    }
    let m = Mat4::rotate_y(4.98e22).mul(&Mat4::rotate_x(f32::MAX));
    assert!(m.cols.iter().flatten().all(|v| v.is_finite()), "{m:?}");
}

/// Found by the fuzzer: `fmath::sqrt` of a subnormal was 30 % off (the
/// bit-level first guess assumes a normal number).
#[test]
fn sqrt_is_within_an_ulp_everywhere() {
    let mut bits = 1u32;
    while bits < 0x7f80_0000 {
        let x = f32::from_bits(bits);
        let got = f64::from(fixel::fmath::sqrt(x));
        let want = f64::from(x).sqrt();
        let ulp = f64::from(f32::from_bits((want as f32).to_bits() + 1)) - f64::from(want as f32);
        assert!(
            (got - want).abs() <= ulp,
            "sqrt({x:e}) = {got:e}, want {want:e}"
        );
        bits = bits + 1 + bits / 997;
    }
}

/// Found by the fuzzer: `Mat4::look_at` with an eye near `f32::MAX`
/// returned `Ok` with an infinite translation.
#[test]
fn look_at_far_out_is_an_error() {
    let r = Mat4::look_at(
        [3.4028235e38, -1.6025982, 7.7626886e-35],
        [3.4028235e38, 0.07029247, -0.8630805],
        [3.2051427e17, -3.9793825, 2.6715274],
    );
    assert!(r.is_err(), "{r:?}");
    let big = [f32::MAX, 1.0e38, -3.0e38, 1.0e30, 1.0, 0.0];
    for &a in &big {
        for &b in &big {
            let r = Mat4::look_at([a, b, a], [b, a, 0.5], [0.0, 1.0, 0.0]);
            if let Ok(m) = r {
                assert!(m.cols.iter().flatten().all(|v| v.is_finite()), "{m:?}");
            }
        }
    }
}
