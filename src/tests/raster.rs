//! Coverage and clipping: the fill rule, watertightness, culling, the near
//! plane, far-off vertices and bad input.

use super::*;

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
    for cov in coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None) {
        assert!(
            cov.iter().all(|&c| c == 1),
            "{:?}",
            cov.iter().filter(|&&c| c != 1).count()
        );
    }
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
        for (path, cov) in coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None)
            .iter()
            .enumerate()
        {
            let bad = cov.iter().filter(|&&c| c != 1).count();
            assert_eq!(
                bad, 0,
                "seed {seed} path {path}: {bad} pixels not covered exactly once"
            );
        }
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
    for cov in coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None) {
        for y in 0..h {
            for x in 0..w {
                // Top edge y = 2.5 and left edge x = 2.5 are in; bottom and right are out.
                let inside = (2..10).contains(&x) && (2..10).contains(&y);
                assert_eq!(cov[y * w + x], u32::from(inside), "pixel ({x}, {y})");
            }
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
    let sum = |c: [Vec<u32>; 2]| c.map(|c| c.iter().sum::<u32>());
    assert!(
        sum(coverage(&front, &mvp, w, h, Cull::Back))
            .iter()
            .all(|&s| s > 50)
    );
    assert_eq!(sum(coverage(&back, &mvp, w, h, Cull::Back)), [0, 0]);
    assert!(
        sum(coverage(&back, &mvp, w, h, Cull::None))
            .iter()
            .all(|&s| s > 50)
    );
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
    for cov in coverage(&mesh, &mvp, w, h, Cull::None) {
        assert!(cov.iter().all(|&c| c <= 1));
    }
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
        for cov in coverage(&mesh, &mvp, w, h, Cull::None) {
            assert!(
                cov.iter().sum::<u32>() > 20,
                "{pos:?} {}",
                cov.iter().sum::<u32>()
            );
            assert!(cov.iter().all(|&c| c <= 1));
        }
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
    for cov in coverage(&mesh, &pixel_mvp(w, h), w, h, Cull::None) {
        assert!(
            cov.iter().all(|&c| c == 1),
            "a huge triangle over the screen covers all of it"
        );
    }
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
