//! Whole-pipeline tests of the core: fill rule, clipping, bands, bad input.

extern crate std;
use std::vec;
use std::vec::Vec;

use crate::target::DEPTH_FAR;
use crate::*;
use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb888, RgbColor};

/// xorshift64*: deterministic test randomness without dependencies.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn f(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
    }
}

/// How many triangles of `mesh` cover each pixel (each drawn alone).
fn coverage(mesh: &Mesh, mvp: &Mat4, w: usize, h: usize, cull: Cull) -> Vec<u32> {
    let mut count = vec![0u32; w * h];
    let mut px = vec![Gray8::BLACK; w * h];
    for t in mesh.indices() {
        let one = [*t];
        let single = Mesh::new(mesh.positions(), &one).unwrap();
        px.fill(Gray8::BLACK);
        let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
        let opts = DrawOptions {
            cull,
            ..Default::default()
        };
        draw(&mut fb, &single, mvp, &Flat(Gray8::WHITE), &opts);
        for (c, p) in count.iter_mut().zip(&px) {
            *c += u32::from(p.luma() > 0);
        }
    }
    count
}

/// A projection that puts clip (x, y) straight on the window: x, y in pixels,
/// with h taken from the vertex's z (so "random h" is random z here).
fn pixel_mvp(w: usize, h: usize) -> Mat4 {
    // clip = (2x/W - 1) * hz ... we want x_ndc = 2x/W - 1 for any h: multiply by h.
    // Use h = z: clip.x = (2/W) x z - z is not linear; instead the mesh stores
    // pre-multiplied positions (x*h, y*h) and h in z, see `premul`.
    let mut m = Mat4::IDENTITY;
    m.cols[0] = [2.0 / w as f32, 0.0, 0.0, 0.0];
    m.cols[1] = [0.0, -2.0 / h as f32, 0.0, 0.0];
    m.cols[2] = [-1.0, 1.0, 0.0, 1.0];
    m.cols[3] = [0.0, 0.0, 0.0, 0.0];
    m
}

/// Position whose window image is pixel point (x, y) with homogeneous h.
fn premul(x: f32, y: f32, h: f32) -> [f32; 3] {
    [x * h, y * h, h]
}

#[test]
fn closed_fan_covers_each_pixel_once() {
    let (w, h) = (64usize, 64usize);
    let mut rng = Rng(7);
    let n = 37;
    let mut pos = vec![premul(31.3, 30.7, 1.0)];
    for i in 0..n {
        let a = i as f32 / n as f32 * core::f32::consts::TAU;
        let (s, c) = fmath::sin_cos(a);
        pos.push(premul(31.3 + 60.0 * c, 30.7 + 60.0 * s, rng.f(0.2, 5.0)));
    }
    let tris: Vec<[u16; 3]> = (0..n as u16)
        .map(|i| [0, 1 + i, 1 + (i + 1) % n as u16])
        .collect();
    let mesh = Mesh::new(&pos, &tris).unwrap();
    let cov = coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None);
    assert!(
        cov.iter().all(|&c| c == 1),
        "{:?}",
        cov.iter().filter(|&&c| c != 1).count()
    );
}

#[test]
fn jittered_grid_with_random_h_is_watertight() {
    let (w, h) = (80usize, 60usize);
    for seed in 1..6 {
        let mut rng = Rng(seed);
        let (nx, ny) = (9usize, 7usize);
        let mut pos = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                // Border vertices sit outside the screen so the grid covers it all.
                let border = i == 0 || j == 0 || i == nx || j == ny;
                let jit = if border { 0.0 } else { 3.7 };
                let x = -8.0 + i as f32 * (w as f32 + 16.0) / nx as f32 + rng.f(-jit, jit);
                let y = -8.0 + j as f32 * (h as f32 + 16.0) / ny as f32 + rng.f(-jit, jit);
                pos.push(premul(x, y, rng.f(0.1, 10.0)));
            }
        }
        let mut tris = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let a = (j * (nx + 1) + i) as u16;
                let (b, c) = (a + 1, a + nx as u16 + 1);
                // Alternate the diagonal to get both orientations of shared edges.
                if (i + j) % 2 == 0 {
                    tris.push([a, c, b]);
                    tris.push([b, c, c + 1]);
                } else {
                    tris.push([a, c, c + 1]);
                    tris.push([a, c + 1, b]);
                }
            }
        }
        let mesh = Mesh::new(&pos, &tris).unwrap();
        let cov = coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None);
        let bad = cov.iter().filter(|&&c| c != 1).count();
        assert_eq!(bad, 0, "seed {seed}: {bad} pixels not covered exactly once");
    }
}

