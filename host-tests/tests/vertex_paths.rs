//! The two vertex paths against exact arithmetic: the window coordinates
//! and depth that [`FloatVertices`] and [`IntVertices`] hand set-up, for
//! every vertex of the accuracy scenes, of `sphere_floor` and of random
//! cameras and meshes (near the eye, far from it, small and large), compared
//! with the same transform and divide in `f64` from the same `f32` inputs.
//!
//! The integer path's bound (docs/accuracy.md): its positions and matrix
//! are exact to `2^-30` of the mesh's largest coordinate and of the
//! matrix's largest coefficient, and its clip coordinates to `2^-30` of
//! the largest a row can reach, `B = max_r (sum_j |m_rj| p_max + |t_r|)`;
//! so `x/h` is within `2^-28 B (1 + |x/h|) / h` of exact, and the window
//! coordinates within that times half the screen, plus the final
//! rounding. The snapped coordinates are then within one 1/256 px of the
//! exact rounding wherever that error is under half a unit.

use fixel::internal::vertex::VertexStage;
use fixel::mode::{FloatVertices, IntVertices, VertexPath};
use fixel::{Camera, Mat4, Mesh, MeshBuf, Perspective, VertexCache};
use fixel_host_tests::accuracy::{Scene, geometry};
use fixel_host_tests::rng::Rng;

/// One mesh under one transform on a `w x h` screen.
struct Draw {
    name: String,
    positions: Vec<[f32; 3]>,
    mvp: Mat4,
    w: usize,
    h: usize,
}

/// Worst errors of one path over many vertices, in units of the window
/// formats (2^-16 px for the unsnapped coordinates, 1/256 px snapped,
/// 2^-8 of a u16 depth unit), and of the fine error over its bound.
#[derive(Debug, Default)]
struct Worst {
    vertices: usize,
    fine: f64,
    snapped: f64,
    depth: f64,
    over_bound: f64,
    missing: usize,
}

/// `(x, y, z, h)` of `p` in f64 (products of f32 are exact there).
fn clip64(m: &Mat4, p: [f32; 3]) -> [f64; 4] {
    let c = &m.cols;
    let mut out = [0.0; 4];
    for (r, o) in out.iter_mut().enumerate() {
        *o = (0..3)
            .map(|j| f64::from(c[j][r]) * f64::from(p[j]))
            .sum::<f64>()
            + f64::from(c[3][r]);
    }
    out
}

/// The largest biased exponent of `c`'s f32 bits.
fn exponent(c: impl IntoIterator<Item = f32>) -> i32 {
    c.into_iter()
        .map(|c| ((c.to_bits() >> 23) & 0xFF) as i32)
        .max()
        .unwrap_or(0)
}

/// The integer path's bound on `|x/h - exact|` and `|y/h - exact|` at
/// clip position `q` (docs/accuracy.md): from its scales `s` (positions
/// `p 2^s`) and `a` (coefficients `m 2^a`), each clip coordinate is within
/// `e = sum_j |m_j| 2^-s + 3 p_max 2^-a + 2^-(a+s) + 2^(32-a-s)` of exact,
/// so `c/h` within `e (1 + |c/h|) / h`, plus `2^-29 |c/h|` for the
/// reciprocal.
fn ratio_bound(d: &Draw, q: [f64; 4]) -> [f64; 2] {
    let c = &d.mvp.cols;
    let ep = exponent(d.positions.iter().flatten().copied());
    let pmax = 2f64.powi(ep - 126);
    let s = 156 - ep;
    let em = exponent(c[..3].iter().flatten().copied());
    let et = exponent(c[3]);
    let a = (156 - em).min(186 - et - s);
    let err = |r: usize| {
        (0..3).map(|j| f64::from(c[j][r].abs())).sum::<f64>() * 2f64.powi(-s)
            + 3.0 * pmax * 2f64.powi(-a)
            + 2f64.powi(-(a + s))
            + 2f64.powi(32 - a - s)
    };
    let e = err(0).max(err(1)).max(err(3));
    [0, 1].map(|k| {
        let r = (q[k] / q[3]).abs();
        e * (1.0 + r) / q[3] + 2f64.powi(-29) * r
    })
}

