//! Texture filters, origins, wraps, modulation and volumes of the f64 reference.

use fixel_host_tests::reference::texture::{round8, sample_2d, sample_3d, weight};
use fixel_host_tests::reference::{
    DrawCall, Filter, Origin, RefMaterial, RefScene, RefTexture, RefVertex, RefVolume,
    VolumeTexels, Wrap,
};

// A 2x2 texture with distinct channels: texel (i, j) has red 100 i + 10 j + 20.
const T00: [u8; 3] = [20, 0, 0];
const T10: [u8; 3] = [120, 0, 40];
const T01: [u8; 3] = [30, 200, 0];
const T11: [u8; 3] = [130, 200, 40];

fn tex(filter: Filter, origin: Origin, wrap: Wrap) -> RefTexture {
    RefTexture::from_rgb(2, 2, &[T00, T10, T01, T11], filter)
        .with_origin(origin)
        .with_wrap(wrap, wrap)
}

fn mix(a: [u8; 3], b: [u8; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| (1.0 - t) * f64::from(a[k]) + t * f64::from(b[k]))
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12)
}

#[test]
fn wrap_indices() {
    let r: Vec<usize> = (-5..6).map(|i| Wrap::Repeat.apply(i, 3)).collect();
    assert_eq!(r, [1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2]);
    let c: Vec<usize> = (-2..5).map(|i| Wrap::Clamp.apply(i, 3)).collect();
    assert_eq!(c, [0, 0, 0, 1, 2, 2, 2]);
    let m: Vec<usize> = (-4..8).map(|i| Wrap::Mirror.apply(i, 3)).collect();
    assert_eq!(m, [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0, 1]);
    assert_eq!(Wrap::Repeat.apply(-(1 << 40), 1), 0);
}

#[test]
fn hermite_weights() {
    assert_eq!(weight(Filter::Hermite, 0.0), 0.0);
    assert_eq!(weight(Filter::Hermite, 0.25), 0.15625);
    assert_eq!(weight(Filter::Hermite, 0.5), 0.5);
    assert_eq!(weight(Filter::Hermite, 0.75), 0.84375);
    assert_eq!(weight(Filter::Bilinear, 0.75), 0.75);
    for k in 0..=64 {
        let f = f64::from(k) / 64.0;
        let h = weight(Filter::Hermite, f);
        assert!((h + weight(Filter::Hermite, 1.0 - f) - 1.0).abs() < 1e-15);
        assert!((h - (3.0 * f * f - 2.0 * f * f * f)).abs() < 1e-15);
    }
}

#[test]
fn nearest_with_each_wrap() {
    for origin in [Origin::Centre, Origin::Corner] {
        let t = |w| tex(Filter::Nearest, origin, w);
        let s = |w, u, v| sample_2d(&t(w), u, v);
        let f = |c: [u8; 3]| c.map(f64::from);
        for w in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            assert_eq!(s(w, 0.25, 0.25), f(T00));
            assert_eq!(s(w, 0.75, 0.25), f(T10));
            assert_eq!(s(w, 0.25, 0.75), f(T01));
            assert_eq!(
                s(w, 0.5, 0.5),
                f(T11),
                "a boundary belongs to the upper texel"
            );
        }
        // u = 1.0 is s = 2: texel 2 wraps to 0 (repeat), 1 (clamp), 1 (mirror).
        assert_eq!(s(Wrap::Repeat, 1.0, 0.25), f(T00));
        assert_eq!(s(Wrap::Clamp, 1.0, 0.25), f(T10));
        assert_eq!(s(Wrap::Mirror, 1.0, 0.25), f(T10));
        // u = -0.25 is texel -1: 1, 0, 0.
        assert_eq!(s(Wrap::Repeat, -0.25, 0.25), f(T10));
        assert_eq!(s(Wrap::Clamp, -0.25, 0.25), f(T00));
        assert_eq!(s(Wrap::Mirror, -0.25, 0.25), f(T00));
        // Far away: u = 1000.25 + 2^15 repeats to texel 0.
        assert_eq!(s(Wrap::Repeat, 32768.0 + 1000.25, -7.25), f(T01));
        // Mirror at u in [1, 1.5): texel 2 -> 1, [1.5, 2): texel 3 -> 0.
        assert_eq!(s(Wrap::Mirror, 1.75, 0.25), f(T00));
    }
}