#[test]
fn edges_through_pixel_centres_follow_top_left_rule() {
    // Two triangles splitting a square whose edges run exactly through pixel centres.
    let (w, h) = (16usize, 16usize);
    let pos = [
        premul(2.5, 2.5, 1.0),
        premul(10.5, 2.5, 1.0),
        premul(2.5, 10.5, 1.0),
        premul(10.5, 10.5, 1.0),
    ];
    let tris = [[0u16, 2, 1], [1, 2, 3]];
    let mesh = Mesh::new(&pos, &tris).unwrap();
    let cov = coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None);
    for y in 0..h {
        for x in 0..w {
            // Top edge y = 2.5 and left edge x = 2.5 are in; bottom and right are out.
            let inside = (2..10).contains(&x) && (2..10).contains(&y);
            assert_eq!(cov[y * w + x], u32::from(inside), "pixel ({x}, {y})");
        }
    }
}

#[test]
fn snapping_rounds_to_nearest_256th() {
    let vp = vertex::Viewport::new(100, 100);
    let v = clip::ClipVertex::<0> {
        pos: [0.00001, 0.0, 0.0, 1.0],
        var: [],
    };
    let wv = vertex::to_window(&v, &vp).unwrap();
    assert_eq!((wv.x, wv.y), (50 * 256, 50 * 256));
    let v = clip::ClipVertex::<0> {
        pos: [-1.0 + 2.0 * (1.0 / 512.0 + 1e-5) / 100.0, 1.0, 0.0, 1.0],
        var: [],
    };
    assert_eq!(vertex::to_window(&v, &vp).unwrap().x, 1);
}

#[test]
fn back_faces_are_culled() {
    let (w, h) = (16usize, 16usize);
    // Clockwise on the y-down screen is counter-clockwise in GL's window: front.
    let pos = [
        premul(1.0, 1.0, 1.0),
        premul(14.0, 1.0, 1.0),
        premul(1.0, 14.0, 1.0),
    ];
    let front = Mesh::new(&pos, &[[0, 2, 1]]).unwrap();
    let back = Mesh::new(&pos, &[[0, 1, 2]]).unwrap();
    let mvp = pixel_mvp(w, h);
    assert!(coverage(&front, &mvp, w, h, Cull::Back).iter().sum::<u32>() > 50);
    assert_eq!(
        coverage(&back, &mvp, w, h, Cull::Back).iter().sum::<u32>(),
        0
    );
    assert!(coverage(&back, &mvp, w, h, Cull::None).iter().sum::<u32>() > 50);
}

fn camera(eye: [f32; 3], target: [f32; 3], near: f32, far: f32, w: usize, h: usize) -> Mat4 {
    Camera::look_at_perspective(
        eye,
        target,
        [0.0, 1.0, 0.0],
        60.0,
        w as f32 / h as f32,
        near,
        far,
    )
    .unwrap()
    .view_projection()
}

#[test]
fn huge_ground_quad_seen_from_just_above_renders() {
    let (w, h) = (64usize, 48usize);
    let pos = [
        [-500.0, 0.0, -500.0],
        [500.0, 0.0, -500.0],
        [-500.0, 0.0, 500.0],
        [500.0, 0.0, 500.0],
    ];
    let tris = [[0u16, 2, 1], [1, 2, 3]];
    let mesh = Mesh::new(&pos, &tris).unwrap();
    let mvp = camera([0.0, 0.01, 0.0], [0.0, 0.01, -1.0], 0.01, 1.0e4, w, h);
    let mut px = vec![Gray8::BLACK; w * h];
    let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
    let st = draw(
        &mut fb,
        &mesh,
        &mvp,
        &Flat(Gray8::WHITE),
        &DrawOptions::default(),
    );
    // Looking level: everything below the horizon (the middle row) is ground.
    for y in 0..h {
        for x in 0..w {
            let lit = px[y * w + x].luma() > 0;
            if y > h / 2 {
                assert!(lit, "ground missing at ({x}, {y}), {st:?}");
            }
            if y < h / 2 - 1 {
                assert!(!lit, "sky drawn at ({x}, {y})");
            }
        }
    }
    // The same with the camera inside the quad's far corner region: still watertight.
    let cov = coverage(&mesh, &mvp, w, h, Cull::None);
    assert!(cov.iter().all(|&c| c <= 1));
}

