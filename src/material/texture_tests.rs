//! Tests of the 2-D textures: wraps, filters, samplers and shaders.

extern crate std;
use super::*;
use crate::material::wrap::Axis;
use crate::{Corner, Shader};
use std::vec::Vec;

pub(crate) use crate::tests::Rng;

fn random_texels(n: usize, seed: u32) -> Vec<Rgb888> {
    let mut r = Rng(u64::from(seed));
    (0..n)
        .map(|_| {
            let x = r.next();
            Rgb888::new(x as u8, (x >> 8) as u8, (x >> 16) as u8)
        })
        .collect()
}

fn corner(uv: [f32; 2]) -> Corner {
    Corner {
        position: [0.0; 3],
        uv,
        color: [255; 3],
    }
}

/// Conventions §5 wrap, on an integer index.
fn wrap_ref(i: i64, n: i64, w: Wrap) -> i64 {
    match w {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m >= n { 2 * n - 1 - m } else { m }
        }
    }
}

/// Conventions §5 in f64: filter at (u, v); `hermite` picks the weights.
fn filter_ref(
    t: &[Rgb888],
    n: [i64; 2],
    wr: [Wrap; 2],
    uv: [f64; 2],
    hermite: bool,
    centre: bool,
) -> [f64; 3] {
    let sh = if centre { 0.5 } else { 0.0 };
    let s = uv[0] * n[0] as f64 - sh;
    let tt = uv[1] * n[1] as f64 - sh;
    let (i, j) = (s.floor(), tt.floor());
    let (mut f, mut g) = (s - i, tt - j);
    if hermite {
        f = 3.0 * f * f - 2.0 * f * f * f;
        g = 3.0 * g * g - 2.0 * g * g * g;
    }
    let at = |di: i64, dj: i64| {
        let x = wrap_ref(i as i64 + di, n[0], wr[0]);
        let y = wrap_ref(j as i64 + dj, n[1], wr[1]);
        t[(y * n[0] + x) as usize].rgb().map(f64::from)
    };
    let (c00, c10, c01, c11) = (at(0, 0), at(1, 0), at(0, 1), at(1, 1));
    core::array::from_fn(|k| {
        (1.0 - f) * (1.0 - g) * c00[k]
            + f * (1.0 - g) * c10[k]
            + (1.0 - f) * g * c01[k]
            + f * g * c11[k]
    })
}

#[test]
fn wraps_match_reference() {
    for n in [1u32, 2, 3, 5, 8, 100, 256, 1000, 4096, 16384] {
        for w in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            let a = Axis::new(n, w);
            let mut r = Rng(u64::from(n) + 7);
            let check = |i: i32| {
                assert_eq!(
                    i64::from(a.wrap(i)),
                    wrap_ref(i.into(), n.into(), w),
                    "n {n} {w:?} i {i}"
                );
            };
            for i in -70000..70000 {
                check(i);
            }
            for _ in 0..20000 {
                check((r.next() as i32) >> 12);
            }
            check(-(1 << 20));
            check((1 << 20) - 1);
        }
    }
}

#[test]
fn size_errors() {
    let t = [Gray8::new(1); 12];
    assert_eq!(Texture::new(&t, 0, 1).unwrap_err(), Error::ZeroSize);
    assert_eq!(Texture::new(&t, 1, 0).unwrap_err(), Error::ZeroSize);
    assert_eq!(
        Texture::new(&t, 4, 4).unwrap_err(),
        Error::SliceTooShort {
            len: 12,
            needed: 16
        }
    );
    assert_eq!(
        Texture::new(&t, MAX_TEXTURE_SIZE + 1, 1).unwrap_err(),
        Error::TooLarge {
            max: MAX_TEXTURE_SIZE
        }
    );
    assert!(Texture::new(&t, 3, 4).is_ok());
    assert!(Texture::<Gray8>::new(&[], 1, 1).is_err());
    assert!(Texture::new(&t, 3, 4).unwrap().texel(3, 0).is_none());
}

