//! Properties of the core on random triangles and meshes, extreme values
//! included: no panic; writes only inside the target's rectangle; watertight
//! meshes cover each pixel exactly once; bands equal the full frame; results
//! within the contract's bounds of the reference.

use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
use fixel::material::{Bilinear, Sampler, Texture, Textured};
use fixel::mode::IntVertices;
use fixel::{Cull, DrawOptions, Flat, Framebuffer, Interp, Mat4, Mesh, draw};
use fixel_host_tests::accuracy::{contract_failures, random_colors, run_texture};
use fixel_host_tests::core_frame::Geometry;
use fixel_host_tests::reference::{Filter, Wrap};
use proptest::prelude::*;

/// `cases` random cases, unless the environment says how many
/// (`PROPTEST_CASES`); the seed is random unless `PROPTEST_RNG_SEED` fixes it
/// (CI does). Failures are saved in `prop_raster.proptest-regressions` and
/// replayed first.
fn config(cases: u32) -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    c
}

const MODES: [Interp; 5] = Interp::ALL;

/// A coordinate: ordinary, huge, tiny or zero.
fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => -3.0f32..3.0,
        1 => -1.0e7f32..1.0e7,
        1 => -1.0e-6f32..1.0e-6,
        1 => Just(0.0f32),
    ]
}

fn vertex() -> impl Strategy<Value = [f32; 3]> {
    [coord(), coord(), coord()]
}

/// An eye at a random direction and distance from the origin, and a near plane.
fn eye() -> impl Strategy<Value = ([f32; 3], f32)> {
    (
        0.0f32..std::f32::consts::TAU,
        -1.2f32..1.2,
        1.5f32..20.0,
        prop_oneof![Just(0.01f32), Just(0.5f32)],
    )
        .prop_map(|(yaw, pitch, dist, near)| {
            let eye = [
                dist * pitch.cos() * yaw.sin(),
                dist * pitch.sin(),
                dist * pitch.cos() * yaw.cos(),
            ];
            (eye, near)
        })
}

/// The view-projection of a camera at `eye` looking at the origin.
fn look(eye: [f32; 3], near: f32) -> Mat4 {
    fixel::Camera::look_at_perspective(eye, [0.0; 3], [0.0, 1.0, 0.0], 60.0, 1.3, near, 1.0e4)
        .expect("camera")
        .view_projection()
}

/// A perspective camera looking at the origin from a random direction.
fn mvp() -> impl Strategy<Value = Mat4> {
    eye().prop_map(|(e, near)| look(e, near))
}