#[test]
fn near_plane_crossing_keeps_the_visible_part() {
    let (w, h) = (32usize, 32usize);
    // A wall through the eye's plane: one vertex behind the eye, then two.
    let mvp = camera([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], 0.1, 100.0, w, h);
    for pos in [
        [[-2.0, -1.0, -4.0], [2.0, -1.0, -4.0], [0.0, 1.0, 2.0f32]],
        [[-1.0, -1.0, -4.0], [2.0, -1.0, 2.0], [0.0, 2.0, 3.0f32]],
    ] {
        let mesh = Mesh::new(&pos, &[[0, 1, 2]]).unwrap();
        let cov = coverage(&mesh, &mvp, w, h, Cull::None);
        assert!(
            cov.iter().sum::<u32>() > 20,
            "{pos:?} {}",
            cov.iter().sum::<u32>()
        );
        assert!(cov.iter().all(|&c| c <= 1));
    }
}

#[test]
fn vertices_far_outside_screen_are_clipped_not_dropped() {
    let (w, h) = (32usize, 32usize);
    let big = 1.0e6f32;
    let pos = [
        premul(-big, -big, 1.0),
        premul(big, 16.0, 1.0),
        premul(-big, big, 1.0),
    ];
    let mesh = Mesh::new(&pos, &[[0, 1, 2]]).unwrap();
    let cov = coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None);
    assert!(
        cov.iter().all(|&c| c == 1),
        "a huge triangle over the screen covers all of it"
    );
}

#[test]
fn nan_inf_and_degenerate_are_skipped() {
    let (w, h) = (16usize, 16usize);
    let pos = [
        premul(1.0, 1.0, 1.0),
        premul(14.0, 1.0, 1.0),
        premul(1.0, 14.0, 1.0),
        premul(7.0, 1.0, 1.0),
    ];
    let mesh = Mesh::new(&pos, &[[0, 1, 3], [0, 0, 1]]).unwrap();
    let mut px = vec![Gray8::BLACK; w * h];
    let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
    let st = draw(
        &mut fb,
        &mesh,
        &pixel_mvp(w, h),
        &Flat(Gray8::WHITE),
        &DrawOptions::default(),
    );
    // Zero height: skipped before set-up (no pixel row inside), never drawn.
    assert_eq!((st.rasterized, st.pixels), (0, 0));
    assert_eq!(st.degenerate + st.offscreen, 2);
    // A matrix that overflows f32 gives infinities: skipped, nothing written.
    let mut m = pixel_mvp(w, h);
    m.cols[0][0] = f32::MAX;
    let mesh = Mesh::new(&pos, &[[0, 1, 2]]).unwrap();
    let st = draw(
        &mut fb,
        &mesh,
        &m,
        &Flat(Gray8::WHITE),
        &DrawOptions::default(),
    );
    assert_eq!(st.pixels, 0);
    assert_eq!(st.clipped_away, 1);
    assert!(Mesh::new(&[[f32::NAN, 0.0, 0.0]], &[]).is_err());
    assert!(Mesh::new(&[[f32::INFINITY, 0.0, 0.0]], &[]).is_err());
}

/// Positions, colours and triangles.
type Tables = (Vec<[f32; 3]>, Vec<[u8; 3]>, Vec<[u16; 3]>);

