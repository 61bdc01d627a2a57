//! Whole frames: bands and bins against the full frame, depth, perspective,
//! bad targets and meshes, stride padding; and the fixed-point floor.

use super::*;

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
                let mut fb = Framebuffer::band(&mut bp, w, h, w, y0, n)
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
        Framebuffer::band(&mut px, 10, 20, 10, 15, 10),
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
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut q = [[0.5f32; 3]; 4];
        q[2][1] = bad;
        assert!(matches!(
            Mesh::new(&q, &[[0, 1, 2]]),
            Err(Error::NonFinite {
                table: "position",
                vertex: 2
            })
        ));
    }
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
                let mut fb = Framebuffer::band(&mut bp, w, h, w, y0, n)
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

/// Binning keeps each triangle's bands from its first pass in spare
/// storage when there is room: the lists are the same with room (storage
/// of at least the list plus one entry per triangle), without, and at the
/// sizes between, down to exactly the list's length.
#[test]
fn bins_are_the_same_with_and_without_room_for_the_first_pass() {
    let (w, h) = (64usize, 48usize);
    let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).unwrap();
    let mesh = sphere.mesh().unwrap();
    let mvp = camera([0.3, 0.8, 2.2], [0.0; 3], 0.1, 20.0, w, h);
    let opts = DrawOptions::new(Interp::Span16, Cull::Back);
    let lists = |b: &Bins<'_, 48>| {
        (0..b.bands())
            .map(|k| b.band(k).to_vec())
            .collect::<Vec<_>>()
    };
    let mut big = vec![0u16; 1 << 14];
    let reference = lists(&Bins::<48>::new(&mut big, &mesh, &mvp, &opts, w, h, 4).unwrap());
    let total: usize = reference.iter().map(Vec::len).sum();
    let n = mesh.len();
    assert!(total > n / 4 && reference.iter().filter(|l| l.len() > 1).count() > 4);
    for len in [total, total + 1, total + n - 1, total + n, total + n + 1] {
        let mut s = vec![0u16; len];
        let b = Bins::<48>::new(&mut s, &mesh, &mvp, &opts, w, h, 4).unwrap();
        assert_eq!(lists(&b), reference, "storage {len}");
    }
    let mut s = vec![0u16; total - 1];
    assert!(Bins::<48>::new(&mut s, &mesh, &mvp, &opts, w, h, 4).is_err());
}
