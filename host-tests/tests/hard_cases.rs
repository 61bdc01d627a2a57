//! Hard cases: numerical stability of the core against the reference.
//! Each test states its bound; "the contract" means
//! `accuracy::contract_failures` is empty: no coverage mismatch farther
//! than 2^-8 px from an edge, uv within 2^-8 texel (+ the snap's exact
//! effect, + the span bound in span modes) of exact perspective, colour
//! within 0 (nearest) / 1 LSB (bilinear, Hermite) on the pixels the colour
//! lines apply to.

use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
use fixel::material::{Bilinear, Hermite, Nearest, Sampler, Stripes, Texture};
use fixel::{Camera, Cull, DrawOptions, Flat, Framebuffer, Interp, Mat4, Mesh, MeshBuf, draw};
use fixel_host_tests::accuracy::{checker, contract_failures, random_colors, run_texture};
use fixel_host_tests::core_frame::{CLEAR, Geometry, render};
use fixel_host_tests::metrics::{Tolerances, compare};
use fixel_host_tests::reference::texture::sample_2d;
use fixel_host_tests::reference::{Filter, RefMaterial, RefTexture, StripeKind, Wrap};

const FILTERS: [Filter; 3] = [Filter::Nearest, Filter::Bilinear, Filter::Hermite];
/// Perspective and affine: the span modes' stepping is held to its bound
/// by `accuracy_contract` and `span32_steps_keep_2_8_texel`.
const MODES: [Interp; 2] = [Interp::Perspective, Interp::Affine];