/// A scene with depth and colours to compare bands and full frames.
fn colour_scene() -> Tables {
    let mut rng = Rng(99);
    let mut pos = Vec::new();
    let mut col = Vec::new();
    let mut tris = Vec::new();
    for t in 0..60u16 {
        for _ in 0..3 {
            pos.push([rng.f(-3.0, 3.0), rng.f(-3.0, 3.0), rng.f(-4.0, 4.0)]);
            col.push([rng.next() as u8, rng.next() as u8, rng.next() as u8]);
        }
        tris.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    (pos, col, tris)
}

#[test]
fn bands_equal_full_frame_for_every_interpolation() {
    let (w, h) = (48usize, 40usize);
    let (pos, col, tris) = colour_scene();
    let mesh = Mesh::new(&pos, &tris).unwrap().with_colors(&col).unwrap();
    let mvp = camera([0.5, 1.0, 6.0], [0.0, 0.0, 0.0], 0.5, 20.0, w, h);
    let shader = VertexColor::<Rgb888>::new();
    for interp in [
        Interp::Affine,
        Interp::Span8,
        Interp::Span16,
        Interp::Span32,
        Interp::Perspective,
    ] {
        let opts = DrawOptions::new(interp, Cull::None);
        let mut full = vec![Rgb888::BLACK; w * h];
        let mut fd = vec![0u16; w * h];
        let mut fb = Framebuffer::new(&mut full, w, h, w)
            .unwrap()
            .with_depth(&mut fd)
            .unwrap();
        fb.clear(Rgb888::BLACK);
        draw(&mut fb, &mesh, &mvp, &shader, &opts);
        for rows in [1usize, 7, 16] {
            let mut banded = vec![Rgb888::BLACK; w * h];
            let mut y0 = 0;
            while y0 < h {
                let n = rows.min(h - y0);
                let mut bp = vec![Rgb888::BLACK; w * n];
                let mut bd = vec![0u16; w * n];
                let mut fb = Framebuffer::band(&mut bp, w, w, h, y0, n)
                    .unwrap()
                    .with_depth(&mut bd)
                    .unwrap();
                fb.clear(Rgb888::BLACK);
                draw(&mut fb, &mesh, &mvp, &shader, &opts);
                banded[y0 * w..(y0 + n) * w].copy_from_slice(&bp);
                y0 += n;
            }
            assert!(banded == full, "{interp:?} in bands of {rows}");
        }
    }
}

#[test]
fn depth_test_keeps_the_nearest() {
    let (w, h) = (16usize, 16usize);
    let mvp = camera([0.0, 0.0, 5.0], [0.0; 3], 0.5, 20.0, w, h);
    let pos = [
        [-2.0, -2.0, 1.0],
        [2.0, -2.0, 1.0],
        [0.0, 2.0, 1.0], // near, red
        [-2.0, -2.0, -1.0],
        [2.0, -2.0, -1.0],
        [0.0, 2.0, -1.0], // far, green
    ];
    let col = [
        [255, 0, 0],
        [255, 0, 0],
        [255, 0, 0],
        [0, 255, 0],
        [0, 255, 0],
        [0, 255, 0],
    ];
    let mesh = Mesh::new(&pos, &[[0, 1, 2], [3, 4, 5]])
        .unwrap()
        .with_colors(&col)
        .unwrap();
    let mut px = vec![Rgb888::BLACK; w * h];
    let mut d = vec![0u16; w * h];
    let mut fb = Framebuffer::new(&mut px, w, h, w)
        .unwrap()
        .with_depth(&mut d)
        .unwrap();
    fb.clear(Rgb888::BLACK);
    draw(
        &mut fb,
        &mesh,
        &mvp,
        &VertexColor::<Rgb888>::new(),
        &DrawOptions::default(),
    );
    assert_eq!(fb.pixel(8, 8), Some(Rgb888::RED));
    assert!(fb.depth_at(8, 8).unwrap() < DEPTH_FAR);
}

#[test]
fn perspective_is_exact_where_affine_is_not() {
    // A quad receding in depth with u from 0 to 1 (as a colour channel):
    // at the centre of the screen, perspective-correct u equals the analytic value.
    let (w, h) = (64usize, 64usize);
    let mvp = camera([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], 0.1, 100.0, w, h);
    let pos = [
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -9.0],
        [1.0, 1.0, -9.0],
    ];
    let col = [[0, 0, 0], [0, 0, 0], [255, 0, 0], [255, 0, 0]];
    let mesh = Mesh::new(&pos, &[[0, 1, 2], [1, 3, 2]])
        .unwrap()
        .with_colors(&col)
        .unwrap();
    let red_at = |interp| {
        let mut px = vec![Rgb888::BLACK; w * h];
        let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
        draw(
            &mut fb,
            &mesh,
            &mvp,
            &VertexColor::<Rgb888>::new(),
            &DrawOptions::new(interp, Cull::None),
        );
        (0..h).map(|y| px[y * w + 32].r()).collect::<Vec<u8>>()
    };
    let persp = red_at(Interp::Perspective);
    let affine = red_at(Interp::Affine);
    // Analytic: the ray through row y hits the plane at parameter t (0 at z=-1, 1 at z=-9).
    let f = 1.0 / (30.0f64.to_radians()).tan();
    let mut worst_p = 0.0f64;
    let mut worst_a = 0.0f64;
    for y in 0..h {
        let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
        // Point on plane: (y, z) = (-1 + 2t, -1 - 8t); projected ndc_y = f * y / -z.
        // ndc_y (1 + 8t) = f (-1 + 2t)  =>  t = (ndc_y + f) / (2f - 8 ndc_y)
        let t = (ndc_y + f) / (2.0 * f - 8.0 * ndc_y);
        if !(0.0..=1.0).contains(&t) || persp[y] == 0 && t > 0.01 {
            continue;
        }
        worst_p = worst_p.max((persp[y] as f64 - 255.0 * t).abs());
        worst_a = worst_a.max((affine[y] as f64 - 255.0 * t).abs());
    }
    assert!(worst_p <= 1.0, "perspective off by {worst_p}");
    assert!(
        worst_a > 20.0,
        "affine should be visibly wrong, off by {worst_a}"
    );
}