#[test]
fn nearest_is_one_texel() {
    // Every texel distinct: the result is exactly the texel named by the
    // reference index, for every wrap, at many positions incl. |u| ~ 2^15.
    for (w, h) in [(8usize, 4usize), (5, 3), (1, 1), (7, 16)] {
        let tex = random_texels(w * h, 99);
        let t: Vec<Rgb888> = (0..w * h)
            .map(|i| Rgb888::new(i as u8, (i >> 8) as u8, 7))
            .collect();
        let _ = tex;
        for wr in [
            [Wrap::Repeat, Wrap::Mirror],
            [Wrap::Clamp, Wrap::Repeat],
            [Wrap::Mirror, Wrap::Clamp],
        ] {
            let s = Sampler::new(Texture::new(&t, w, h).unwrap()).wrap(wr[0], wr[1]);
            let shader = Unfiltered::new(s);
            let mut r = Rng(5);
            for k in 0..4000 {
                let scale = if k % 2 == 0 { 4.0 } else { 65536.0 };
                let uv = [
                    ((r.unit() - 0.5) * scale) as f32,
                    ((r.unit() - 0.5) * scale) as f32,
                ];
                let v = shader.triangle(&[corner(uv); 3]);
                let got = shader.shade(&v[0]);
                let x = wrap_ref((uv[0] as f64 * w as f64).floor() as i64, w as i64, wr[0]);
                let y = wrap_ref((uv[1] as f64 * h as f64).floor() as i64, h as i64, wr[1]);
                assert_eq!(got, t[(y * w as i64 + x) as usize], "uv {uv:?}");
                let f = Textured::<_, Nearest, Rgb888>::new(s);
                assert_eq!(f.shade(&f.triangle(&[corner(uv); 3])[0]), got);
            }
        }
    }
}

fn accuracy<F: Filter>(hermite: bool) -> f64 {
    let mut worst: f64 = 0.0;
    for (w, h, seed) in [
        (16usize, 8usize, 1u32),
        (5, 7, 2),
        (64, 64, 3),
        (3, 1, 4),
        (1000, 3, 5),
    ] {
        let t = random_texels(w * h, seed);
        for wr in [
            [Wrap::Repeat, Wrap::Repeat],
            [Wrap::Clamp, Wrap::Mirror],
            [Wrap::Mirror, Wrap::Repeat],
        ] {
            for origin in [Origin::Centre, Origin::Corner] {
                let s = Sampler::new(Texture::new(&t, w, h).unwrap())
                    .wrap(wr[0], wr[1])
                    .origin(origin);
                let shader = Textured::<_, F, Rgb888>::new(s);
                let mut r = Rng(u64::from(seed) * 31 + 1);
                for k in 0..3000 {
                    let scale = if k % 3 == 0 { 65536.0 } else { 3.0 };
                    let uv = [
                        ((r.unit() - 0.5) * scale) as f32,
                        ((r.unit() - 0.5) * scale) as f32,
                    ];
                    let got = shader.shade(&shader.triangle(&[corner(uv); 3])[0]).rgb();
                    let want = filter_ref(
                        &t,
                        [w as i64, h as i64],
                        wr,
                        [uv[0] as f64, uv[1] as f64],
                        hermite,
                        origin == Origin::Centre,
                    );
                    for c in 0..3 {
                        worst = worst.max((f64::from(got[c]) - want[c]).abs());
                    }
                }
            }
        }
    }
    worst
}

#[test]
fn bilinear_within_one_lsb_of_f64() {
    let e = accuracy::<Bilinear>(false);
    std::println!("bilinear max |fixed - f64| = {e:.4} LSB");
    assert!(e <= 1.0, "{e}");
}

#[test]
fn hermite_within_one_lsb_of_f64() {
    let e = accuracy::<Hermite>(true);
    std::println!("hermite max |fixed - f64| = {e:.4} LSB");
    assert!(e <= 1.0, "{e}");
}

fn within_used_texels<F: Filter>() {
    let (w, h) = (7usize, 5usize);
    let t = random_texels(w * h, 77);
    let s = Sampler::new(Texture::new(&t, w, h).unwrap()).wrap(Wrap::Mirror, Wrap::Repeat);
    let mut r = Rng(3);
    for _ in 0..20000 {
        let (sv, tv) = ((r.next() as i32) >> 8, (r.next() as i32) >> 8);
        let got = rgb888(s.filter::<F>(TexelCoord::from_bits(sv), TexelCoord::from_bits(tv))).rgb();
        let (i, j) = (sv >> 12, tv >> 12);
        let used = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]
            .map(|(x, y)| t[(s.v.wrap(y) as usize) * w + s.u.wrap(x) as usize].rgb());
        for c in 0..3 {
            let lo = used.iter().map(|u| u[c]).min().unwrap();
            let hi = used.iter().map(|u| u[c]).max().unwrap();
            assert!((lo..=hi).contains(&got[c]));
        }
    }
    // A constant texture gives that constant.
    let k = [Rgb888::new(3, 250, 129); 12];
    let s = Sampler::new(Texture::new(&k, 4, 3).unwrap());
    for _ in 0..5000 {
        let uv = [
            (r.unit() * 100.0 - 50.0) as f32,
            (r.unit() * 100.0 - 50.0) as f32,
        ];
        assert_eq!(s.sample::<F>(uv), k[0]);
    }
}

