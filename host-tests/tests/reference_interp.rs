//! Attribute interpolation (perspective, affine, spans), clipping and depth
//! of the f64 reference against values computed by hand.

use fixel_host_tests::reference::{
    DrawCall, Filter, Interp, M4, RefImage, RefMaterial, RefScene, RefTexture, RefVertex,
};

/// gluPerspective in f64 with fovy 90 degrees and aspect 1: h = -z.
fn projection(near: f64, far: f64) -> M4 {
    let mut m = M4 {
        cols: [[0.0; 4]; 4],
    };
    m.cols[0][0] = 1.0;
    m.cols[1][1] = 1.0;
    m.cols[2][2] = (far + near) / (near - far);
    m.cols[2][3] = -1.0;
    m.cols[3][2] = 2.0 * far * near / (near - far);
    m
}

/// A 1x1 texture: records uv without caring about colour.
fn uv_material() -> RefMaterial {
    RefMaterial::Texture(RefTexture::from_rgb(
        1,
        1,
        &[[200, 100, 50]],
        Filter::Nearest,
    ))
}

fn v(p: [f64; 3], uv: [f64; 2]) -> RefVertex {
    RefVertex::new(p, uv)
}

/// The floor quad y = -1, x in [-1, 1], z in [-6, -2] seen from the origin;
/// v = 0 at the near edge, 1 at the far edge.
fn floor(interp: Interp) -> RefImage {
    let (a, b) = (
        v([-1.0, -1.0, -2.0], [0.0, 0.0]),
        v([1.0, -1.0, -2.0], [1.0, 0.0]),
    );
    let (c, d) = (
        v([1.0, -1.0, -6.0], [1.0, 1.0]),
        v([-1.0, -1.0, -6.0], [0.0, 1.0]),
    );
    RefScene::new(64, 64)
        .with_interp(interp)
        .draw(
            DrawCall::new(vec![[a, b, c], [a, c, d]], uv_material())
                .with_view_projection(projection(1.0, 10.0)),
        )
        .render()
}

/// Normalised device coordinates of a pixel centre of a 64x64 screen.
fn ndc(x: u32, y: u32) -> (f64, f64) {
    (
        (f64::from(x) + 0.5) / 32.0 - 1.0,
        1.0 - (f64::from(y) + 0.5) / 32.0,
    )
}

#[test]
fn perspective_uv_on_a_receding_floor_is_analytic() {
    let img = floor(Interp::Perspective);
    let (near, far) = (1.0, 10.0);
    let mut n = 0;
    for y in 0..64 {
        for x in 0..64 {
            let i = img.index(x, y);
            let (xn, yn) = ndc(x, y);
            // The ray through the pixel meets y = -1 at z = 1 / yn.
            let z = 1.0 / yn;
            let px = xn * -z;
            let expect_cov = yn < 0.0 && (-6.0..=-2.0).contains(&z) && px.abs() <= 1.0;
            if img.edge_dist[i] > 1e-9 {
                assert_eq!(img.covered[i], expect_cov, "({x}, {y})");
            }
            if !img.covered[i] {
                continue;
            }
            let uv = img.uv[i].unwrap();
            assert!((uv[0] - (px + 1.0) / 2.0).abs() < 1e-12, "u at ({x}, {y})");
            assert!((uv[1] - (z + 2.0) / -4.0).abs() < 1e-12, "v at ({x}, {y})");
            // zw = (z_clip / h + 1) / 2 with z_clip / h = -a - b / z.
            let a = (far + near) / (near - far);
            let b = 2.0 * far * near / (near - far);
            let zw = (-a - b / z + 1.0) / 2.0;
            assert!(
                (img.depth[i] - zw * 65535.0).abs() < 1e-7,
                "depth at ({x}, {y})"
            );
            n += 1;
        }
    }
    // Rows 37..=47 (the far edge at yw = 37.33, the near at 48), narrowing columns.
    assert!(n > 100, "{n}");
}