fn measure<V: VertexPath>(d: &Draw, worst: &mut Worst) {
    let tris = [[0u16, 0, 0]];
    let mesh = Mesh::new(&d.positions, &tris).expect("mesh");
    let mut cache = VertexCache::<64>::new();
    let mut stage = VertexStage::<V>::new(&mesh, &d.mvp, d.w, d.h, &mut cache);
    let (hw, hh) = (d.w as f64 / 2.0, d.h as f64 / 2.0);
    for (i, &p) in d.positions.iter().enumerate() {
        let q = clip64(&d.mvp, p);
        let [x, y, z, h] = q;
        // Well inside every plane (the guard band is 8192 px out).
        let (xw, yw) = ((x / h + 1.0) * hw, (1.0 - y / h) * hh);
        let inside = h > 0.0
            && z >= -h * (1.0 - 1e-6)
            && z <= h * (1.0 - 1e-6)
            && xw.abs() < 8000.0
            && yw.abs() < 8000.0;
        let got = stage.get(i as u16).win;
        let Some(v) = got else {
            worst.missing += usize::from(inside);
            continue;
        };
        if !inside {
            continue;
        }
        worst.vertices += 1;
        let fine = [
            (f64::from(v.fx) - xw * 65536.0).abs(),
            (f64::from(v.fy) - yw * 65536.0).abs(),
        ];
        let snapped = [
            (f64::from(v.x) - (xw * 256.0).round()).abs(),
            (f64::from(v.y) - (yw * 256.0).round()).abs(),
        ];
        let zq = (z / h + 1.0) / 2.0 * f64::from(65535u32 << 8);
        worst.fine = worst.fine.max(fine[0]).max(fine[1]);
        worst.snapped = worst.snapped.max(snapped[0]).max(snapped[1]);
        worst.depth = worst.depth.max((f64::from(v.z) - zq).abs());
        if V::INTEGER {
            let rb = ratio_bound(d, q);
            let bound = [rb[0] * hw, rb[1] * hh].map(|b| b * 65536.0 + 1.0);
            worst.over_bound = worst
                .over_bound
                .max(fine[0] - bound[0])
                .max(fine[1] - bound[1]);
        }
    }
}

fn draws() -> Vec<Draw> {
    let mut out = Vec::new();
    for scene in Scene::ALL {
        let g = geometry(scene);
        out.push(Draw {
            name: scene.name().to_string(),
            positions: g.positions.clone(),
            mvp: g.mvp,
            w: g.width as usize,
            h: g.height as usize,
        });
    }
    // sphere_floor (docs/sphere_floor.md).
    let floor = MeshBuf::<81, 128>::grid(8, 8, [-20.0, -20.0], [20.0, 20.0], 0.0, [8.0, 8.0])
        .expect("floor");
    let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).expect("sphere");
    let lens = Perspective {
        fovy_deg: 60.0,
        aspect: 320.0 / 240.0,
        near: 0.5,
        far: 100.0,
    };
    let vp = Camera::new([0.0, 2.0, 6.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], lens)
        .expect("camera")
        .view_projection();
    let model = Mat4::translate([0.0, 1.2, 0.0]).mul(&Mat4::scale([1.6, 1.6, 1.6]));
    for (name, pos, m) in [
        (
            "sphere_floor floor",
            floor.mesh().expect("floor").positions().to_vec(),
            vp,
        ),
        (
            "sphere_floor sphere",
            sphere.mesh().expect("sphere").positions().to_vec(),
            vp.mul(&model),
        ),
    ] {
        out.push(Draw {
            name: name.to_string(),
            positions: pos,
            mvp: m,
            w: 320,
            h: 240,
        });
    }
    // Random cameras over random clouds of points, from 1e-3 to 1e4 units
    // across, the eye among them or far off, near planes down to 1e-4.
    let mut rng = Rng(0x5eed_1234);
    for k in 0..300 {
        let scale = 10f32.powf(rng.f32_in(-3.0, 4.0));
        let n = 64;
        let positions: Vec<[f32; 3]> = (0..n)
            .map(|_| [0; 3].map(|_| rng.f32_in(-1.0, 1.0) * scale))
            .collect();
        let dist = scale * 10f32.powf(rng.f32_in(-1.0, 1.5));
        let eye = [0; 3].map(|_| rng.f32_in(-1.0, 1.0) * dist);
        let lens = Perspective {
            fovy_deg: rng.f32_in(20.0, 120.0),
            aspect: rng.f32_in(0.5, 2.0),
            near: dist * 10f32.powf(rng.f32_in(-4.0, -1.0)),
            far: dist * 100.0,
        };
        let Ok(cam) = Camera::new(eye, [0.0; 3], [0.0, 1.0, 0.0], lens) else {
            continue;
        };
        let (w, h) = [(320, 240), (240, 240), (128, 64), (4096, 4096)][k % 4];
        out.push(Draw {
            name: format!("random {k}"),
            positions,
            mvp: cam.view_projection(),
            w,
            h,
        });
    }
    out
}

