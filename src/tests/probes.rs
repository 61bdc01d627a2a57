//! Shader probes of the varyings (texture orientation, corner ranges), closed
//! builder meshes, and the public stage functions' input checks.

use super::*;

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
            for cov in coverage(&mesh, &mvp, w, h, cull) {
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
        persp: 1.0f32.to_bits(),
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

#[test]
fn depth_step_in_64_bits_equals_the_128_bit_sum() {
    use crate::setup::depth_step;
    // The same sum in 128-bit arithmetic: floor(f mant / 2^rs) per corner,
    // times the depth difference, over 2^30, then 16.8 -> 16.16, saturated.
    let wide = |f: [i64; 2], dz: [i32; 2], mant: u32, rs: i32| {
        let s = |f: i64| (i128::from(f) * i128::from(mant)) >> rs;
        let t = ((i128::from(dz[0]) * s(f[0])) >> 30) + ((i128::from(dz[1]) * s(f[1])) >> 30);
        (t << 8).clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i32
    };
    let mut r = Rng(12345);
    let mut saturated = 0;
    for n in 0..200_000 {
        let mut e = || (r.next() as i32) >> (r.next() % 32);
        let f = [e(), e()].map(|e| i64::from(e) << 16);
        let dz = [
            (r.next() as i32) >> 8,
            (r.next() as i32) >> (8 + r.next() % 24),
        ];
        let mant = (r.next() as u32) | 1 << 31;
        let rs = 16 + (r.next() % 48) as i32;
        let fast = depth_step(f, dz, mant, rs);
        assert_eq!(
            fast,
            wide(f, dz, mant, rs),
            "{n}: {f:?} {dz:?} {mant:#x} {rs}"
        );
        saturated += usize::from(fast == i32::MAX || fast == i32::MIN);
    }
    // Both saturated and in-range values were compared.
    assert!(saturated > 20_000 && saturated < 180_000, "{saturated}");
}

/// The 32-bit row walk finds exactly the rows and columns of the 64-bit
/// reference (`span::rows`), on random triangles over a 4096-px screen
/// with corners up to the subpixel limit, nearly horizontal edges (one
/// subpixel of rise over thousands of pixels, so that a bound moves by
/// more than a chunk allows), exactly horizontal and vertical ones.
#[test]
fn row_walk_in_32_bits_equals_the_64_bit_reference() {
    use crate::setup::{SUBPIXEL_LIMIT, setup};
    use crate::span::{rows, walked_rows};
    use crate::vertex::{Viewport, WinVertex};
    let (w, h) = (4096usize, 4096usize);
    let vp = Viewport::new(w, h);
    let mut rng = Rng(0x2026_1221_5eed);
    let v = |x: i32, y: i32| WinVertex {
        x,
        y,
        fx: x << 8,
        fy: y << 8,
        z: 0,
        persp: 1.0f32.to_bits(),
        var: [0i32; 0],
    };
    let lim = i64::from(SUBPIXEL_LIMIT) - 1;
    let (mut tested, mut chunked, mut flat, mut through) = (0, 0, 0, 0);
    for i in 0..20_000 {
        let mut r = |span: i64| ((rng.next() % (2 * span as u64 + 1)) as i64 - span) as i32;
        let scale = [lim, 1 << 20, 1 << 13][i % 3];
        let mut c = [
            (r(scale), r(scale)),
            (r(scale), r(scale)),
            (r(scale), r(scale)),
        ];
        match i % 5 {
            // A nearly horizontal edge: corner 1 one subpixel below corner 0.
            0 => c[1] = (c[0].0 + r(lim).abs().max(1 << 16), c[0].1 + 1),
            // An exactly horizontal edge.
            1 => c[1].1 = c[0].1,
            // An exactly vertical edge.
            2 => c[2].0 = c[1].0,
            // A corner on a pixel's centre: the row walk's two bounds of
            // the middle corner's side meet there, on a pixel.
            3 => {
                let k = (i / 5) % 3;
                c[k] = ((c[k].0 >> 8 << 8) + 128, (c[k].1 >> 8 << 8) + 128);
            }
            _ => {}
        }
        let c = c.map(|(x, y)| {
            (
                x.clamp(-lim as i32, lim as i32),
                y.clamp(-lim as i32, lim as i32),
            )
        });
        let vs = c.map(|(x, y)| v(x, y));
        let band = (0, h as i32 - 1);
        let Ok(tri) = setup([&vs[0], &vs[1], &vs[2]], Cull::None, false, &vp, band) else {
            continue;
        };
        for (y_first, y_last) in [band, (7, 22), (1000, 1000)] {
            let expect: Vec<_> = rows(&tri, y_first, y_last).collect();
            let mut got = Vec::new();
            walked_rows(&tri, y_first, y_last, |r| got.push(r));
            assert_eq!(got, expect, "corners {c:?}, rows {y_first}..={y_last}");
        }
        tested += 1;
        // Rows walked in more than one chunk (a bound moves by at most
        // 2^29 px per chunk).
        let fast = tri.edges.iter().any(|e| {
            e.a != 0
                && i64::from(tri.rows.1 - tri.rows.0)
                    > (1 << 29) / ((i64::from(e.b) / i64::from(e.a)).abs() + 2)
        });
        chunked += usize::from(fast);
        flat += usize::from(tri.edges.iter().any(|e| e.a == 0));
        // The middle corner on a pixel's centre, inside the screen.
        let mut by_y = c;
        by_y.sort_by_key(|&(_, y)| y);
        let (mx, my) = by_y[1];
        through += usize::from(
            by_y[0].1 < my
                && my < by_y[2].1
                && (mx - 128) % 256 == 0
                && (my - 128) % 256 == 0
                && (0..h as i32 * 256).contains(&my),
        );
    }
    // The cases the test claims to cover were drawn.
    assert!(
        tested > 5_000 && chunked > 100 && flat > 500 && through > 100,
        "{tested} {chunked} {flat} {through}"
    );
}

/// Per-pixel perspective steps the shifted planes along runs of pixels
/// (`span::Run`): every pixel still gets the knot's varyings, those of
/// `Triangle::resolve` at its own planes, with and without the depth test.
/// Random triangles up to a 1024 px screen's width, with `1/h` up to 2^20
/// times apart at the corners (so the knot's shift changes along rows),
/// slivers under 1/100 px thin (where pixels the snap adds may lie beyond
/// the triangle's range of `Q`), and random depth buffers. (Measured: about
/// 2,000 triangles, 4.8 M pixels, 41,000 changes of the shift along a row,
/// 1,300 pixels where a run cannot start.)
#[test]
fn per_pixel_runs_equal_the_knot_at_every_pixel() {
    use crate::setup::{knot_shift, setup};
    use crate::span::{raster, rows};
    use crate::vertex::{Viewport, WinVertex};
    use core::cell::RefCell;
    struct Record(RefCell<Vec<[i32; 2]>>);
    impl Shader<2> for Record {
        type Color = Rgb888;
        fn triangle(&self, _: &[Corner; 3]) -> [[i32; 2]; 3] {
            [[0; 2]; 3]
        }
        fn shade(&self, v: &[i32; 2]) -> Rgb888 {
            self.0.borrow_mut().push(*v);
            Rgb888::WHITE
        }
    }
    let (w, h) = (1024usize, 64usize);
    let vp = Viewport::new(w, h);
    let mut rng = Rng(0x0202_6122_29e7);
    let (mut checked, mut changes, mut beyond, mut tested) = (0usize, 0usize, 0usize, 0usize);
    let mut px = vec![Rgb888::BLACK; w * h];
    let mut zbuf = vec![0u16; w * h];
    for i in 0..3000 {
        let size = [1000.0, 200.0, 20.0][i % 3];
        let (x0, y0) = (rng.f(-50.0, 1074.0), rng.f(-20.0, 84.0));
        let mut c = [
            (x0, y0),
            (x0 + rng.f(-size, size), y0 + rng.f(-size, size) * 0.1),
            (x0 + rng.f(-size, size), y0 + rng.f(-size, size) * 0.1),
        ];
        if i % 2 == 0 {
            // A sliver: the third corner within 1/100 px of the line of
            // the other two.
            let t = rng.f(0.0, 1.0);
            let (dx, dy) = (c[1].0 - c[0].0, c[1].1 - c[0].1);
            let len = (dx * dx + dy * dy).sqrt().max(1.0);
            let off = rng.f(-0.01, 0.01) / len;
            c[2] = (c[0].0 + dx * t - dy * off, c[0].1 + dy * t + dx * off);
        }
        let spread = [20.0f32, 8.0, 2.0][i % 3];
        let vs = c.map(|(x, y)| {
            let inv_h = 2.0f32.powf(rng.f(-spread, 0.0));
            WinVertex {
                x: (x * 256.0).round() as i32,
                y: (y * 256.0).round() as i32,
                fx: (x * 65536.0) as i32,
                fy: (y * 65536.0) as i32,
                z: (rng.next() % (65535 << 8)) as i32,
                persp: inv_h.to_bits(),
                var: [
                    (rng.next() >> 34) as i32 - (1 << 29),
                    (rng.next() >> 34) as i32 - (1 << 29),
                ],
            }
        });
        let band = (0, h as i32 - 1);
        let Ok(tri) = setup([&vs[0], &vs[1], &vs[2]], Cull::None, true, &vp, band) else {
            continue;
        };
        for d in zbuf.iter_mut() {
            *d = (rng.next() >> 48) as u16;
        }
        let zs = zbuf.clone();
        for depth in [false, true] {
            let rec = Record(RefCell::new(Vec::new()));
            let mut fb = Framebuffer::new(&mut px, w, h, w).unwrap();
            if depth {
                let mut fb = fb.with_depth(&mut zbuf).unwrap();
                raster::<_, 2, true, Interp>(&mut fb, &tri, &rec, Interp::Perspective);
            } else {
                raster::<_, 2, false, Interp>(&mut fb, &tri, &rec, Interp::Perspective);
            }
            let mut expect = Vec::new();
            for (py, xl, xr) in rows(&tri, band.0, band.1) {
                let mut prev = None;
                for x in xl..=xr {
                    let p = tri.planes_at(x, py);
                    // Depth as the row steps it: from its first pixel.
                    let z = tri
                        .z_at(xl, py)
                        .wrapping_add((tri.dz_dx as u32).wrapping_mul((x - xl) as u32));
                    let passes = ((z >> 16) as u16) < zs[py as usize * w + x as usize];
                    if !depth || passes {
                        expect.push(tri.resolve(&p));
                    }
                    if !depth {
                        // Where a run cannot start: Q beyond its range on
                        // the triangle, or moving too fast.
                        let s = knot_shift(p[2]);
                        let dq = tri.planes_step(1)[2].unsigned_abs();
                        beyond += usize::from(p[2] >> s >> 29 != 1 || dq >= 1 << (s + 30));
                        changes += usize::from(prev.is_some_and(|t| t != s));
                        prev = Some(s);
                    }
                }
            }
            checked += expect.len();
            assert_eq!(*rec.0.borrow(), expect, "triangle {i} {c:?}, depth {depth}");
        }
        tested += 1;
    }
    // What the test claims to cover happened.
    assert!(
        tested > 1000 && checked > 1_000_000 && changes > 10_000 && beyond > 100,
        "{tested} triangles, {checked} px, {changes} shift changes, {beyond} px beyond"
    );
}

/// The knot's shortcuts for `Q` in `[2^58, 2^61)` (a constant shift for
/// each power of two) give what the counted shift gives, for any planes:
/// at the ranges' edges, beyond them, negative and random.
#[test]
fn knot_shortcut_equals_the_counted_shift() {
    use crate::setup::setup;
    use crate::vertex::{Viewport, WinVertex};
    let vp = Viewport::new(64, 64);
    let v = |x: i32, y: i32, var: [i32; 2], inv_h: f32| WinVertex {
        x: x << 8,
        y: y << 8,
        fx: x << 16,
        fy: y << 16,
        z: 0,
        persp: inv_h.to_bits(),
        var,
    };
    let vs = [
        v(3, 2, [-1_000_000, 7], 1.0),
        v(60, 9, [900_000, -300_000], 0.7),
        v(20, 61, [5, 2_000_000], 0.4),
    ];
    let tri = setup([&vs[0], &vs[1], &vs[2]], Cull::None, true, &vp, (0, 63)).unwrap();
    let mut rng = Rng(0x5eed_2026_1222);
    let edges = [
        1i64 << 58,
        (1 << 58) - 1,
        1 << 59,
        (1 << 59) - 1,
        1 << 60,
        (1 << 60) - 1,
        (1 << 61) - 1,
        1 << 61,
        0,
        -1,
        i64::MIN,
        i64::MAX,
    ];
    let (mut shortcut, mut tried) = (0, 0);
    for i in 0..200_000 {
        let mut r = || rng.next() as i64;
        let q = match i % 4 {
            0 => edges[i / 4 % edges.len()].wrapping_add(r() >> 50),
            1 => (1 << (58 + i / 4 % 3)) + (r() & ((1 << (58 + i / 4 % 3)) - 1)),
            2 => r() >> (i % 64),
            _ => r(),
        };
        let p = [r() >> (i % 7), r() >> (i % 5), q];
        shortcut += usize::from(((q >> 32) as u32 >> 26).wrapping_sub(1) < 7);
        tried += 1;
        let any = tri.resolve_any(&p);
        assert_eq!(tri.resolve(&p), any, "{p:?}");
    }
    assert!(shortcut > 50_000, "{shortcut} of {tried} took the shortcut");
}

/// `Triangle::mix` skips the clamp for weights inside the attribute
/// triangle: it must give the clamped value for every weight, on
/// triangles with any varyings, including corners that differ by 2^31 or
/// more (whose differences saturate) and weights on and just past the
/// triangle's edges.
#[test]
fn mix_without_the_clamp_inside_is_the_clamped_mix() {
    use crate::setup::setup;
    use crate::vertex::{Viewport, WinVertex};
    let vp = Viewport::new(64, 64);
    let v = |x: i32, y: i32, var: [i32; 2]| WinVertex {
        x: x << 8,
        y: y << 8,
        fx: x << 16,
        fy: y << 16,
        z: 0,
        persp: 1.0f32.to_bits(),
        var,
    };
    let mut rng = Rng(0x00c1_a3b0_2026);
    let one = 1i32 << 30;
    let (mut inside, mut clamped) = (0u32, 0u32);
    for t in 0..400 {
        let mut var = || match t % 4 {
            0 => rng.next() as i32,
            1 => (rng.next() as i32) >> 12,
            2 => [i32::MIN, i32::MAX, i32::MIN + 1, i32::MAX - 1][rng.next() as usize % 4],
            _ => (rng.next() as i32) >> 24,
        };
        let vs = [
            v(3, 2, [var(), var()]),
            v(60, 9, [var(), var()]),
            v(20, 61, [var(), var()]),
        ];
        let tri = setup([&vs[0], &vs[1], &vs[2]], Cull::None, true, &vp, (0, 63)).unwrap();
        for i in 0..2_000 {
            let mut r = || rng.next() as i32;
            let near = |x: i32, r: i32| x.wrapping_add(r >> 28);
            let l = match i % 6 {
                // Inside, by construction.
                0 => {
                    let a = (r() as u32 >> 2) as i32;
                    [a, ((r() as u32) % (one - a + 1) as u32) as i32]
                }
                // On and about the edges: l1 = 0, l2 = 0, l1 + l2 = 2^30.
                1 => [near(0, r()), (r() as u32 >> 2) as i32],
                2 => [(r() as u32 >> 2) as i32, near(0, r())],
                3 => {
                    let a = (r() as u32 >> 2) as i32;
                    [a, near(one - a, r())]
                }
                4 => [near(one, r()), near(0, r())],
                _ => [r(), r()],
            };
            let (fast, slow) = (tri.mix(l), tri.mix_clamped(l));
            assert_eq!(fast, slow, "weights {l:?}, triangle {t}");
            if (l[0] | l[1]) >= 0 && (l[0] as u32).wrapping_add(l[1] as u32) < 1 << 30 {
                inside += 1;
            } else {
                clamped += 1;
            }
        }
    }
    assert!(
        inside > 200_000 && clamped > 200_000,
        "{inside} inside, {clamped} outside"
    );
}

/// A knot's weights are `floor(p_k r / 2^29)` (their low 32 bits) with `r`
/// the knot's reciprocal of `4 den`, whichever products build them (on
/// ARMv6-M, 15-bit pieces for `p_k` in `[0, 2^30)`; built with `--cfg
/// fixel_mul16`, the host runs that path too): random `den` with bit 29
/// set, `p_k` in, on and beyond `[0, den]`, negative and anywhere.
#[test]
fn knot_weights_are_the_wide_products() {
    use crate::formats::recip_knot_quarter;
    use crate::setup::knot_weights;
    let mut rng = Rng(0x6b6e_6f74);
    let (mut near, mut far) = (0, 0);
    for i in 0..400_000u32 {
        let den = (1 << 29) | (rng.next() as u32 & ((1 << 29) - 1));
        let mut p = || match i % 5 {
            0 => (rng.next() % (u64::from(den) + 1)) as i32,
            1 => (rng.next() as u32 >> 2) as i32,
            2 => -((rng.next() % (1 << 20)) as i32),
            3 => ((1 << 30) - 1 - (rng.next() % 64) as i32) ^ (i as i32 & 1) << 30,
            _ => rng.next() as i32,
        };
        let (p1, p2) = (p(), p());
        let r = i64::from(recip_knot_quarter(den << 2));
        let wide = |p: i32| ((i64::from(p) * r) >> 29) as i32;
        assert_eq!(
            knot_weights(den, p1, p2),
            [wide(p1), wide(p2)],
            "{den:#x} {p1} {p2}"
        );
        if ((p1 | p2) as u32) < 1 << 30 {
            near += 1;
        } else {
            far += 1;
        }
    }
    assert!(near > 100_000 && far > 100_000, "{near} near, {far} far");
}