#[test]
fn bilinear_centre_and_corner_origins() {
    let w = Wrap::Repeat;
    let c = tex(Filter::Bilinear, Origin::Centre, w);
    let k = tex(Filter::Bilinear, Origin::Corner, w);
    // Texel centres reproduce texels with centre origin.
    assert!(close(sample_2d(&c, 0.25, 0.25), T00.map(f64::from)));
    assert!(close(sample_2d(&c, 0.75, 0.75), T11.map(f64::from)));
    // With corner origin, texel corners do, and a centre is halfway.
    assert!(close(sample_2d(&k, 0.0, 0.0), T00.map(f64::from)));
    assert!(close(sample_2d(&k, 0.5, 0.0), T10.map(f64::from)));
    assert!(close(sample_2d(&k, 0.25, 0.0), mix(T00, T10, 0.5)));
    // The middle of the table: the mean of the four, with centre origin.
    let mean = [0, 1, 2].map(|i| {
        [T00, T10, T01, T11]
            .iter()
            .map(|t| f64::from(t[i]))
            .sum::<f64>()
            / 4.0
    });
    assert!(close(sample_2d(&c, 0.5, 0.5), mean));
    // s = 0.625 * 2 = 1.25, s' = 0.75: 3/4 of texel 1 along u (row 0).
    assert!(close(sample_2d(&c, 0.625, 0.25), mix(T00, T10, 0.75)));
}

#[test]
fn bilinear_at_the_border_with_each_wrap() {
    // u = 0, centre origin: s' = -0.5, half of texel -1 and half of texel 0.
    let at = |w| sample_2d(&tex(Filter::Bilinear, Origin::Centre, w), 0.0, 0.25);
    assert!(close(at(Wrap::Repeat), mix(T10, T00, 0.5)));
    assert!(close(at(Wrap::Clamp), T00.map(f64::from)));
    assert!(close(at(Wrap::Mirror), T00.map(f64::from)));
    // u = 1, v = 1: the four corners under repeat, texel (1, 1) under clamp.
    let at = |w| sample_2d(&tex(Filter::Bilinear, Origin::Centre, w), 1.0, 1.0);
    assert!(close(at(Wrap::Clamp), T11.map(f64::from)));
    assert!(close(at(Wrap::Mirror), T11.map(f64::from)));
    let r = at(Wrap::Repeat);
    assert!((r[0] - 75.0).abs() < 1e-12 && (r[1] - 100.0).abs() < 1e-12);
}

#[test]
fn hermite_sample() {
    let h = tex(Filter::Hermite, Origin::Centre, Wrap::Repeat);
    // s' = 0.25 along u: Hermite weight 0.15625.
    let got = sample_2d(&h, 0.375, 0.25);
    assert!(close(got, mix(T00, T10, 0.15625)), "{got:?}");
    let k = tex(Filter::Hermite, Origin::Corner, Wrap::Repeat);
    let got = sample_2d(&k, 0.375, 0.125);
    // s' = 0.75 (weight 0.84375), t' = 0.25 (weight 0.15625).
    let row0 = mix(T00, T10, 0.84375);
    let row1 = mix(T01, T11, 0.84375);
    let expect = [0, 1, 2].map(|i| 0.84375 * row0[i] + 0.15625 * row1[i]);
    assert!(close(got, expect), "{got:?} {expect:?}");
}

#[test]
fn rounding_is_half_up_and_clamped() {
    assert_eq!(round8(127.5), 128);
    assert_eq!(round8(127.49), 127);
    assert_eq!(round8(-3.0), 0);
    assert_eq!(round8(300.0), 255);
    assert_eq!(round8(f64::NAN), 0);
}