/// Runs the contract on `g` with a 4x4 random texture in every filter and
/// `modes`, on both vertex paths; panics listing every broken line.
fn contract(name: &str, g: &Geometry, modes: &[Interp], min_pixels: usize) {
    let tex = random_colors(16, 5);
    let mut bad = Vec::new();
    for int in [false, true] {
        let g = &Geometry {
            int_vertices: int,
            ..g.clone()
        };
        for f in FILTERS {
            for &m in modes {
                let (o, _) = run_texture(name, g, [4, 4], &tex, [Wrap::Repeat; 2], f, m);
                assert!(
                    o.comparison.compared >= min_pixels,
                    "{name}: only {} pixels drawn ({:?})",
                    o.comparison.compared,
                    o.stats
                );
                for e in contract_failures(&o) {
                    bad.push(format!("{name} {f:?} {m:?} int {int}: {e}"));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

fn window_geometry(
    w: u32,
    h: u32,
    pts: &[[f64; 3]],
    uvs: &[[f32; 2]],
    tris: &[[u16; 3]],
) -> Geometry {
    // Window (xw, yw, h) to clip coordinates with identity matrices.
    let mut g = Geometry::new(w, h);
    for p in pts {
        let (x, y, hh) = (p[0], p[1], p[2]);
        let nx = (2.0 * x / f64::from(w) - 1.0) * hh;
        let ny = (1.0 - 2.0 * y / f64::from(h)) * hh;
        // z = 0 in clip space: in front of the far plane, behind the near one never.
        g.positions.push([nx as f32, ny as f32, 0.0]);
    }
    g.uvs = uvs.to_vec();
    g.triangles = tris.to_vec();
    g
}

fn view_geometry(
    w: u32,
    pts: &[[f32; 3]],
    uvs: &[[f32; 2]],
    tris: &[[u16; 3]],
    near: f32,
    far: f32,
) -> Geometry {
    let mut g = Geometry::new(w, w);
    g.positions = pts.to_vec();
    g.uvs = uvs.to_vec();
    g.triangles = tris.to_vec();
    g.mvp = Mat4::perspective(60.0, 1.0, near, far).expect("projection");
    g
}

/// Near plane crossed by one vertex, and by two: the contract (clipped
/// pieces are drawn like any triangle).
#[test]
fn near_plane_crossed_by_one_and_two_vertices() {
    let uv = [[0.0, 0.0], [3.0, 0.0], [1.5, 5.0]];
    let one = view_geometry(
        64,
        &[[-2.0, -1.0, -3.0], [2.0, -1.0, -3.0], [0.0, -1.0, 2.0]],
        &uv,
        &[[0, 1, 2]],
        0.1,
        50.0,
    );
    contract("near-one", &one, &MODES, 300);
    let two = view_geometry(
        64,
        &[[-2.0, -1.0, 2.0], [2.0, -1.0, 2.0], [0.0, -1.0, -6.0]],
        &uv,
        &[[0, 1, 2]],
        0.1,
        50.0,
    );
    contract("near-two", &two, &MODES, 200);
}

/// The eye 0.01 above a 1000 x 1000 ground quad (near 0.005, far 2000):
/// the contract.
#[test]
fn eye_just_above_a_huge_ground_quad() {
    let p = [
        [-500.0, -0.01, -500.0],
        [500.0, -0.01, -500.0],
        [500.0, -0.01, 500.0],
        [-500.0, -0.01, 500.0],
    ];
    let uv = [[0.0, 0.0], [250.0, 0.0], [250.0, 250.0], [0.0, 250.0]];
    let mut g = view_geometry(64, &p, &uv, &[[0, 1, 2], [0, 2, 3]], 0.005, 2000.0);
    g.mvp = g.mvp.mul(&Mat4::rotate_x(0.15));
    contract("ground", &g, &MODES, 500);
}

/// Near 0.01 with far 10^4 (depth precision): the contract on a cube with a
/// depth buffer (depth ties within 1/65535 excused).
#[test]
fn near_001_far_10000() {
    let cube = MeshBuf::<24, 12>::cube().expect("cube");
    let cam = Camera::look_at_perspective(
        [2.0, 1.5, 4.0],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        50.0,
        1.0,
        0.01,
        1.0e4,
    )
    .expect("camera");
    let g = Geometry::new(64, 64)
        .with_mesh_buf(&cube)
        .with_mvp(cam.view_projection())
        .with_cull(Cull::Back)
        .with_depth(true);
    contract("near-far", &g, &MODES, 500);
}

/// Slivers under 1/256 px of area around pixel centres: coverage may differ
/// only within 2^-8 px of an edge (0 unexcused mismatches), no panic.
#[test]
fn slivers_under_1_256_px_area() {
    let mut pts = Vec::new();
    let mut tris = Vec::new();
    for k in 0..40u16 {
        let (cx, cy) = (f64::from(k % 8) * 7.0 + 3.5, f64::from(k / 8) * 7.0 + 3.5);
        let d = f64::from(k) * 0.013;
        pts.push([cx - 2.0, cy - 0.001 + d * 0.001, 1.0]);
        pts.push([cx + 2.0, cy + 0.0007, 1.0]);
        pts.push([cx + 0.3 - d, cy - 0.0009, 1.0]);
        tris.push([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    let uvs = vec![[0.3, 0.3]; pts.len()];
    let g = window_geometry(64, 64, &pts, &uvs, &tris);
    let (o, _) = run_texture(
        "slivers",
        &g,
        [4, 4],
        &random_colors(16, 1),
        [Wrap::Repeat; 2],
        Filter::Nearest,
        Interp::Perspective,
    );
    assert_eq!(
        o.comparison.coverage_mismatch_unexcused, 0,
        "{}",
        o.comparison
    );
}

/// A 10^4-px-long thin triangle (0.8 px wide, slanted): the contract.
#[test]
fn ten_thousand_pixel_long_thin_triangle() {
    let pts = [
        [-5000.0, 20.0, 1.0],
        [5000.0, 44.0, 1.0],
        [5000.0, 44.8, 1.0],
    ];
    let uv = [[-300.0, 0.0], [300.0, 1.0], [300.0, 1.05]];
    let g = window_geometry(64, 64, &pts, &uv, &[[0, 1, 2]]);
    contract("long-thin", &g, &MODES, 20);
}

/// Vertices at +-10^6 px (the guard band): a triangle covering the screen;
/// the contract.
#[test]
fn vertices_at_a_million_pixels() {
    let pts = [
        [-1.0e6, -1.0e6, 1.0],
        [1.0e6, -3.0e5, 1.0],
        [0.0, 1.0e6, 1.0],
    ];
    let uv = [[-20000.0, -20000.0], [20000.0, -6000.0], [0.0, 20000.0]];
    let g = window_geometry(32, 32, &pts, &uv, &[[0, 1, 2]]);
    contract("guard-band", &g, &MODES, 1024);
}

/// Collinear and duplicated vertices: nothing drawn (0 pixels), no panic.
#[test]
fn collinear_and_duplicated_vertices() {
    let pts = [
        [1.0, 1.0, 1.0],
        [10.0, 10.0, 1.0],
        [20.0, 20.0, 1.0],
        [5.0, 30.0, 1.0],
    ];
    let uvs = vec![[0.0; 2]; 4];
    let g = window_geometry(
        32,
        32,
        &pts,
        &uvs,
        &[[0, 1, 2], [3, 3, 3], [0, 0, 1], [1, 2, 1]],
    );
    let f = render(&g, &Flat(Rgb888::RED), Interp::Perspective);
    assert_eq!(f.stats.pixels, 0, "{:?}", f.stats);
    assert!(f.rgb.iter().all(|&c| c == CLEAR));
}

/// Edges exactly through pixel centres (dyadic vertices, so snapping is
/// exact): coverage identical to the reference's top-left rule, 0 mismatches
/// of any kind.
#[test]
fn edges_through_pixel_centres() {
    let pts = [
        [2.5, 2.5, 1.0],
        [20.5, 2.5, 1.0],
        [2.5, 20.5, 1.0],
        [20.5, 20.5, 1.0],
        [26.5, 4.5, 1.0],
        [30.5, 28.5, 1.0],
        [8.5, 30.5, 1.0],
    ];
    let uvs = vec![[0.5; 2]; pts.len()];
    let tris = [
        [0, 1, 2],
        [1, 3, 2],
        [1, 4, 3],
        [3, 4, 5],
        [2, 3, 6],
        [3, 5, 6],
    ];
    let g = window_geometry(32, 32, &pts, &uvs, &tris);
    let (o, _) = run_texture(
        "centres",
        &g,
        [1, 1],
        &[[9, 9, 9]],
        [Wrap::Repeat; 2],
        Filter::Nearest,
        Interp::Perspective,
    );
    assert_eq!(o.comparison.coverage_mismatch, 0, "{}", o.comparison);
}

/// uv near +-2^15 with repeat: the contract (the per-triangle period
/// reduction keeps full precision).
#[test]
fn uv_near_2_15_with_repeat() {
    for base in [32768.0f32, -32768.0, 32767.25] {
        let p = [
            [-1.0, -1.0, -2.0],
            [1.0, -1.0, -3.0],
            [1.0, 1.0, -3.0],
            [-1.0, 1.0, -2.0],
        ];
        let uv = [
            [base, base],
            [base + 3.0, base],
            [base + 3.0, base - 3.0],
            [base, base - 3.0],
        ];
        let g = view_geometry(64, &p, &uv, &[[0, 1, 2], [0, 2, 3]], 0.1, 10.0);
        contract("uv-2^15", &g, &MODES, 500);
    }
}

/// 1x1, 1xN and non-power-of-two textures (1x1, 1x7, 7x1, 5x3), every
/// filter and wrap: the contract in perspective mode.
#[test]
fn odd_texture_sizes() {
    let p = [
        [-1.0, -1.0, -2.0],
        [1.0, -1.0, -3.0],
        [1.0, 1.0, -3.0],
        [-1.0, 1.0, -2.0],
    ];
    let uv = [[-0.3, 1.2], [2.1, 1.2], [2.1, -0.9], [-0.3, -0.9]];
    let g = view_geometry(48, &p, &uv, &[[0, 1, 2], [0, 2, 3]], 0.1, 10.0);
    let mut bad = Vec::new();
    for size in [[1usize, 1], [1, 7], [7, 1], [5, 3]] {
        let t = random_colors(size[0] * size[1], 9);
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            for f in FILTERS {
                let (o, _) = run_texture("odd", &g, size, &t, [wrap; 2], f, Interp::Perspective);
                for e in contract_failures(&o) {
                    bad.push(format!("{size:?} {wrap:?} {f:?}: {e}"));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// uv exactly on texel boundaries and at 1.0: `Sampler::sample` against the
/// reference's exact sample for every filter and wrap at u, v = k / n
/// (k = -n ..= 2n, as f32) on a 4x3 table. Bound: nearest identical,
/// bilinear and Hermite within 1 LSB.
#[test]
fn uv_on_texel_boundaries_and_at_one() {
    let t = random_colors(12, 4);
    let tex: Vec<Rgb888> = t.iter().map(|c| Rgb888::new(c[0], c[1], c[2])).collect();
    for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
        let cw = match wrap {
            Wrap::Repeat => fixel::material::Wrap::Repeat,
            Wrap::Clamp => fixel::material::Wrap::Clamp,
            Wrap::Mirror => fixel::material::Wrap::Mirror,
        };
        let s = Sampler::new(Texture::new(&tex, 4, 3).unwrap()).wrap(cw, cw);
        for f in FILTERS {
            let r = RefTexture::from_rgb(4, 3, &t, f).with_wrap(wrap, wrap);
            for i in -4..=8 {
                for j in -3..=6 {
                    let uv = [i as f32 / 4.0, j as f32 / 3.0];
                    let got = match f {
                        Filter::Nearest => s.sample::<Nearest>(uv),
                        Filter::Bilinear => s.sample::<Bilinear>(uv),
                        Filter::Hermite => s.sample::<Hermite>(uv),
                    };
                    let e = sample_2d(&r, f64::from(uv[0]), f64::from(uv[1]));
                    let want = e.map(fixel_host_tests::reference::texture::round8);
                    let got = [got.r(), got.g(), got.b()];
                    let lsb = if f == Filter::Nearest { 0 } else { 1 };
                    let d = (0..3).map(|k| got[k].abs_diff(want[k])).max().unwrap_or(0);
                    assert!(d <= lsb, "{wrap:?} {f:?} uv {uv:?}: {got:?} vs {want:?}");
                }
            }
        }
    }
}

/// Stripes at x_p = 10^5 (dir (1, 0, 10^5) on a quad at z = 1, width 0.1)
/// and of width 10^-3 (dir (100, 0, 0), so 10^-3 in x_p is 10^-5 in x):
/// identical colours away from stripe boundaries (2^-8 radian) and edges
/// (hard stripes: bound 0 LSB).
#[test]
fn stripes_far_out_and_thin() {
    for (dir, w) in [([1.0f32, 0.0, 1.0e5], 0.1f32), ([0.01, 0.0, 0.0], 1.0e-3)] {
        let mut g = Geometry::new(48, 48);
        g.positions = vec![
            [-0.9, -0.9, 1.0],
            [0.9, -0.9, 1.0],
            [0.9, 0.9, 1.0],
            [-0.9, 0.9, 1.0],
        ];
        g.triangles = vec![[0, 1, 2], [0, 2, 3]];
        g.mvp = Mat4::translate([0.0, 0.0, -1.0]);
        let (c0, c1) = (Rgb888::RED, Rgb888::BLUE);
        let st = Stripes::new(dir, w, c0, c1).expect("stripes");
        let f = render(&g, &st, Interp::Perspective);
        let cand = f.candidate(48, 48, None);
        let r = g
            .ref_scene(
                RefMaterial::Stripes {
                    kind: StripeKind::Width,
                    dir: dir.map(f64::from),
                    w: f64::from(w),
                    c0: [255, 0, 0],
                    c1: [0, 0, 255],
                },
                Interp::Perspective,
            )
            .render();
        let c = compare(&r, &cand, &Tolerances::default());
        assert!(c.compared > 1000, "{c}");
        assert_eq!(c.coverage_mismatch_unexcused, 0, "{c}");
        assert_eq!(c.max_abs_unexcused, [0; 3], "dir {dir:?} w {w}: {c}");
    }
}

/// NaN and infinite vertices (through the matrix: meshes reject non-finite
/// positions): the bad triangles are dropped, the others drawn as the
/// reference draws them (0 unexcused coverage mismatches), no panic.
#[test]
fn nan_and_infinite_vertices() {
    let pos = [
        [-0.5f32, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.0, 0.5, 0.0],
        [3.0e38, 0.0, 0.0],
        [0.0, 3.0e38, 0.0],
    ];
    let tris = [[0u16, 1, 2], [0, 3, 2], [3, 4, 1]];
    let mesh = Mesh::new(&pos, &tris).unwrap();
    for m in [
        Mat4::scale([10.0, 1.0, 1.0]),
        Mat4::scale([f32::NAN, 1.0, 1.0]),
        Mat4::scale([f32::INFINITY, 1.0, 1.0]),
    ] {
        let mut px = vec![Rgb888::BLACK; 32 * 32];
        let mut fb = Framebuffer::new(&mut px, 32, 32, 32).unwrap();
        let s = draw(
            &mut fb,
            &mesh,
            &m,
            &Flat(Rgb888::WHITE),
            &DrawOptions::default(),
        );
        assert!(s.clipped_away >= 1, "{s:?}");
    }
    // Finite part: the good triangle alone matches the reference.
    let mut g = Geometry::new(32, 32);
    g.positions = pos.to_vec();
    g.triangles = tris.to_vec();
    g.mvp = Mat4::scale([1.0, 1.0, 1.0]);
    let f = render(&g, &Flat(Rgb888::WHITE), Interp::Perspective);
    let r = g
        .ref_scene(RefMaterial::Flat([255; 3]), Interp::Perspective)
        .render();
    let c = compare(&r, &f.candidate(32, 32, None), &Tolerances::default());
    assert_eq!(c.coverage_mismatch_unexcused, 0, "{c}");
}

/// 0x0 framebuffers are refused (`Error::ZeroSize`); a 1x1 one gets exactly
/// the reference's pixel (covered or not, bound: identical).
#[test]
fn zero_and_one_pixel_framebuffers() {
    let mut none: [Rgb888; 0] = [];
    assert_eq!(
        Framebuffer::new(&mut none, 0, 0, 0).unwrap_err(),
        fixel::Error::ZeroSize
    );
    for (pts, covered) in [
        ([[0.1, 0.1, 1.0], [0.95, 0.1, 1.0], [0.1, 0.95, 1.0]], true),
        ([[0.6, 0.1, 1.0], [0.9, 0.1, 1.0], [0.6, 0.4, 1.0]], false),
    ] {
        let g = window_geometry(1, 1, &pts, &[[0.0; 2]; 3], &[[0, 1, 2]]);
        let f = render(&g, &Flat(Rgb888::GREEN), Interp::Perspective);
        let r = g
            .ref_scene(RefMaterial::Flat([0, 255, 0]), Interp::Perspective)
            .render();
        assert_eq!(r.covered[0], covered);
        assert_eq!(f.var[0].0.is_some(), covered);
    }
}

/// Bands one row high: drawing the screen row by row through a one-row
/// band equals the full frame bit for bit, in every mode (bound: identical).
#[test]
fn one_row_bands_equal_full_frame() {
    let g = fixel_host_tests::accuracy::geometry(fixel_host_tests::accuracy::Scene::Cube);
    let t = checker(8, 8, [200, 10, 10], [10, 10, 200]);
    let tex: Vec<Rgb888> = t.iter().map(|c| Rgb888::new(c[0], c[1], c[2])).collect();
    let sh = fixel::material::Textured::<_, Bilinear, Rgb888>::new(Sampler::new(
        Texture::new(&tex, 8, 8).unwrap(),
    ));
    let (w, h) = (g.width as usize, g.height as usize);
    for mode in [
        Interp::Perspective,
        Interp::Span8,
        Interp::Span16,
        Interp::Span32,
        Interp::Affine,
    ] {
        let full = render(&g, &sh, mode);
        let opts = DrawOptions::new(mode, g.cull);
        let mesh = g.mesh();
        for y in 0..h {
            let mut row = vec![CLEAR; w];
            let mut depth = vec![0u16; w];
            let mut fb = Framebuffer::band(&mut row, w, h, w, y, 1)
                .unwrap()
                .with_depth(&mut depth)
                .unwrap();
            fb.clear(CLEAR);
            draw(&mut fb, &mesh, &g.mvp, &sh, &opts);
            assert_eq!(&row[..], &full.rgb[y * w..(y + 1) * w], "{mode:?} row {y}");
        }
    }
}

/// Minimal case of the span stepping precision: a screen-parallel quad (h
/// constant, so the span bound is 0) with s growing 0.99 texel per pixel,
/// Span32. Bound: uv error at most 2^-8 texel.
#[test]
fn span32_steps_keep_2_8_texel() {
    let pts = [
        [0.0, 0.0, 1.0],
        [128.0, 0.0, 1.0],
        [128.0, 8.0, 1.0],
        [0.0, 8.0, 1.0],
    ];
    let uv = [
        [0.0, 0.0],
        [128.0 * 0.99 / 4.0, 0.0],
        [128.0 * 0.99 / 4.0, 0.5],
        [0.0, 0.5],
    ];
    let g = window_geometry(128, 8, &pts, &uv, &[[0, 1, 2], [0, 2, 3]]);
    let (o, _) = run_texture(
        "span32",
        &g,
        [4, 4],
        &random_colors(16, 2),
        [Wrap::Repeat; 2],
        Filter::Nearest,
        Interp::Span32,
    );
    let u = o.uv.expect("uv");
    println!(
        "span32 uv max {:.5} texel (bound 2^-8 = {:.5}), worst {:?}",
        u.max_err,
        1.0 / 256.0,
        u.worst
    );
    assert!(
        u.max_excess <= 0.0,
        "span32: uv error {:.5} texel > 2^-8 (+{:.5}) at {:?}",
        u.max_err,
        u.max_excess,
        u.worst
    );
}

/// Minimal case of a span-mode row end: rows of exactly two pixels (a quad
/// 2 px wide), Span8. Both pixels are knots (the row's first and last), so
/// both are exact perspective. Bound: uv error at most 2^-8 texel.
#[test]
fn span8_two_pixel_rows_are_exact_at_both_ends() {
    let pts = [
        [10.0, 0.0, 1.0],
        [12.0, 0.0, 1.0],
        [12.0, 8.0, 1.0],
        [10.0, 8.0, 1.0],
    ];
    let uv = [[0.0, 0.0], [0.25, 0.0], [0.25, 0.5], [0.0, 0.5]];
    let g = window_geometry(32, 8, &pts, &uv, &[[0, 1, 2], [0, 2, 3]]);
    let (o, _) = run_texture(
        "two-pixel-rows",
        &g,
        [4, 4],
        &random_colors(16, 2),
        [Wrap::Repeat; 2],
        Filter::Nearest,
        Interp::Span8,
    );
    let u = o.uv.expect("uv");
    println!(
        "two-pixel rows, Span8: uv max {:.5} texel (bound 2^-8), worst {:?}",
        u.max_err, u.worst
    );
    assert!(
        u.max_excess <= 0.0,
        "two-pixel rows: uv error {:.5} texel > 2^-8 at {:?}",
        u.max_err,
        u.worst
    );
}