#[test]
fn bilinear_within_min_max() {
    within_used_texels::<Bilinear>();
}

#[test]
fn hermite_within_min_max() {
    within_used_texels::<Hermite>();
}

#[test]
fn hermite_weight_shape() {
    assert_eq!(Hermite::weight(0), 0);
    assert_eq!(Hermite::weight(ONE), ONE);
    assert_eq!(Hermite::weight(ONE / 2), ONE / 2);
    let mut worst: f64 = 0.0;
    for f in 0..=ONE {
        let x = f as f64 / ONE as f64;
        let want = 3.0 * x * x - 2.0 * x * x * x;
        worst = worst.max((Hermite::weight(f) as f64 / ONE as f64 - want).abs());
        if f > 0 {
            assert!(Hermite::weight(f) >= Hermite::weight(f - 1));
        }
    }
    assert!(worst <= 1.0 / 8192.0 + 1.0 / 65536.0, "{worst}");
}

#[test]
fn hermite_at_centre_and_c1() {
    let t: Vec<Gray8> = [0u8, 255, 40, 200, 90]
        .iter()
        .map(|&l| Gray8::new(l))
        .collect();
    let s = Sampler::new(Texture::new(&t, 5, 1).unwrap());
    // At every texel centre: that texel, exactly.
    for i in 0..5 {
        let uv = [(i as f32 + 0.5) / 5.0, 0.5];
        assert_eq!(s.sample::<Hermite>(uv), Rgb888::from(t[i]));
    }
    // Slopes (8.8 units per 2^-12 texel) just left and right of each
    // cell boundary (the texel centres, f = 0): Hermite's match (C1),
    // bilinear's jump by the difference of neighbouring texels.
    let value = |sv: i32, hermite: bool| {
        let (a, b) = (TexelCoord::from_bits(sv), TexelCoord::from_bits(0));
        f64::from(if hermite {
            s.filter::<Hermite>(a, b)[0]
        } else {
            s.filter::<Bilinear>(a, b)[0]
        })
    };
    let d = 64; // 1/64 texel
    for i in 0..5 {
        let b = (i as i32) << 12;
        let slope = |hermite: bool| {
            let left = (value(b, hermite) - value(b - d, hermite)) / d as f64;
            let right = (value(b + d, hermite) - value(b, hermite)) / d as f64;
            (left - right).abs()
        };
        let (h, l) = (slope(true), slope(false));
        let c = |k: usize| f64::from(t[k % 5].luma());
        let jump = ((c(i + 1) - c(i)) - (c(i) - c(i + 4))).abs() * 256.0 / 4096.0;
        assert!(h < 1.5, "hermite slope jump {h} at {i}");
        assert!(
            (l - jump).abs() < 0.5,
            "bilinear slope jump {l} at {i}, expected {jump}"
        );
        // Continuity of the value itself.
        assert!((value(b, true) - value(b - 1, true)).abs() <= 2.0);
    }
}

#[test]
fn repeat_exact_at_large_u() {
    let t = random_texels(16 * 4, 11);
    let s = Sampler::new(Texture::new(&t, 16, 4).unwrap());
    let mut r = Rng(8);
    for _ in 0..2000 {
        // 8 fractional bits: f + k is exact in f32 for |k| < 2^15.
        let f = (r.unit() * 256.0).floor() as f32 / 256.0;
        let v = (r.unit() * 256.0).floor() as f32 / 256.0;
        let k = (r.next() % 65536) as f32 - 32768.0;
        for filter in 0..2 {
            let (a, b) = if filter == 0 {
                (
                    s.sample::<Bilinear>([f, v]),
                    s.sample::<Bilinear>([f + k, v - k]),
                )
            } else {
                (
                    s.sample::<Hermite>([f, v]),
                    s.sample::<Hermite>([f + k, v - k]),
                )
            };
            assert_eq!(a, b, "u {f} + {k}");
        }
    }
    // A triangle spanning several periods far from 0 matches one near 0.
    let shader = Textured::<_, Bilinear, Rgb888>::new(s);
    let near = shader.triangle(&[
        corner([0.25, 0.0]),
        corner([3.25, 1.0]),
        corner([0.25, 2.0]),
    ]);
    let far = shader.triangle(&[
        corner([32000.25, 0.0]),
        corner([32003.25, 1.0]),
        corner([32000.25, 2.0]),
    ]);
    assert_eq!(near, far);
}