#[test]
fn bad_targets_are_errors() {
    let mut px = vec![Gray8::BLACK; 100];
    assert_eq!(
        Framebuffer::new(&mut px, 0, 10, 10).unwrap_err(),
        Error::ZeroSize
    );
    assert_eq!(
        Framebuffer::new(&mut px, 10, 0, 10).unwrap_err(),
        Error::ZeroSize
    );
    assert_eq!(
        Framebuffer::new(&mut px, 10, 10, 9).unwrap_err(),
        Error::StrideTooSmall {
            stride: 9,
            width: 10
        }
    );
    assert_eq!(
        Framebuffer::new(&mut px, 10, 11, 10).unwrap_err(),
        Error::SliceTooShort {
            len: 100,
            needed: 110
        }
    );
    assert!(matches!(
        Framebuffer::band(&mut px, 10, 10, 20, 15, 10),
        Err(Error::BandOutsideScreen { .. })
    ));
    assert!(matches!(
        Framebuffer::new(&mut px, 5000, 1, 5000),
        Err(Error::TooLarge { .. })
    ));
    let mut d = vec![0u16; 50];
    assert!(
        Framebuffer::new(&mut px, 10, 10, 10)
            .unwrap()
            .with_depth(&mut d)
            .is_err()
    );
    // A 1x1 target draws its one pixel.
    let mut one = [Gray8::BLACK];
    let mut fb = Framebuffer::new(&mut one, 1, 1, 1).unwrap();
    let pos = [
        premul(-1.0, -1.0, 1.0),
        premul(3.0, -1.0, 1.0),
        premul(-1.0, 3.0, 1.0),
    ];
    let mesh = Mesh::new(&pos, &[[0, 1, 2]]).unwrap();
    draw(
        &mut fb,
        &mesh,
        &pixel_mvp(1, 1),
        &Flat(Gray8::WHITE),
        &DrawOptions::default(),
    );
    assert_eq!(one[0], Gray8::WHITE);
}

#[test]
fn bad_meshes_are_errors() {
    let p = [[0.0f32; 3]; 3];
    assert!(matches!(
        Mesh::new(&p, &[[0, 1, 3]]),
        Err(Error::IndexOutOfRange { index: 3, .. })
    ));
    assert!(matches!(
        Mesh::new(&p, &[[0, 1, 2]])
            .unwrap()
            .with_uvs(&[[0.0; 2]; 2]),
        Err(Error::TableLength { table: "uv", .. })
    ));
    assert!(matches!(
        Mesh::new(&p, &[[0, 1, 2]])
            .unwrap()
            .with_uvs(&[[f32::NAN, 0.0]; 3]),
        Err(Error::NonFinite { table: "uv", .. })
    ));
    assert!(matches!(
        MeshBuf::<10, 10>::cube(),
        Err(Error::Capacity { .. })
    ));
}

#[test]
fn writes_stay_inside_the_stride_padding() {
    // Stride 20, width 12: the padding columns must never be written.
    let (w, h, stride) = (12usize, 10usize, 20usize);
    let mut px = vec![Gray8::new(7); stride * h];
    let mut fb = Framebuffer::new(&mut px, w, h, stride).unwrap();
    let pos = [
        premul(-50.0, -50.0, 1.0),
        premul(80.0, -5.0, 2.0),
        premul(-5.0, 90.0, 0.5),
    ];
    let mesh = Mesh::new(&pos, &[[0, 1, 2]]).unwrap();
    draw(
        &mut fb,
        &mesh,
        &pixel_mvp(w, h),
        &Flat(Gray8::WHITE),
        &DrawOptions::default(),
    );
    for y in 0..h {
        for x in w..stride {
            assert_eq!(px[y * stride + x], Gray8::new(7));
        }
    }
}