#[test]
fn affine_floor_is_the_notes_reparametrisation() {
    let (p, a) = (floor(Interp::Perspective), floor(Interp::Affine));
    let (hr, hl) = (2.0, 6.0);
    let mut max_gap: f64 = 0.0;
    for i in 0..p.len() {
        assert_eq!(p.covered[i], a.covered[i]);
        let (Some(up), Some(ua)) = (p.uv[i], a.uv[i]) else {
            continue;
        };
        let y = (i / 64) as f64 + 0.5;
        // Affine v is linear in screen y: 0 at yw = 48, 1 at yw = 112 / 3.
        assert!((ua[1] - (48.0 - y) / (48.0 - 112.0 / 3.0)).abs() < 1e-12);
        // Notes 11.4: screen parameter s = h_R t / (h_r + t (h_R - h_r)).
        let t = up[1];
        assert!((ua[1] - hl * t / (hr + t * (hl - hr))).abs() < 1e-12);
        max_gap = max_gap.max(ua[1] - t);
    }
    // The largest gap over the quad is d (sqrt r - 1) / (sqrt r + 1) with
    // d = 1 (v's extent) and r = 3: 0.2679...; pixel centres come close.
    let bound = (3f64.sqrt() - 1.0) / (3f64.sqrt() + 1.0);
    assert!(
        max_gap <= bound + 1e-12 && max_gap > bound - 0.01,
        "{max_gap} vs {bound}"
    );
}

/// A wall x = -1 receding along z, so that u varies in perspective along rows.
fn wall(interp: Interp) -> RefImage {
    let t = [
        v([-1.0, -1.0, -1.5], [0.0, 1.0]),
        v([-1.0, -1.0, -8.0], [8.0, 1.0]),
        v([-1.0, 1.0, -1.5], [0.0, 0.0]),
    ];
    RefScene::new(64, 64)
        .with_interp(interp)
        .draw(DrawCall::new(vec![t], uv_material()).with_view_projection(projection(1.0, 10.0)))
        .render()
}

#[test]
fn spans_are_exact_at_knots_and_linear_between() {
    let p = wall(Interp::Perspective);
    assert_eq!(wall(Interp::Span(1)).uv, p.uv);
    for n in [8u32, 16, 32] {
        let s = wall(Interp::Span(n));
        assert_eq!(s.covered, p.covered);
        let mut knots = 0;
        for y in 0..64u32 {
            let row: Vec<u32> = (0..64).filter(|&x| p.covered[p.index(x, y)]).collect();
            let (Some(&xs), Some(&xe)) = (row.first(), row.last()) else {
                continue;
            };
            assert_eq!(row.len() as u32, xe - xs + 1, "a triangle's row is one run");
            let at = |img: &RefImage, x: u32| img.uv[img.index(x, y)].unwrap();
            for &x in &row {
                let k0 = xs + (x - xs) / n * n;
                let k1 = (k0 + n).min(xe);
                if x == k0 || x == xe {
                    assert_eq!(at(&s, x), at(&p, x), "knot ({x}, {y})");
                    knots += 1;
                    continue;
                }
                let t = f64::from(x - k0) / f64::from(k1 - k0);
                for c in 0..2 {
                    let lin = at(&p, k0)[c] + t * (at(&p, k1)[c] - at(&p, k0)[c]);
                    assert!((at(&s, x)[c] - lin).abs() < 1e-12, "({x}, {y})");
                }
            }
        }
        assert!(knots > 20);
    }
    // And affine differs from perspective visibly on this wall.
    let a = wall(Interp::Affine);
    let gap = (0..p.len())
        .filter_map(|i| Some((a.uv[i]?[0] - p.uv[i]?[0]).abs()))
        .fold(0.0, f64::max);
    assert!(gap > 1.0, "{gap}");
}

/// Solves for the point on the plane y = -1 seen at NDC (xn, yn) through
/// `mvp`; returns (x, z, clip).
fn floor_hit(mvp: &M4, xn: f64, yn: f64) -> (f64, f64, [f64; 4]) {
    let row = |r: usize| [0, 1, 2, 3].map(|c| mvp.cols[c][r]);
    let (r0, r1, r3) = (row(0), row(1), row(3));
    // (r0 - xn r3) . (x, -1, z, 1) = 0 and (r1 - yn r3) . (x, -1, z, 1) = 0.
    let e = |r: [f64; 4], k: f64| [0, 1, 2, 3].map(|c| r[c] - k * r3[c]);
    let (a, b) = (e(r0, xn), e(r1, yn));
    let (ca, cb) = (a[3] - a[1], b[3] - b[1]);
    let det = a[0] * b[2] - a[2] * b[0];
    let x = (-ca * b[2] + a[2] * cb) / det;
    let z = (-a[0] * cb + ca * b[0]) / det;
    (x, z, mvp.transform([x, -1.0, z]))
}

fn in_tri(t: [[f64; 2]; 3], p: [f64; 2]) -> bool {
    let o =
        |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    let s = [o(t[0], t[1]), o(t[1], t[2]), o(t[2], t[0])];
    s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)
}

