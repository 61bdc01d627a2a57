//! Coverage, top-left rule, culling, clipping and edge distances of the f64 reference.

use fixel_host_tests::reference::{
    Cull, DrawCall, EDGE_DIST_CAP, M4, RefImage, RefMaterial, RefScene, RefVertex, raster,
};

const WHITE: RefMaterial = RefMaterial::Flat([255; 3]);

/// A triangle given in window coordinates of a `w x h` screen.
fn win_tri(w: u32, h: u32, p: [[f64; 2]; 3]) -> [RefVertex; 3] {
    p.map(|q| RefVertex::window(w, h, q[0], q[1], 0.5, [0.0; 2]))
}

fn scene(w: u32, h: u32, tris: Vec<[RefVertex; 3]>) -> RefImage {
    RefScene::new(w, h)
        .draw(DrawCall::new(tris, WHITE))
        .render()
}

/// Small deterministic generator for test data.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn full_screen_pair_covers_every_pixel_once() {
    for (w, h) in [(64, 64), (64, 48), (1, 1), (7, 3)] {
        let c = |x: f64, y: f64| RefVertex::new([x, y, 0.0], [0.0; 2]);
        let tris = vec![
            [c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0)],
            [c(-1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)],
        ];
        let img = scene(w, h, tris);
        assert!(img.coverage_count.iter().all(|&n| n == 1), "{w}x{h}");
    }
}

#[test]
fn shared_diagonal_through_centres_goes_to_the_left_edge() {
    // 64x64: the diagonal from window (0, 64) to (64, 0) passes through the
    // centres (k + 0.5, 63.5 - k). It is the upper-left side, so a left edge
    // (d.y < 0 in the positive orientation), of the lower-right triangle only.
    let c = |x: f64, y: f64| RefVertex::new([x, y, 0.0], [0.0; 2]);
    let img = RefScene::new(64, 64)
        .draw(DrawCall::new(
            vec![[c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0)]],
            RefMaterial::Flat([255, 0, 0]),
        ))
        .draw(DrawCall::new(
            vec![[c(-1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)]],
            RefMaterial::Flat([0, 255, 0]),
        ))
        .render();
    for k in 0..64u32 {
        let i = img.index(k, 63 - k);
        assert_eq!(img.coverage_count[i], 1);
        assert_eq!(img.edge_dist[i], 0.0);
        // The upper-left triangle (draw 1) has its right edge there: not drawn.
        assert_eq!(img.tri[i].unwrap().draw, 0, "pixel ({k}, {})", 63 - k);
    }
}

#[test]
fn top_left_rule_on_a_single_pixel() {
    // A 2x2-pixel square split in two; pixel centres of a 4x4 screen at 0.5..3.5.
    // Square [0.5, 2.5]^2: its left and top boundaries pass through centres.
    let sq = |x0: f64, y0: f64, x1: f64, y1: f64| {
        vec![
            win_tri(4, 4, [[x0, y0], [x1, y0], [x1, y1]]),
            win_tri(4, 4, [[x0, y0], [x1, y1], [x0, y1]]),
        ]
    };
    let img = scene(4, 4, sq(0.5, 0.5, 2.5, 2.5));
    let covered: Vec<(u32, u32)> = (0..4)
        .flat_map(|y| (0..4).map(move |x| (x, y)))
        .filter(|&(x, y)| img.covered[img.index(x, y)])
        .collect();
    // Centres on x = 0.5 and y = 0.5 are on the left/top edges: in; on x = 2.5, y = 2.5: out.
    assert_eq!(covered, vec![(0, 0), (1, 0), (0, 1), (1, 1)]);
    assert!(img.coverage_count.iter().all(|&n| n <= 1));
}

#[test]
fn grid_with_edges_through_centres_is_watertight() {
    // Vertices on pixel centres: every vertical, horizontal and diagonal edge
    // passes through centres.
    let (w, h) = (64u32, 64u32);
    let mut tris = Vec::new();
    let mut rng = Lcg(7);
    for j in 0..7 {
        for i in 0..7 {
            let (x0, y0) = (0.5 + 9.0 * i as f64, 0.5 + 9.0 * j as f64);
            let (x1, y1) = (x0 + 9.0, y0 + 9.0);
            // Alternate diagonals and winding.
            if rng.next() < 0.5 {
                tris.push(win_tri(w, h, [[x0, y0], [x1, y0], [x1, y1]]));
                tris.push(win_tri(w, h, [[x0, y1], [x1, y1], [x0, y0]]));
            } else {
                tris.push(win_tri(w, h, [[x0, y0], [x1, y0], [x0, y1]]));
                tris.push(win_tri(w, h, [[x1, y1], [x0, y1], [x1, y0]]));
            }
        }
    }
    let img = scene(w, h, tris);
    for y in 0..h {
        for x in 0..w {
            // Region [0.5, 63.5)^2 by the top-left rule.
            let inside = (0..63).contains(&x) && (0..63).contains(&y);
            assert_eq!(
                img.coverage_count[img.index(x, y)],
                u32::from(inside),
                "({x}, {y})"
            );
        }
    }
}