#[test]
fn floor_fixed_matches_f64() {
    let mut rng = Rng(5);
    for i in 0..20000 {
        let x = match i % 4 {
            0 => rng.f(-1.0, 1.0),
            1 => rng.f(-70000.0, 70000.0),
            2 => rng.f(-1e-6, 1e-6),
            _ => f32::from_bits(rng.next() as u32),
        };
        for frac in [0u32, 8, 12, 24, 32] {
            let got = fmath::floor_fixed(x, frac);
            let want = (f64::from(x) * 2f64.powi(frac as i32)).floor();
            let want = if want.is_nan() {
                0
            } else {
                want.clamp(i64::MIN as f64, i64::MAX as f64) as i64
            };
            assert!(
                got == want || want.abs() >= 1 << 62,
                "{x:e} {frac}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn binned_bands_equal_full_frame() {
    let (w, h) = (64usize, 48usize);
    let (pos, col, tris) = colour_scene();
    let mesh = Mesh::new(&pos, &tris).unwrap().with_colors(&col).unwrap();
    let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).unwrap();
    let smesh = sphere.mesh().unwrap();
    let shader = VertexColor::<Rgb888>::new();
    for (eye, cull) in [
        ([0.5, 1.0, 6.0], Cull::None),
        ([0.0, 0.3, 1.6], Cull::Back),
        ([0.0, 0.0, 0.9], Cull::Back),
    ] {
        let mvp = camera(eye, [0.0, 0.0, 0.0], 0.1, 20.0, w, h);
        let opts = DrawOptions::new(Interp::Span8, cull);
        let mut full = vec![Rgb888::BLACK; w * h];
        let mut fd = vec![0u16; w * h];
        let mut fb = Framebuffer::new(&mut full, w, h, w)
            .unwrap()
            .with_depth(&mut fd)
            .unwrap();
        fb.clear(Rgb888::BLACK);
        draw(&mut fb, &mesh, &mvp, &shader, &opts);
        draw(&mut fb, &smesh, &mvp, &Flat(Rgb888::GREEN), &opts);
        for rows in [1usize, 5, 16] {
            let mut s1 = vec![0u16; 4096];
            let mut s2 = vec![0u16; 8192];
            let b1 = Bins::<48>::new(&mut s1, &mesh, &mvp, &opts, w, h, rows).unwrap();
            let b2 = Bins::<48>::new(&mut s2, &smesh, &mvp, &opts, w, h, rows).unwrap();
            let mut banded = vec![Rgb888::BLACK; w * h];
            let mut bp = vec![Rgb888::BLACK; w * rows];
            let mut bd = vec![0u16; w * rows];
            for y0 in (0..h).step_by(rows) {
                let n = rows.min(h - y0);
                let mut fb = Framebuffer::band(&mut bp, w, w, h, y0, n)
                    .unwrap()
                    .with_depth(&mut bd)
                    .unwrap();
                fb.clear(Rgb888::BLACK);
                draw_binned(&mut fb, &mesh, &mvp, &shader, &opts, &b1);
                draw_binned(&mut fb, &smesh, &mvp, &Flat(Rgb888::GREEN), &opts, &b2);
                banded[y0 * w..(y0 + n) * w].copy_from_slice(&bp[..n * w]);
            }
            assert!(banded == full, "eye {eye:?} bands of {rows}");
        }
    }
    // Too little storage or too many bands is an error, not a panic.
    let mvp = camera([0.5, 1.0, 6.0], [0.0; 3], 0.1, 20.0, w, h);
    let mut tiny = [0u16; 3];
    assert!(matches!(
        Bins::<48>::new(&mut tiny, &mesh, &mvp, &DrawOptions::default(), w, h, 4),
        Err(Error::Capacity { .. })
    ));
    let mut s = vec![0u16; 4096];
    assert!(Bins::<2>::new(&mut s, &mesh, &mvp, &DrawOptions::default(), w, h, 4).is_err());
}

/// Texture coordinates as a colour (8 fractional bits of each), so a
/// mirrored or misplaced texture shows as different pixels.
struct UvProbe;
impl Shader<2> for UvProbe {
    type Color = Rgb888;
    fn triangle(&self, c: &[Corner; 3]) -> [[i32; 2]; 3] {
        c.map(|c| c.uv.map(|t| (t * 65536.0) as i32))
    }
    fn shade(&self, v: &[i32; 2]) -> Rgb888 {
        Rgb888::new((v[0] >> 8) as u8, (v[1] >> 8) as u8, (v[0] >> 16) as u8)
    }
}

/// The builders' closed meshes face outward: seen from outside, culling
/// back faces changes no pixel of a depth-tested frame (with the faces
/// wound inward it changes every one).
#[test]
fn culling_back_faces_of_closed_builder_meshes_changes_nothing() {
    let (w, h) = (96usize, 72usize);
    let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).unwrap();
    let cube = MeshBuf::<24, 12>::cube().unwrap();
    let render = |mesh: &Mesh, mvp: &Mat4, cull: Cull| {
        let mut px = vec![Rgb888::BLACK; w * h];
        let mut depth = vec![0u16; w * h];
        let mut fb = Framebuffer::new(&mut px, w, h, w)
            .unwrap()
            .with_depth(&mut depth)
            .unwrap();
        fb.clear(Rgb888::BLACK);
        let opts = DrawOptions::new(Interp::Perspective, cull);
        let stats = draw(&mut fb, mesh, mvp, &UvProbe, &opts);
        (px, depth, stats)
    };
    for (name, mesh) in [
        ("sphere", sphere.mesh().unwrap()),
        ("cube", cube.mesh().unwrap()),
    ] {
        for eye in [
            [0.0, 0.0, 4.0],
            [3.0, 2.0, 2.5],
            [-2.0, -3.0, 1.0],
            [0.1, 5.0, 0.2],
            [0.0, 0.4, -2.2],
        ] {
            let mvp = camera(eye, [0.0; 3], 0.1, 20.0, w, h);
            let (none, zn, _) = render(&mesh, &mvp, Cull::None);
            let (back, zb, stats) = render(&mesh, &mvp, Cull::Back);
            let covered = back.iter().filter(|p| **p != Rgb888::BLACK).count();
            assert!(covered > 300, "{name} from {eye:?}: {covered} px");
            assert!(stats.culled > 0, "{name} from {eye:?}: nothing culled");
            // A pixel may differ only where a back face drawn earlier has the
            // same u16 depth as the front face (a tie at a silhouette edge,
            // which less-than gives to the first drawn): the depth is then
            // equal in both frames. A back face drawn in front of the front
            // faces (inward winding) shows as a smaller depth without culling.
            let mut ties = 0;
            for i in 0..w * h {
                if none[i] != back[i] {
                    assert_eq!(
                        zn[i], zb[i],
                        "{name} from {eye:?}: pixel {i} not a depth tie"
                    );
                    ties += 1;
                }
            }
            assert!(
                ties * 500 <= covered,
                "{name} from {eye:?}: {ties} ties of {covered} pixels"
            );
        }
    }
}

/// Records, per triangle, its corners' range of each varying and counts the
/// shaded pixels whose varyings fall outside it.
struct RangeProbe {
    range: core::cell::Cell<[[i32; 2]; 2]>,
    shaded: core::cell::Cell<u32>,
    outside: core::cell::Cell<u32>,
}
impl Shader<2> for RangeProbe {
    type Color = Rgb888;
    fn triangle(&self, c: &[Corner; 3]) -> [[i32; 2]; 3] {
        let v = c.map(|c| [(c.uv[0] * 65536.0) as i32, (c.uv[1] * 65536.0) as i32]);
        let r = [0, 1].map(|k| {
            [
                v[0][k].min(v[1][k]).min(v[2][k]),
                v[0][k].max(v[1][k]).max(v[2][k]),
            ]
        });
        self.range.set(r);
        v
    }
    fn shade(&self, v: &[i32; 2]) -> Rgb888 {
        let r = self.range.get();
        self.shaded.set(self.shaded.get() + 1);
        if (0..2).any(|k| v[k] < r[k][0] || v[k] > r[k][1]) {
            self.outside.set(self.outside.get() + 1);
        }
        Rgb888::WHITE
    }
}

/// No varying leaves its triangle's corner range, in any mode: a 255 x 255
/// cell grid seen from 20 units (cells far under a pixel, 1/h different at
/// the corners), and random slivers under 1/256 px thin.
#[test]
fn varyings_stay_within_their_corners() {
    let (w, h) = (64usize, 48usize);
    let n = 255usize;
    let (mut gpos, mut guv, mut gtri) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=n {
        for i in 0..=n {
            let (x, z) = (
                i as f32 / n as f32 * 20.0 - 10.0,
                j as f32 / n as f32 * 20.0 - 10.0,
            );
            gpos.push([x, 0.0, z]);
            guv.push([x * 15.0, z * 15.0]);
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = (j * (n + 1) + i) as u16;
            let (b, c) = (a + 1, a + n as u16 + 1);
            gtri.push([a, c, b]);
            gtri.push([b, c, c + 1]);
        }
    }
    let grid = Mesh::new(&gpos, &gtri).unwrap().with_uvs(&guv).unwrap();
    let mut rng = Rng(99);
    let mut pos = Vec::new();
    let mut uv = Vec::new();
    let mut tris = Vec::new();
    for i in 0..400u16 {
        let (x, y) = (rng.f(0.0, 64.0), rng.f(0.0, 48.0));
        let (dx, dy) = (rng.f(-30.0, 30.0), rng.f(-30.0, 30.0));
        let t = rng.f(0.0, 0.004);
        let hs = [rng.f(0.3, 3.0), rng.f(0.3, 3.0), rng.f(0.3, 3.0)];
        pos.push(premul(x, y, hs[0]));
        pos.push(premul(x + dx, y + dy, hs[1]));
        pos.push(premul(x + dx * 0.5 - dy * t, y + dy * 0.5 + dx * t, hs[2]));
        for _ in 0..3 {
            uv.push([rng.f(-50.0, 50.0), rng.f(-50.0, 50.0)]);
        }
        tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    let slivers = Mesh::new(&pos, &tris).unwrap().with_uvs(&uv).unwrap();
    let grid_mvp = camera([0.0, 8.0, 18.0], [0.0; 3], 0.5, 100.0, w, h);
    for (name, mesh, mvp) in [
        ("grid", grid, grid_mvp),
        ("slivers", slivers, pixel_mvp(w, h)),
    ] {
        for interp in Interp::ALL {
            let probe = RangeProbe {
                range: Default::default(),
                shaded: Default::default(),
                outside: Default::default(),
            };
            let mut px = vec![Rgb888::BLACK; w * h];
            let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
            let opts = DrawOptions::new(interp, Cull::None);
            draw(&mut fb, &mesh, &mvp, &probe, &opts);
            assert!(
                probe.shaded.get() > 100,
                "{name} {interp:?}: {} px",
                probe.shaded.get()
            );
            assert_eq!(
                probe.outside.get(),
                0,
                "{name} {interp:?}: {} of {} pixels outside their corners' range",
                probe.outside.get(),
                probe.shaded.get()
            );
        }
    }
}

/// The UV sphere is watertight seen up close (seam and poles included):
/// drawn triangle by triangle, no pixel is covered twice and none is missed.
#[test]
fn uv_sphere_close_up_is_watertight() {
    let (w, h) = (160usize, 120usize);
    let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).unwrap();
    let mesh = sphere.mesh().unwrap();
    // Close to the seam (theta = 0, the +x side) and to each pole.
    for eye in [
        [1.0002, 0.0, 0.0],
        [1.0005, 0.1, 0.0001],
        [0.0001, 1.0002, 0.00005],
        [0.00005, -1.0003, -0.0001],
    ] {
        let mvp = camera(eye, [0.0; 3], 0.00001, 10.0, w, h);
        for cull in [Cull::Back, Cull::None] {
            let cov = coverage(&mesh, &mvp, w, h, cull);
            // This close the sphere fills the view (its horizon is 50 degrees
            // or more off axis): every pixel is covered by one front face
            // (and, without culling, one back face).
            let expect = if cull == Cull::Back { 1 } else { 2 };
            let missed = cov.iter().filter(|&&c| c < expect).count();
            let twice = cov.iter().filter(|&&c| c > expect).count();
            assert_eq!(
                (missed, twice),
                (0, 0),
                "eye {eye:?} {cull:?}: pixels missed, drawn twice"
            );
        }
    }
}

/// The public stage functions check their input: window vertices beyond
/// the subpixel range, unsnapped coordinates past 2^14 px and depths
/// outside the u16 range are skipped, without overflow (this runs with
/// debug assertions).
#[test]
fn stage_functions_skip_what_the_vertex_stage_cannot_produce() {
    use crate::setup::{ATTR_FINE_LIMIT, SUBPIXEL_LIMIT, Skip, bounds, setup};
    use crate::vertex::{Viewport, WinVertex};
    let vp = Viewport::new(64, 48);
    let v = |x: i32, y: i32, fx: i32, fy: i32, z: i32| WinVertex {
        x,
        y,
        fx,
        fy,
        z,
        inv_h: 1.0,
        var: [0i32; 1],
    };
    let ok = [
        v(0, 0, 0, 0, 0),
        v(5000, 0, 5000 << 8, 0, 0),
        v(0, 5000, 0, 5000 << 8, 0),
    ];
    assert!(setup([&ok[0], &ok[1], &ok[2]], Cull::None, true, &vp, (0, 47)).is_ok());
    for bad in [
        v(i32::MAX, 0, 0, 0, 0),
        v(i32::MIN, i32::MIN, 0, 0, 0),
        v(SUBPIXEL_LIMIT, 0, 0, 0, 0),
        v(0, 0, ATTR_FINE_LIMIT, 0, 0),
        v(0, 0, 0, i32::MIN, 0),
        v(0, 0, 0, 0, -1),
        v(0, 0, 0, 0, i32::MAX),
    ] {
        let r = setup([&bad, &ok[1], &ok[2]], Cull::None, true, &vp, (0, 47));
        assert_eq!(r.err(), Some(Skip::Offscreen), "{bad:?}");
    }
    let huge = [(i32::MAX, i32::MAX), (i32::MIN, 0), (0, i32::MIN)];
    assert_eq!(
        bounds(huge, Cull::None, &vp, (0, 47)).err(),
        Some(Skip::Offscreen)
    );
}