#[test]
fn textured_quad_per_pixel() {
    // Full screen, uv (0,0) top-left to (1,1) bottom-right; 64x64 with a 2x2
    // nearest texture: one texel per quadrant; uv at pixel centres exact.
    let c = |x: f64, y: f64| RefVertex::new([x, y, 0.0], [(x + 1.0) / 2.0, (1.0 - y) / 2.0]);
    let quad = vec![
        [c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0)],
        [c(-1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)],
    ];
    let m = RefMaterial::Texture(tex(Filter::Nearest, Origin::Centre, Wrap::Repeat));
    let img = RefScene::new(64, 64)
        .draw(DrawCall::new(quad.clone(), m))
        .render();
    for y in 0..64u32 {
        for x in 0..64u32 {
            let i = img.index(x, y);
            let uv = img.uv[i].unwrap();
            let expect = [(f64::from(x) + 0.5) / 64.0, (f64::from(y) + 0.5) / 64.0];
            assert!((uv[0] - expect[0]).abs() < 1e-14 && (uv[1] - expect[1]).abs() < 1e-14);
            let t = img.texel[i].unwrap();
            assert!((t[0] - 2.0 * expect[0]).abs() < 1e-14);
            let texel = [[T00, T10], [T01, T11]][(y / 32) as usize][(x / 32) as usize];
            assert_eq!(img.rgb.get_pixel(x, y).0, texel);
            // Texel boundaries at s = 1 (x = 32): centres 31.5 and 32.5 are 1/64 texel away.
            let d = img.texel_dist[i];
            assert!(d >= 1.0 / 64.0 - 1e-12, "{d}");
        }
    }
    let i = img.index(31, 5);
    assert!((img.texel_dist[i] - 1.0 / 64.0).abs() < 1e-12);
    // Modulation by a vertex colour of 128: round(tex * 128 / 255).
    let mod_quad: Vec<_> = quad
        .iter()
        .map(|t| t.map(|v| v.with_color([128, 255, 0])))
        .collect();
    let m = RefMaterial::Texture(
        tex(Filter::Nearest, Origin::Centre, Wrap::Repeat).with_modulate(true),
    );
    let img = RefScene::new(64, 64)
        .draw(DrawCall::new(mod_quad, m))
        .render();
    let p = img.rgb.get_pixel(40, 40).0;
    assert_eq!(p, [65, 200, 0], "130 * 128 / 255 = 65.25");
    assert!((img.color.get_pixel(40, 40).0[0] - 65.254_9).abs() < 1e-3);
}

#[test]
fn volume_filters() {
    // 2x2x2 gray volume, value 10 + 20 x + 40 y + 80 z.
    let texels: Vec<u8> = (0..8)
        .map(|i| 10 + 20 * (i & 1) + 40 * (i >> 1 & 1) + 80 * (i >> 2 & 1))
        .collect();
    let vol = RefVolume::gray([2, 2, 2], texels, Filter::Bilinear);
    // Volume coords q = p (scale 1): texel space 2p. Centre of texel (1, 0, 1):
    let p = [0.75, 0.25, 0.75];
    assert_eq!(sample_3d(&vol, Filter::Nearest, p), [110.0; 3]);
    assert!((sample_3d(&vol, Filter::Bilinear, p)[0] - 110.0).abs() < 1e-12);
    // The middle: mean of all eight, 80.
    assert!((sample_3d(&vol, Filter::Bilinear, [0.5; 3])[0] - 80.0).abs() < 1e-12);
    assert!((sample_3d(&vol, Filter::Hermite, [0.5; 3])[0] - 80.0).abs() < 1e-12);
    // Trilinear is linear in each axis between centres: 1/4 of the way along x.
    let q = [0.375, 0.25, 0.25];
    assert!((sample_3d(&vol, Filter::Bilinear, q)[0] - 15.0).abs() < 1e-12);
    assert!((sample_3d(&vol, Filter::Hermite, q)[0] - (10.0 + 20.0 * 0.15625)).abs() < 1e-12);
    // Always repeat, and scale / offset apply before the size.
    let shifted = vol.clone().with_transform([1.0; 3], [1.0, -3.0, 2.0]);
    assert_eq!(sample_3d(&shifted, Filter::Nearest, p), [110.0; 3]);
    let scaled = vol.clone().with_transform([0.5, 1.0, 1.0], [0.0; 3]);
    assert_eq!(
        sample_3d(&scaled, Filter::Nearest, [1.5, 0.25, 0.75]),
        [110.0; 3]
    );
    let rgb = RefVolume {
        texels: VolumeTexels::Rgb(vec![[1, 2, 3]; 8]),
        ..vol
    };
    assert_eq!(
        sample_3d(&rgb, Filter::Hermite, [0.3, 0.9, -4.1]).map(round8),
        [1, 2, 3]
    );
}

#[test]
fn non_power_of_two_and_one_texel_tables() {
    let t = RefTexture::from_gray(3, 1, &[0, 90, 180], Filter::Bilinear);
    // s = 1.5 * ... u = 0.5: s = 1.5, s' = 1: texel 1 exactly.
    assert_eq!(sample_2d(&t, 0.5, 0.3), [90.0; 3]);
    // u = 0.75: s' = 1.75, 3/4 of the way from texel 1 to 2.
    assert!((sample_2d(&t, 0.75, 0.0)[0] - 157.5).abs() < 1e-12);
    let one = RefTexture::from_gray(1, 1, &[77], Filter::Hermite);
    assert_eq!(sample_2d(&one, -123.4, 5678.9), [77.0; 3]);
}