#[test]
fn modulation() {
    let t = random_texels(6, 21);
    let s = Sampler::new(Texture::new(&t, 3, 2).unwrap());
    let m = Modulated::<_, Bilinear, Rgb888>::new(s);
    let plain = Textured::<_, Bilinear, Rgb888>::new(s);
    let mut r = Rng(2);
    let mut worst: f64 = 0.0;
    for _ in 0..5000 {
        let uv = [r.unit() as f32 * 4.0, r.unit() as f32 * 4.0];
        let k = [r.next() as u8, r.next() as u8, r.next() as u8];
        let c = Corner {
            position: [0.0; 3],
            uv,
            color: k,
        };
        let got = m.shade(&m.triangle(&[c; 3])[0]).rgb();
        let want = filter_ref(
            &t,
            [3, 2],
            [Wrap::Repeat; 2],
            [uv[0] as f64, uv[1] as f64],
            false,
            true,
        );
        for ch in 0..3 {
            worst = worst.max((f64::from(got[ch]) - want[ch] * f64::from(k[ch]) / 255.0).abs());
        }
        // White leaves the texture unchanged.
        let w = corner(uv);
        assert_eq!(
            m.shade(&m.triangle(&[w; 3])[0]),
            plain.shade(&plain.triangle(&[w; 3])[0])
        );
    }
    std::println!("modulated bilinear max |fixed - f64| = {worst:.4} LSB");
    assert!(worst <= 1.0, "{worst}");
}

#[test]
fn no_panic_on_wild_input() {
    let t = random_texels(15, 1);
    for wr in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
        let s = Sampler::new(Texture::new(&t, 5, 3).unwrap()).wrap(wr, wr);
        let shader = Textured::<_, Hermite, Rgb888>::new(s);
        for x in [
            f32::NAN,
            f32::INFINITY,
            -f32::INFINITY,
            1e30,
            -1e30,
            f32::MAX,
            0.0,
        ] {
            let v = shader.triangle(&[corner([x, -x]), corner([0.0, x]), corner([x, 1.0])]);
            for c in v {
                let _ = shader.shade(&c);
            }
        }
        for v in [i32::MIN, i32::MAX, -1, 0] {
            let _ = shader.shade(&[v, v]);
            let _ = shader.shade(&[v, i32::MIN]);
        }
    }
}

/// The spread Rgb565 mean is the per-channel one, for the filters'
/// weights (every far-column and far-row weight pair on a grid, and
/// random ones) and for random weights summing to 4096 (fails if a field
/// reaches the next, or a channel is read from the wrong bits).
#[test]
fn rgb565_spread_mean_is_the_channels_mean() {
    use crate::material::sampler::bilinear_weights;
    let channels = |c: [u16; 4], w: [u32; 4]| {
        let c = c.map(|c| Rgb565::from(RawU16::new(c)));
        let m = |f: fn(&Rgb565) -> u8| mean4_channel(c.each_ref().map(f), w);
        Rgb565::new(m(Rgb565::r), m(Rgb565::g), m(Rgb565::b)).into_storage()
    };
    let mut r = Rng(0x05ee_d565);
    let mut checked = 0u32;
    let mut check = |w: [u32; 4], r: &mut Rng| {
        // The extreme texels and random ones.
        for c in [[0xFFFF; 4], [0; 4], [0xFFFF, 0, 0xFFFF, 0]]
            .into_iter()
            .chain((0..4).map(|_| [0; 4].map(|_| r.next() as u16)))
        {
            assert_eq!(mean4_565_spread(c, w), channels(c, w), "{c:x?} {w:?}");
            checked += 1;
        }
    };
    for fw in (0..=ONE).step_by(17).chain([ONE - 1, ONE]) {
        for gw in (0..=ONE).step_by(31).chain([ONE - 1, ONE]) {
            check(bilinear_weights(fw, gw), &mut r);
        }
    }
    for _ in 0..20_000 {
        let (a, b) = (r.next() as u32 % (ONE + 1), r.next() as u32 % (ONE + 1));
        let (lo, hi) = (a.min(b), a.max(b));
        let c = r.next() as u32 % (ONE - hi + 1);
        check([lo, hi - lo, c, ONE - hi - c], &mut r);
    }
    assert!(checked > 150_000, "{checked}");
}