#[test]
fn near_plane_crossed_by_one_and_by_two_vertices() {
    let cam = fixel::Camera::look_at_perspective(
        [0.0, 0.0, 0.0],
        [0.0, -1.0, -1.5],
        [0.0, 1.0, 0.0],
        90.0,
        1.0,
        1.2,
        30.0,
    )
    .unwrap();
    let vp = M4::from_camera(&cam);
    let one = [[-3.0, -5.0], [3.0, -5.0], [0.0, 1.5]];
    let two = [[-3.0, 0.5], [3.0, 0.5], [0.5, -7.0]];
    for xz in [one, two] {
        let tri = xz.map(|[x, z]| v([x, -1.0, z], [x, z]));
        // The near plane really cuts: some vertices are in front, some not.
        let behind = tri
            .iter()
            .filter(|c| {
                let q = vp.transform(c.position);
                q[2] < -q[3]
            })
            .count();
        assert!((1..=2).contains(&behind), "{behind}");
        let img = RefScene::new(64, 64)
            .draw(DrawCall::new(vec![tri], uv_material()).with_view_projection(vp))
            .render();
        let mut n = 0;
        for y in 0..64 {
            for x in 0..64 {
                let i = img.index(x, y);
                let (xn, yn) = ndc(x, y);
                let (px, pz, q) = floor_hit(&vp, xn, yn);
                let visible = q[3] > 0.0 && q[2] >= -q[3] && q[2] <= q[3];
                let expect = visible && in_tri(xz, [px, pz]);
                if img.edge_dist[i] > 1e-6 {
                    assert_eq!(img.covered[i], expect, "({x}, {y}) behind {behind}");
                }
                if img.covered[i] {
                    let uv = img.uv[i].unwrap();
                    assert!(
                        (uv[0] - px).abs() < 1e-9 && (uv[1] - pz).abs() < 1e-9,
                        "({x}, {y})"
                    );
                    n += 1;
                }
            }
        }
        assert!(n > 200, "{n}");
        // The near-plane cut is on screen: some covered pixels touch the near plane (zw = 0).
        let dmin = (0..img.len())
            .filter(|&i| img.covered[i])
            .map(|i| img.depth[i])
            .fold(f64::INFINITY, f64::min);
        assert!(dmin < 2000.0, "{dmin}");
    }
}

fn quad_at(zw: f64, color: [u8; 3]) -> DrawCall {
    let c = |x: f64, y: f64| RefVertex::new([x, y, 2.0 * zw - 1.0], [0.0; 2]);
    DrawCall::new(
        vec![
            [c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0)],
            [c(-1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)],
        ],
        RefMaterial::Flat(color),
    )
}

#[test]
fn depth_less_than_first_wins_ties() {
    let (red, green) = ([255, 0, 0], [0, 255, 0]);
    for depth in [true, false] {
        let near_last = RefScene::new(16, 8)
            .with_depth(depth)
            .draw(quad_at(0.75, red))
            .draw(quad_at(0.25, green))
            .render();
        let near_first = RefScene::new(16, 8)
            .with_depth(depth)
            .draw(quad_at(0.25, green))
            .draw(quad_at(0.75, red))
            .render();
        assert!(near_last.rgb.pixels().all(|p| p.0 == green));
        let expect = if depth { green } else { red };
        assert!(near_first.rgb.pixels().all(|p| p.0 == expect));
        if depth {
            assert!(
                near_first
                    .depth
                    .iter()
                    .all(|&d| (d - 0.25 * 65535.0).abs() < 1e-9)
            );
            assert!(
                near_first
                    .depth_gap
                    .iter()
                    .all(|&g| (g - 0.5 * 65535.0).abs() < 1e-9)
            );
        } else {
            assert!(near_first.depth_gap.iter().all(|&g| g == f64::INFINITY));
        }
        assert!(near_first.coverage_count.iter().all(|&c| c == 2));
    }
    // A tie: the first drawn stays.
    let tie = RefScene::new(8, 8)
        .with_depth(true)
        .draw(quad_at(0.5, red))
        .draw(quad_at(0.5, green))
        .render();
    assert!(tie.rgb.pixels().all(|p| p.0 == red));
    assert!(tie.depth_gap.iter().all(|&g| g == 0.0));
    // The far plane itself: d = 65535 is not less than the cleared value.
    let far = RefScene::new(8, 8)
        .with_depth(true)
        .draw(quad_at(1.0, red))
        .render();
    assert_eq!(far.covered_count(), 0);
    assert!(far.depth_gap.iter().all(|&g| g == 0.0));
}
