//! Stripes, marble and the sphere map of the f64 reference.

use fixel_host_tests::reference::solid::{
    arg_boundary_dist, marble, noise, sphere_uv, stripe_arg, stripes,
};
use fixel_host_tests::reference::{
    DrawCall, Filter, RefMaterial, RefScene, RefTexture, RefVolume, StripeKind,
};
use std::f64::consts::PI;

const C0: [u8; 3] = [200, 10, 0];
const C1: [u8; 3] = [0, 50, 250];

#[test]
fn sphere_map_of_known_points() {
    let cases: [([f64; 3], [f64; 2]); 7] = [
        ([1.0, 0.0, 0.0], [0.0, 0.5]),
        ([0.0, 0.0, 1.0], [0.25, 0.5]),
        ([-1.0, 0.0, 0.0], [0.5, 0.5]),
        ([0.0, 0.0, -1.0], [0.75, 0.5]),
        ([0.0, 1.0, 0.0], [0.0, 0.0]),
        ([0.0, -3.0, 0.0], [0.0, 1.0]),
        ([2.0, 2.0, 0.0], [0.0, 0.25]),
    ];
    for (p, uv) in cases {
        let got = sphere_uv(p);
        assert!(
            (got[0] - uv[0]).abs() < 1e-15 && (got[1] - uv[1]).abs() < 1e-15,
            "{p:?}: {got:?}"
        );
    }
    // theta = -pi (z = -0) maps to u = 0.5 like +pi; tiny negative theta to just under 1.
    assert_eq!(sphere_uv([-1.0, 0.0, -0.0])[0], 0.5);
    let u = sphere_uv([1.0, 0.0, -1e-9])[0];
    assert!(u < 1.0 && u > 1.0 - 1e-9);
    assert_eq!(sphere_uv([0.0; 3]), [0.0, 0.0]);
}

#[test]
fn sphere_map_agrees_with_the_uv_sphere_builder() {
    let s = fixel::MeshBuf::<289, 512>::uv_sphere(16, 16).unwrap();
    for (p, uv) in s.positions.iter().zip(s.uvs.iter()) {
        let p = p.map(f64::from);
        let got = sphere_uv(p);
        let (eu, ev) = (f64::from(uv[0]), f64::from(uv[1]));
        assert!((got[1] - ev).abs() < 1e-6, "{p:?}");
        if p[0].hypot(p[2]) > 1e-3 {
            // Modulo 1: the seam column has u = 1 in the builder, 0 here.
            let du = (got[0] - eu) - (got[0] - eu).round();
            assert!(du.abs() < 1e-6, "{p:?}: {got:?} vs {uv:?}");
        }
    }
}

#[test]
fn stripe_values() {
    let d = [1.0, 0.0, 0.0];
    let f = |c: [u8; 3]| c.map(f64::from);
    // Hard: sin(x_p) > 0.
    assert_eq!(
        stripes(StripeKind::Hard, d, 1.0, C0, C1, [PI / 2.0, 5.0, 5.0]).0,
        f(C0)
    );
    assert_eq!(
        stripes(StripeKind::Hard, d, 1.0, C0, C1, [1.5 * PI, 0.0, 0.0]).0,
        f(C1)
    );
    assert_eq!(
        stripes(StripeKind::Hard, d, 1.0, C0, C1, [0.0; 3]).0,
        f(C1),
        "sin 0 is not > 0"
    );
    // Width w: period 2w; dir is not normalised.
    let dd = [0.0, 2.0, 0.0];
    assert_eq!(
        stripes(StripeKind::Width, dd, 0.5, C0, C1, [0.0, 0.125, 0.0]).0,
        f(C0)
    );
    assert_eq!(
        stripes(StripeKind::Width, dd, 0.5, C0, C1, [0.0, 0.375, 0.0]).0,
        f(C1)
    );
    assert_eq!(
        stripes(StripeKind::Width, dd, 0.5, C0, C1, [0.0, 0.625, 0.0]).0,
        f(C0)
    );
    // Smooth: t = (1 + sin) / 2.
    let mid = stripes(StripeKind::Smooth, d, 0.5, C0, C1, [0.0; 3]).0;
    assert!((mid[0] - 100.0).abs() < 1e-12 && (mid[2] - 125.0).abs() < 1e-12);
    let top = stripes(StripeKind::Smooth, d, 0.5, C0, C1, [0.25, 0.0, 0.0]).0;
    assert!((top[0] - 0.0).abs() < 1e-12 && (top[2] - 250.0).abs() < 1e-12);
    let t = (1.0 + (PI * 0.1 / 0.5f64).sin()) / 2.0;
    let v = stripes(StripeKind::Smooth, d, 0.5, C0, C1, [0.1, 0.0, 0.0]).0;
    assert!((v[1] - ((1.0 - t) * 10.0 + t * 50.0)).abs() < 1e-12);
    // Arguments and boundary distances.
    assert_eq!(stripe_arg(StripeKind::Hard, 2.0, 9.0), 2.0);
    assert!((stripe_arg(StripeKind::Width, 0.25, 0.5) - PI / 2.0).abs() < 1e-15);
    assert!((arg_boundary_dist(3.0 * PI + 0.01) - 0.01).abs() < 1e-12);
    assert!((arg_boundary_dist(-2.0 * PI - 0.02) - 0.02).abs() < 1e-12);
    // x_p = 1e5 with w = 1e-3: f64 sin still resolves stripes (period 2e-3).
    let far = stripes(StripeKind::Width, d, 1e-3, C0, C1, [1e5 + 0.5e-3, 0.0, 0.0]);
    assert_eq!(far.0, f(C0));
    let far = stripes(StripeKind::Width, d, 1e-3, C0, C1, [1e5 + 1.5e-3, 0.0, 0.0]);
    assert_eq!(far.0, f(C1));
}