/// What a shader's [`Shader::with_shade`] function gives at `vs`.
struct ShadeAll<'v>(&'v [[i32; 2]]);
impl<C> crate::ShadeBody<2, C> for ShadeAll<'_> {
    type Out = Vec<C>;
    fn call(self, shade: impl Fn(&[i32; 2]) -> C) -> Vec<C> {
        self.0.iter().map(shade).collect()
    }
}

/// The texture shaders' specialised shade functions (`Unfiltered`,
/// `Filtered` and `Textured` on the square power-of-two tables) give
/// `shade`'s colour, at random varyings
/// (any sign, any size) and at each tile's edges, for every table size
/// they specialise and for tables they do not (fails if a mask, a row
/// stride or a neighbour is off).
#[test]
fn with_shade_is_shade() {
    use crate::material::{Filtered, Hermite, Textured, Unfiltered};
    let mut r = Rng(0x5a5e_0001);
    let mut vs: Vec<[i32; 2]> = (0..4000)
        .map(|_| [r.next() as i32, r.next() as i32])
        .collect();
    vs.extend((0..4000).map(|_| [0; 2].map(|_| (r.next() as i32) >> 8)));
    for k in [-1i32, 0, 1, 255, 256, 4095, 4096] {
        for b in [0i32, 1 << 17, 1 << 19, -(1 << 19)] {
            vs.extend([[b + k, b - k], [b - k, k], [k << 12, b + (k << 12)]]);
        }
    }
    for (w, h) in [
        (32, 32),
        (64, 64),
        (128, 128),
        (256, 256),
        (64, 32),
        (16, 16),
        (24, 24),
    ] {
        let texels: Vec<Rgb565> = (0..w * h)
            .map(|_| Rgb565::from(RawU16::new(r.next() as u16)))
            .collect();
        let t = Texture::new(&texels, w, h).unwrap();
        let check = |name: &str, got: Vec<Rgb565>, one: &dyn Fn(&[i32; 2]) -> Rgb565| {
            for (v, g) in vs.iter().zip(got) {
                assert_eq!(g, one(v), "{name} {w}x{h} at {v:?}");
            }
        };
        let u = Unfiltered::new(t.into());
        check("nearest", u.with_shade(ShadeAll(&vs)), &|v| u.shade(v));
        let b = Filtered::<_, Bilinear>::new(t.into());
        check("bilinear", b.with_shade(ShadeAll(&vs)), &|v| b.shade(v));
        let hm = Filtered::<_, Hermite>::new(t.into());
        check("hermite", hm.with_shade(ShadeAll(&vs)), &|v| hm.shade(v));
        // Textured, in 8-bit channels, into Rgb888 and Rgb565.
        macro_rules! textured {
            ($name:literal, $f:ty) => {{
                let a = Textured::<_, $f, Rgb888>::new(t.into());
                let got: Vec<Rgb888> = a.with_shade(ShadeAll(&vs));
                for (v, g) in vs.iter().zip(got) {
                    assert_eq!(g, a.shade(v), "textured {} {w}x{h} at {v:?}", $name);
                }
                let b = Textured::<_, $f, Rgb565>::new(t.into());
                check($name, b.with_shade(ShadeAll(&vs)), &|v| b.shade(v));
            }};
        }
        textured!("textured nearest", Nearest);
        textured!("textured bilinear", Bilinear);
        textured!("textured hermite", Hermite);
    }
}