proptest! {
    #![proptest_config(config(128))]

    /// No panic, and no write outside the band's rectangle: the framebuffer
    /// is a sub-slice (stride > width) of a bigger buffer of sentinels.
    #[test]
    fn writes_stay_inside_the_target(
        pos in prop::collection::vec(vertex(), 3..12),
        m in mvp(),
        (w, h, extra, y0, rows) in (1usize..40, 1usize..40, 1usize..5, 0usize..40, 1usize..40),
        mode in 0usize..5,
        depth in any::<bool>(),
    ) {
        let y0 = y0 % h;
        let rows = rows.min(h - y0).max(1);
        let stride = w + extra;
        let n = pos.len() as u16;
        let tris: Vec<[u16; 3]> = (0..n).map(|k| [k, (k + 1) % n, (k + 2) % n]).collect();
        let mesh = Mesh::new(&pos, &tris).unwrap();
        let guard = 64;
        let sentinel = Rgb888::new(7, 7, 7);
        let mut buf = vec![sentinel; guard + rows * stride + guard];
        let mut dbuf = vec![0xAAAAu16; guard + w * rows + guard];
        {
            let px = &mut buf[guard..guard + (rows - 1) * stride + w];
            let mut fb = Framebuffer::band(px, w, h, stride, y0, rows).unwrap();
            let (dl, dr) = dbuf.split_at_mut(guard);
            let _ = dl;
            if depth {
                fb = fb.with_depth(&mut dr[..w * rows]).unwrap();
                fb.clear(sentinel);
            }
            let opts = DrawOptions::new(MODES[mode], Cull::None);
            draw(&mut fb, &mesh, &m, &Flat(Rgb888::RED), &opts);
        }
        for (i, c) in buf.iter().enumerate() {
            let inside = i >= guard && (i - guard) / stride < rows && (i - guard) % stride < w;
            if !inside {
                prop_assert_eq!(*c, sentinel, "write outside at {}", i);
            }
        }
        prop_assert!(dbuf[..guard].iter().chain(dbuf[guard + w * rows..].iter()).all(|&d| d == 0xAAAA));
    }

    /// A watertight mesh (a jittered grid of shared vertices in the plane
    /// z = 0) seen through a random camera, near-plane clipping included, covers no pixel twice
    /// and leaves no hole: drawn triangle by triangle into a counting
    /// buffer, every pixel is covered at most once, and exactly once where
    /// the grid's outline (its four corners as two triangles) covers the
    /// pixel and its eight neighbours (the outline's edges are not those of
    /// the boundary triangles after snapping and clipping).
    #[test]
    fn watertight_mesh_covers_each_pixel_once(
        jitter in prop::collection::vec((-0.2f32..0.2, -0.2f32..0.2), 81),
        (e, near) in eye(),
        int in any::<bool>(),
    ) {
        // Not edge-on: seen within 80 degrees of its normal, so snapping
        // cannot fold the grid's sub-pixel-thin image over itself (an eye
        // closer to the plane is moved off it, not rejected).
        let len = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        let mut e = e;
        if e[2].abs() <= 0.17 * len {
            e[2] = (0.5 * len).copysign(e[2]);
        }
        let m = look(e, near);
        let n = 8usize;
        let mut pos = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (dx, dy) = if i > 0 && i < n && j > 0 && j < n { jitter[j * (n + 1) + i] } else { (0.0, 0.0) };
                pos.push([(i as f32 + dx) / n as f32 * 2.4 - 1.2, (j as f32 + dy) / n as f32 * 2.4 - 1.2, 0.0]);
            }
        }
        let mut tris = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = (j * (n + 1) + i) as u16;
                let (b, c, d) = (a + 1, a + n as u16 + 1, a + n as u16 + 2);
                tris.push([a, b, d]);
                tris.push([a, d, c]);
            }
        }
        let (w, h) = (37usize, 29usize);
        let covered = |mesh: &Mesh| {
            let mut px = vec![Rgb888::BLACK; w * h];
            let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
            let opts = DrawOptions::default();
            if int {
                draw(&mut fb, mesh, &m, &Flat(Rgb888::WHITE), &opts.with_vertices(IntVertices));
            } else {
                draw(&mut fb, mesh, &m, &Flat(Rgb888::WHITE), &opts);
            }
            px.iter().map(|p| u32::from(*p == Rgb888::WHITE)).collect::<Vec<u32>>()
        };
        let mut count = vec![0u32; w * h];
        for t in &tris {
            let one = [*t];
            for (c, k) in count.iter_mut().zip(covered(&Mesh::new(&pos, &one).unwrap())) {
                *c += k;
            }
        }
        let corners = [0u16, n as u16, (n * (n + 1)) as u16, (n * (n + 1) + n) as u16];
        let outline = [[corners[0], corners[1], corners[3]], [corners[0], corners[3], corners[2]]];
        let inside = covered(&Mesh::new(&pos, &outline).unwrap());
        let deep = |x: usize, y: usize| {
            (x.saturating_sub(1)..=(x + 1).min(w - 1))
                .all(|xx| (y.saturating_sub(1)..=(y + 1).min(h - 1)).all(|yy| inside[yy * w + xx] == 1))
        };
        let twice: Vec<usize> = (0..w * h).filter(|&k| count[k] > 1).collect();
        prop_assert!(twice.is_empty(), "pixels covered more than once: {:?}", twice);
        let holes: Vec<usize> = (0..w * h).filter(|&k| count[k] == 0 && deep(k % w, k / w)).collect();
        prop_assert!(holes.is_empty(), "holes inside the outline: {:?}", holes);
    }

    /// Band rendering (random band height) equals full-frame rendering, bit
    /// for bit, with depth, in every mode.
    #[test]
    fn bands_equal_full_frame(
        pos in prop::collection::vec([-2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0], 3..10),
        m in mvp(),
        band in 1usize..9,
        mode in 0usize..5,
    ) {
        let n = pos.len() as u16;
        let tris: Vec<[u16; 3]> = (0..n).map(|k| [k, (k + 1) % n, (k + 2) % n]).collect();
        let uvs: Vec<[f32; 2]> = pos.iter().map(|p| [p[0] + p[2], p[1]]).collect();
        let mesh = Mesh::new(&pos, &tris).unwrap().with_uvs(&uvs).unwrap();
        let t = random_colors(16, 3);
        let tex: Vec<Rgb888> = t.iter().map(|c| Rgb888::new(c[0], c[1], c[2])).collect();
        let sh = Textured::<_, Bilinear, Rgb888>::new(Sampler::new(Texture::new(&tex, 4, 4).unwrap()));
        let (w, h) = (40usize, 30usize);
        let opts = DrawOptions::new(MODES[mode], Cull::None);
        let mut full = vec![Rgb888::BLACK; w * h];
        let mut fd = vec![0u16; w * h];
        {
            let mut fb = Framebuffer::new(&mut full, w, h, w).unwrap().with_depth(&mut fd).unwrap();
            fb.clear(Rgb888::BLACK);
            draw(&mut fb, &mesh, &m, &sh, &opts);
        }
        let mut y0 = 0;
        while y0 < h {
            let rows = band.min(h - y0);
            let mut px = vec![Rgb888::BLACK; w * rows];
            let mut d = vec![0u16; w * rows];
            let mut fb = Framebuffer::band(&mut px, w, h, w, y0, rows).unwrap().with_depth(&mut d).unwrap();
            fb.clear(Rgb888::BLACK);
            draw(&mut fb, &mesh, &m, &sh, &opts);
            prop_assert_eq!(&px[..], &full[y0 * w..(y0 + rows) * w], "band at {}", y0);
            y0 += rows;
        }
    }
}