#[test]
fn marble_is_smooth_stripes_shifted_by_noise() {
    let d = [1.0, 0.5, 0.0];
    let vol = RefVolume::random_gray([4, 4, 4], 99, Filter::Nearest);
    for p in [[0.1, 0.2, 0.3], [-1.7, 2.5, 0.01], [3.3, -0.4, 9.0]] {
        // Amplitude 0: exactly smooth stripes.
        let (m, _) = marble(d, 0.7, 0.0, &vol, C0, C1, p);
        let (s, _) = stripes(StripeKind::Smooth, d, 0.7, C0, C1, p);
        assert_eq!(m, s);
        // Otherwise stripes at x_p + a (noise - 0.5), noise tri-Hermite / 255.
        let n = noise(&vol, p);
        assert!((0.0..=1.0).contains(&n));
        let (m, arg) = marble(d, 0.7, 2.0, &vol, C0, C1, p);
        let x = p[0] + 0.5 * p[1] + 2.0 * (n - 0.5);
        assert!((arg - PI * x / 0.7).abs() < 1e-12);
        let t = (1.0 + arg.sin()) / 2.0;
        assert!((m[2] - t * 250.0).abs() < 1e-9);
    }
    // A constant volume: noise 1 everywhere, shift by amplitude / 2.
    let white = RefVolume::gray([2, 2, 2], vec![255; 8], Filter::Nearest);
    assert!((noise(&white, [0.3, 0.1, 7.0]) - 1.0).abs() < 1e-15);
}

#[test]
fn sphere_map_render() {
    // A UV sphere seen from +z: the centre pixel looks at (0, 0, 1): u = 1/4, v = 1/2.
    let s = fixel::MeshBuf::<1089, 2048>::uv_sphere(32, 32).unwrap();
    let mesh = s.mesh().unwrap();
    let cam = fixel::Camera::look_at_perspective(
        [0.0, 0.0, 4.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        40.0,
        1.0,
        1.0,
        10.0,
    )
    .unwrap();
    let texels: Vec<u8> = (0..64).map(|i| (i * 4) as u8).collect();
    let tex = RefTexture::from_gray(8, 8, &texels, Filter::Bilinear);
    let img = RefScene::new(64, 64)
        .with_depth(true)
        .draw(DrawCall::from_mesh_camera(
            &mesh,
            &fixel::Mat4::IDENTITY,
            &cam,
            RefMaterial::SphereMap(tex),
        ))
        .render();
    // Pixel (32, 32) has its centre just right of and below the middle.
    let uv = img.uv[img.index(32, 32)].unwrap();
    assert!(
        (uv[0] - 0.25).abs() < 0.01 && (uv[1] - 0.5).abs() < 0.01,
        "{uv:?}"
    );
    // u decreases to the right (theta = atan2(z, x) from +z towards +x), v grows downwards.
    let right = img.uv[img.index(44, 32)].unwrap();
    let down = img.uv[img.index(32, 44)].unwrap();
    assert!(right[0] < uv[0] && down[1] > uv[1]);
    // The silhouette: a disc of radius asin(1/4) / tan(20 deg) * 32 pixels, approx.
    let r = (0.25f64).asin().tan() / (20f64.to_radians()).tan() * 32.0;
    let area = PI * r * r;
    let n = img.covered_count() as f64;
    assert!((n - area).abs() < 0.05 * area, "{n} vs {area}");
}