/// The texture shaders' span loops ([`Shader::shade_span`]: `Unfiltered`
/// and `Filtered` on power-of-two repeats) give, pixel for pixel, the
/// colours and depths of their 16.16 stepping written out one pixel at a
/// time with the four texels' wrapped indices: on random spans (with and
/// without a depth buffer, random depths in it) over every square size
/// they specialise and two they do not, with steps up to 32 texels a pixel
/// so that spans cross the last column and row (fails if a neighbour, the
/// last column's wrap, the backward walk or the depth test is off). The
/// unit tests build the 32-bit cores' filtered loops (`sampler::PAIRS`);
/// the host's own are those of every frame the integration tests draw.
#[test]
fn span_loops_are_their_stepping() {
    use crate::formats::{DEPTH_FINE_BITS, Step};
    use crate::material::sampler::bilinear_weights;
    use crate::material::textured::texel_steps;
    use crate::material::{Bilinear, Filter, Filtered, Hermite, Unfiltered};
    let mut r = Rng(0x5a5e_0002);
    let mut checked = 0usize;
    for (w, h) in [
        (32u32, 32u32),
        (64, 64),
        (128, 128),
        (256, 256),
        (64, 32),
        (16, 16),
    ] {
        let texels: Vec<Rgb565> = (0..w * h)
            .map(|_| Rgb565::from(RawU16::new(r.next() as u16)))
            .collect();
        let t = Texture::new(&texels, w as usize, h as usize).unwrap();
        let (mw, mh) = (w - 1, h - 1);
        let at = |x: u32, y: u32| texels[((y & mh) * w + (x & mw)) as usize];
        let nearest = |u: u32, v: u32| at(u >> 16, v >> 16);
        fn filtered<F: Filter>(at: &dyn Fn(u32, u32) -> Rgb565, u: u32, v: u32) -> Rgb565 {
            let frac =
                |x: u32| F::weight((x >> (16 - TEXEL_FRAC_BITS)) & ((1 << TEXEL_FRAC_BITS) - 1));
            let (x, y) = (u >> 16, v >> 16);
            let c = [at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1)];
            Rgb565::mean4(c, bilinear_weights(frac(u), frac(v)))
        }
        let un = Unfiltered::new(t.into());
        let bi = Filtered::<_, Bilinear>::new(t.into());
        let he = Filtered::<_, Hermite>::new(t.into());
        for _ in 0..400 {
            let n = 1 + (r.next() % 40) as usize;
            let mut any = || r.next();
            let var = [0; 2].map(|_| (any() as i32) >> (any() % 12));
            let step: [Step; 2] = [0; 2].map(|_| (any() as i64) >> (14 + any() % 24));
            let (z, dz) = (any() as u32, (any() as i32) >> (4 + any() % 20));
            let depth0: Vec<u16> = (0..n).map(|_| any() as u16).collect();
            let ((u0, v0), (du, dv)) = texel_steps(var, step);
            let expect = |texel: &dyn Fn(u32, u32) -> Rgb565, with_depth: bool| {
                let (mut px, mut d) = (std::vec![Rgb565::BLACK; n], depth0.clone());
                for i in 0..n {
                    let k = i as u32;
                    let (u, v) = (
                        u0.wrapping_add(du.wrapping_mul(k)),
                        v0.wrapping_add(dv.wrapping_mul(k)),
                    );
                    let zz =
                        (z.wrapping_add((dz as u32).wrapping_mul(k)) >> DEPTH_FINE_BITS) as u16;
                    if !with_depth || zz < d[i] {
                        d[i] = if with_depth { zz } else { d[i] };
                        px[i] = texel(u, v);
                    }
                }
                (px, d)
            };
            let run = |s: &dyn Fn(&mut [Rgb565], &mut [u16]), with_depth: bool| {
                let (mut px, mut d) = (std::vec![Rgb565::BLACK; n], depth0.clone());
                if with_depth {
                    s(&mut px, &mut d);
                } else {
                    s(&mut px, &mut []);
                }
                (px, d)
            };
            for with_depth in [true, false] {
                macro_rules! check {
                    ($name:literal, $shader:expr, $texel:expr) => {{
                        let got = run(
                            &|px: &mut [Rgb565], d: &mut [u16]| {
                                if with_depth {
                                    $shader.shade_span::<true>(px, d, var, step, z, dz)
                                } else {
                                    $shader.shade_span::<false>(px, d, var, step, z, dz)
                                }
                            },
                            with_depth,
                        );
                        let want = expect($texel, with_depth);
                        assert_eq!(
                            got, want,
                            "{} {w}x{h} {var:?} {step:?} depth {with_depth}",
                            $name
                        );
                        checked += n;
                    }};
                }
                check!("nearest", un, &nearest);
                check!("bilinear", bi, &|u, v| filtered::<Bilinear>(&at, u, v));
                check!("hermite", he, &|u, v| filtered::<Hermite>(&at, u, v));
            }
        }
    }
    assert!(checked > 200_000, "{checked}");
}