/// Crossing-number point-in-polygon test, independent of the rasterizer.
fn in_polygon(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

#[test]
fn random_fan_covers_each_pixel_once() {
    let (w, h) = (64u32, 48u32);
    for seed in 1..6 {
        let mut rng = Lcg(seed);
        let centre = [32.0 + 4.0 * rng.next(), 24.0 + 4.0 * rng.next()];
        let n = 17;
        // Points around the centre, some snapped to half pixels (edges through centres).
        let ring: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * (k as f64 + 0.8 * rng.next()) / n as f64;
                let r = 6.0 + 40.0 * rng.next();
                let mut p = [centre[0] + r * a.cos(), centre[1] + r * a.sin()];
                if k % 3 == 0 {
                    p = p.map(|c| (c * 2.0).round() / 2.0);
                }
                p
            })
            .collect();
        let tris: Vec<_> = (0..n)
            .map(|k| win_tri(w, h, [centre, ring[k], ring[(k + 1) % n]]))
            .collect();
        let img = scene(w, h, tris);
        let mut checked = 0;
        for y in 0..h {
            for x in 0..w {
                let i = img.index(x, y);
                assert!(
                    img.coverage_count[i] <= 1,
                    "seed {seed} ({x}, {y}) covered twice"
                );
                if img.edge_dist[i] > 1e-9 {
                    let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                    assert_eq!(
                        img.covered[i],
                        in_polygon(&ring, p),
                        "seed {seed} ({x}, {y})"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 2500);
    }
}

#[test]
fn covered_count_is_close_to_area() {
    let (w, h) = (512u32, 512u32);
    let mut rng = Lcg(3);
    for _ in 0..4 {
        let p: [[f64; 2]; 3] = [0, 1, 2].map(|_| [512.0 * rng.next(), 512.0 * rng.next()]);
        let img = scene(w, h, vec![win_tri(w, h, p)]);
        let area = raster::signed_area(p).abs() / 2.0;
        let perimeter: f64 = (0..3)
            .map(|k| {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                (b[0] - a[0]).hypot(b[1] - a[1])
            })
            .sum();
        let count = img.covered_count() as f64;
        assert!(
            (count - area).abs() <= perimeter / 2.0 + 4.0,
            "count {count} area {area} perimeter {perimeter}"
        );
    }
}

#[test]
fn zero_area_triangles_are_not_drawn() {
    let img = scene(
        16,
        16,
        vec![
            win_tri(16, 16, [[0.5, 0.5], [8.5, 8.5], [15.5, 15.5]]),
            win_tri(16, 16, [[3.5, 3.5], [3.5, 3.5], [12.0, 1.0]]),
        ],
    );
    assert_eq!(img.covered_count(), 0);
    // Zero-area triangles are thin: their edges still count for edge_dist.
    assert_eq!(img.edge_dist[img.index(4, 4)], 0.0);
}

#[test]
fn gl_counter_clockwise_is_front() {
    let c = |x: f64, y: f64| RefVertex::new([x, y, 0.0], [0.0; 2]);
    let ccw = [c(-0.5, -0.5), c(0.5, -0.5), c(0.0, 0.5)];
    let cw = [ccw[0], ccw[2], ccw[1]];
    let draw = |t: [RefVertex; 3], cull| {
        RefScene::new(32, 32)
            .draw(DrawCall::new(vec![t], WHITE).with_cull(cull))
            .render()
            .covered_count()
    };
    let full = draw(ccw, Cull::None);
    assert!(full > 100);
    assert_eq!(draw(cw, Cull::None), full);
    assert_eq!(draw(ccw, Cull::Back), full);
    assert_eq!(draw(cw, Cull::Back), 0);
    // And the y-down signed area of the front face is negative.
    let win = [[8.0, 24.0], [24.0, 24.0], [16.0, 8.0]];
    assert!(raster::signed_area(win) < 0.0);
}

fn cube_scene(cull: Cull) -> RefImage {
    let cube = fixel::MeshBuf::<24, 12>::cube().unwrap();
    let mesh = cube.mesh().unwrap();
    let cam = fixel::Camera::look_at_perspective(
        [2.5, 2.0, 4.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        60.0,
        64.0 / 48.0,
        0.5,
        50.0,
    )
    .unwrap();
    let model = fixel::Mat4::rotate_y(0.3);
    RefScene::new(64, 48)
        .draw(DrawCall::from_mesh_camera(&mesh, &model, &cam, WHITE).with_cull(cull))
        .render()
}

#[test]
fn closed_cube_is_covered_twice_or_once_with_culling() {
    let none = cube_scene(Cull::None);
    let back = cube_scene(Cull::Back);
    let mut interior = 0;
    for i in 0..none.len() {
        if none.edge_dist[i] > 1e-6 {
            assert!([0, 2].contains(&none.coverage_count[i]), "pixel {i}");
            assert_eq!(
                back.coverage_count[i],
                none.coverage_count[i] / 2,
                "pixel {i}"
            );
            interior += usize::from(none.coverage_count[i] == 2);
        }
        assert!(back.coverage_count[i] <= 1);
    }
    assert!(interior > 300, "{interior}");
}

#[test]
fn guard_band_vertices_at_a_million_pixels() {
    let (w, h) = (64u32, 48u32);
    let big = 1.0e6;
    let tris = vec![
        win_tri(w, h, [[-big, -big], [big, -big], [big + 3.3, big]]),
        win_tri(w, h, [[-big, -big], [big + 3.3, big], [-big, big]]),
    ];
    let img = scene(w, h, tris);
    assert!(img.coverage_count.iter().all(|&n| n == 1));
    // The diagonal passes near the screen centre; edge distances are finite there.
    assert!(img.edge_dist.iter().any(|&d| d < 1.0));
}

#[test]
fn tiny_h_and_non_finite_vertices() {
    let tri = [
        RefVertex::new([-0.5, -0.5, 0.0], [0.0; 2]),
        RefVertex::new([0.5, -0.5, 0.0], [0.0; 2]),
        RefVertex::new([0.0, 0.5, 0.0], [0.0; 2]),
    ];
    let reference = scene(32, 32, vec![tri]).covered_count();
    // A triangle with a NaN or infinite vertex is dropped; others still drawn.
    let mut bad = tri;
    bad[1].position[0] = f64::NAN;
    assert_eq!(scene(32, 32, vec![bad, tri]).covered_count(), reference);
    bad[1].position[0] = f64::INFINITY;
    assert_eq!(scene(32, 32, vec![bad]).covered_count(), 0);

    // Clip coordinates (x, y, 0, h) with h taken from the object's z.
    let mut to_clip = M4::IDENTITY;
    to_clip.cols[2] = [0.0, 0.0, 0.0, 1.0];
    to_clip.cols[3] = [0.0; 4];
    let wedge = |h: f64| {
        let t = [
            RefVertex::new([-0.5, -0.5, 1.0], [0.0; 2]),
            RefVertex::new([0.5, -0.6, 1.0], [0.0; 2]),
            RefVertex::new([1.0, 1.0, h], [0.0; 2]),
        ];
        RefScene::new(32, 32)
            .draw(DrawCall::new(vec![t], WHITE).with_view_projection(to_clip))
            .render()
    };
    // h = 1e-12 puts the vertex at 1.6e13 pixels, beyond the guard band;
    // h = 1e-6 at 1.6e7 pixels, inside it. Same picture on screen up to
    // edges that turn by ~1e-6 radian.
    let (far, near) = (wedge(1e-12), wedge(1e-6));
    assert!(
        far.color
            .pixels()
            .all(|p| p.0.iter().all(|c| c.is_finite()))
    );
    assert!(far.covered_count() > 100);
    for i in 0..far.len() {
        assert!(far.coverage_count[i] <= 1);
        if near.edge_dist[i] > 1e-3 {
            assert_eq!(far.covered[i], near.covered[i], "pixel {i}");
        }
    }
}

#[test]
fn empty_and_one_pixel_framebuffers() {
    let c = |x: f64, y: f64| RefVertex::new([x, y, 0.0], [0.0; 2]);
    let tri = [c(-3.0, -3.0), c(3.0, -3.0), c(0.0, 3.0)];
    let img = scene(0, 0, vec![tri]);
    assert!(img.is_empty());
    let img = scene(1, 1, vec![tri]);
    assert_eq!(img.covered_count(), 1);
    let img = scene(5, 1, vec![tri]);
    assert_eq!(img.covered_count(), 5);
}

#[test]
fn edge_distance_matches_brute_force() {
    let (w, h) = (40u32, 30u32);
    let a = [[3.2, 4.1], [35.7, 9.9], [12.25, 27.5]];
    let b = [[35.7, 9.9], [38.0, 29.0], [12.25, 27.5]];
    // A back-facing big triangle, culled: its edges must not count.
    let culled = [[0.5, 0.5], [0.5, 29.0], [39.0, 0.5]];
    let cw = |p: [[f64; 2]; 3]| {
        if raster::signed_area(p) > 0.0 {
            p
        } else {
            [p[0], p[2], p[1]]
        }
    };
    let img = RefScene::new(w, h)
        .draw(DrawCall::new(vec![win_tri(w, h, cw(culled))], WHITE).with_cull(Cull::Back))
        .draw(DrawCall::new(
            vec![win_tri(w, h, a), win_tri(w, h, b)],
            WHITE,
        ))
        .render();
    for y in 0..h {
        for x in 0..w {
            let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
            let brute = [a, b]
                .iter()
                .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
                .map(|(u, v)| raster::segment_dist(u, v, p))
                .fold(EDGE_DIST_CAP, f64::min);
            let got = img.edge_dist[img.index(x, y)];
            assert!((got - brute).abs() < 1e-9, "({x}, {y}): {got} vs {brute}");
        }
    }
}