#[test]
fn both_vertex_paths_are_within_their_bounds_of_exact_arithmetic() {
    let mut all = [Worst::default(), Worst::default()];
    for d in draws() {
        let mut w = [Worst::default(), Worst::default()];
        measure::<FloatVertices>(&d, &mut w[0]);
        measure::<IntVertices>(&d, &mut w[1]);
        if !d.name.starts_with("random") {
            println!(
                "{:20} float fine {:8.1} snapped {:3.0} depth {:5.1} | int fine {:8.1} snapped {:3.0} depth {:5.1} ({} vertices)",
                d.name,
                w[0].fine,
                w[0].snapped,
                w[0].depth,
                w[1].fine,
                w[1].snapped,
                w[1].depth,
                w[1].vertices
            );
        }
        assert_eq!(
            w[1].missing, 0,
            "{}: the integer path dropped a vertex",
            d.name
        );
        assert!(
            w[1].over_bound <= 0.0,
            "{}: integer path {} units of 2^-16 px over its bound",
            d.name,
            w[1].over_bound
        );
        for (a, b) in all.iter_mut().zip(w) {
            a.vertices += b.vertices;
            a.fine = a.fine.max(b.fine);
            a.snapped = a.snapped.max(b.snapped);
            a.depth = a.depth.max(b.depth);
            a.missing += b.missing;
        }
    }
    println!("all: float {:?}\nall: int {:?}", all[0], all[1]);
    assert!(all[1].vertices > 10_000, "{:?}", all[1]);
}

/// On the scenes of the accuracy contract and on `sphere_floor`, the
/// integer path's unsnapped coordinates are within 16 units of 2^-16 px of
/// exact, its snapped ones within one 1/256 px of the exact rounding and
/// its depth within one unit of 2^-8 — except on `floor`, an 800-unit grid
/// seen from one unit above it, where fixed point over the whole grid
/// places the vertices at the eye's feet less finely than `f32` does
/// (within the bound of the test above: 822 units, 3/256 px measured).
#[test]
fn integer_path_is_within_16_units_on_the_scenes() {
    for d in draws()
        .iter()
        .filter(|d| !d.name.starts_with("random") && d.name != "floor")
    {
        let mut w = Worst::default();
        measure::<IntVertices>(d, &mut w);
        assert!(w.fine <= 16.0, "{}: {w:?}", d.name);
        assert!(w.snapped <= 1.0, "{}: {w:?}", d.name);
        assert!(w.depth <= 1.0, "{}: {w:?}", d.name);
        assert!(w.vertices > 0, "{}", d.name);
    }
}