proptest! {
    #![proptest_config(config(48))]

    /// A random textured triangle in perspective (uv up to +-2^12, every
    /// filter): within the contract's bounds of the reference (coverage,
    /// uv, colour), see `accuracy::contract_failures`.
    #[test]
    fn random_triangles_within_contract(
        pos in prop::array::uniform3(prop::array::uniform3(-2.0f32..2.0)),
        base in [-4096.0f32..4096.0, -4096.0f32..4096.0],
        uvs in prop::array::uniform3(prop::array::uniform2(-3.0f32..3.0)),
        m in mvp(),
        f in 0usize..3,
    ) {
        let mut g = Geometry::new(48, 48);
        g.positions = pos.to_vec();
        g.uvs = uvs.iter().map(|u| [base[0] + u[0], base[1] + u[1]]).collect();
        g.triangles = vec![[0, 1, 2]];
        g.mvp = m;
        let filter = [Filter::Nearest, Filter::Bilinear, Filter::Hermite][f];
        let (o, _) = run_texture("prop", &g, [4, 4], &random_colors(16, 8), [Wrap::Repeat; 2], filter, Interp::Perspective);
        let bad = contract_failures(&o);
        prop_assert!(bad.is_empty(), "{:?}", bad);
    }
}

#[test]
fn modes_listed() {
    assert_eq!(MODES.len(), 5);
    let _ = Rgb888::WHITE;
}
