//! The image metrics and failure images.

use fixel_host_tests::metrics::{self, Candidate, Tolerances, texel_diff};
use fixel_host_tests::reference::{
    DrawCall, Filter, RefImage, RefMaterial, RefScene, RefTexture, RefVertex, Wrap,
};

/// Full-screen 64x64 pair of triangles, textured 4x4 with repeat, uv from 0 to 2.
fn textured() -> RefImage {
    let c = |x: f64, y: f64| RefVertex::new([x, y, 0.0], [x + 1.0, 1.0 - y]);
    let texels: Vec<u8> = (0..16).map(|i| (i * 16) as u8).collect();
    let tex =
        RefTexture::from_gray(4, 4, &texels, Filter::Bilinear).with_wrap(Wrap::Repeat, Wrap::Clamp);
    RefScene::new(64, 64)
        .draw(DrawCall::new(
            vec![
                [c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0)],
                [c(-1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)],
            ],
            RefMaterial::Texture(tex),
        ))
        .render()
}

fn same(r: &RefImage) -> Candidate {
    Candidate {
        rgb: r.rgb.clone(),
        covered: r.covered.clone(),
        uv: Some(r.uv.clone()),
    }
}

#[test]
fn identical_candidate() {
    let r = textured();
    let c = metrics::compare(&r, &same(&r), &Tolerances::default());
    assert_eq!(c.coverage_mismatch, 0);
    assert_eq!(c.compared, 64 * 64);
    assert_eq!(c.identical_pct, 100.0);
    assert_eq!(c.max_abs, [0; 3]);
    assert_eq!(c.psnr, f64::INFINITY);
    assert!(c.max_abs_unrounded.iter().all(|&e| e <= 0.5));
    assert_eq!(
        c.uv_samples,
        64 * 64 - 64,
        "the diagonal pixels are on an edge"
    );
    assert_eq!(c.uv_max_texels, 0.0);
    // From a mask image too.
    let m = Candidate::from_mask(r.rgb.clone(), &r.coverage_mask());
    assert_eq!(m.covered, r.covered);
}

#[test]
fn colour_errors_and_psnr() {
    let r = textured();
    let mut cand = same(&r);
    let p = cand.rgb.get_pixel_mut(10, 3);
    p.0[0] = p.0[0].wrapping_add(3);
    let p = cand.rgb.get_pixel_mut(40, 50);
    p.0[2] = p.0[2].wrapping_sub(1);
    let c = metrics::compare(&r, &cand, &Tolerances::default());
    assert_eq!(c.max_abs, [3, 0, 1]);
    assert_eq!(c.max_abs_unexcused, [3, 0, 1]);
    assert_eq!(c.worst, Some((10, 3)));
    assert_eq!(c.identical, 64 * 64 - 2);
    let n = 64.0 * 64.0;
    assert!((c.mean_abs[0] - 3.0 / n).abs() < 1e-15);
    let mse = 10.0 / (3.0 * n);
    assert!((c.psnr - 10.0 * (255.0f64 * 255.0 / mse).log10()).abs() < 1e-9);
}

#[test]
fn coverage_mismatches_are_excused_only_on_edges() {
    let r = textured();
    let mut cand = same(&r);
    // (5, 58) is on the shared diagonal (x + y = 63): excused. (20, 20) is not.
    let i = r.index(5, 58);
    cand.covered[i] = false;
    let j = r.index(20, 20);
    cand.covered[j] = false;
    let c = metrics::compare(&r, &cand, &Tolerances::default());
    assert_eq!(c.coverage_mismatch, 2);
    assert_eq!(c.coverage_mismatch_unexcused, 1);
    assert_eq!(c.first_coverage_mismatch, Some((20, 20)));
    assert_eq!(c.compared, 64 * 64 - 2);
    let diff = metrics::diff_image(&r, &cand, &Tolerances::default());
    assert_eq!(diff.get_pixel(20, 20).0, [255, 0, 255]);
    assert_eq!(diff.get_pixel(5, 58).0, [0, 0, 96]);
    assert_eq!(diff.get_pixel(30, 30).0, [0, 0, 0]);
}

#[test]
fn uv_errors_modulo_the_period() {
    assert_eq!(texel_diff(9.25, 1.25, Some(4.0)), 0.0);
    assert!((texel_diff(0.1, 3.9, Some(4.0)) - 0.2).abs() < 1e-12);
    assert!((texel_diff(0.1, 3.9, None) + 3.8).abs() < 1e-12);
    let r = textured();
    let mut cand = same(&r);
    let uv = cand.uv.as_mut().unwrap();
    // Whole periods along u (repeat, 4 texels = 1.0 in u) are no error.
    for e in uv.iter_mut().flatten() {
        e[0] += 3.0;
    }
    // 0.01 texel along v (clamp: no period) at one pixel, 0.002 at five others.
    uv[r.index(30, 10)].as_mut().unwrap()[1] += 0.01 / 4.0;
    for x in 31..36 {
        uv[r.index(x, 10)].as_mut().unwrap()[1] -= 0.002 / 4.0;
    }
    let c = metrics::compare(&r, &cand, &Tolerances::default());
    assert!((c.uv_max_texels - 0.01).abs() < 1e-9, "{}", c.uv_max_texels);
    assert_eq!(c.uv_worst, Some((30, 10)));
    // 6 of 4032 samples exceed 0; the 99.9th percentile is the 4028th smallest.
    assert!(
        (c.uv_p999_texels - 0.002).abs() < 1e-9,
        "{}",
        c.uv_p999_texels
    );
    // Shifting v by a whole texture height does count under clamp.
    for e in cand.uv.as_mut().unwrap().iter_mut().flatten() {
        e[1] += 1.0;
    }
    let c = metrics::compare(&r, &cand, &Tolerances::default());
    assert!((c.uv_max_texels - 4.01).abs() < 1e-9);
}

#[test]
fn check_writes_failure_images() {
    let r = textured();
    let mut cand = same(&r);
    cand.rgb.get_pixel_mut(1, 1).0 = [255, 0, 0];
    let tol = Tolerances::default();
    assert!(metrics::check("metrics-pass", &r, &same(&r), &tol, |c| c.max_abs == [0; 3]).is_ok());
    let err =
        metrics::check("metrics-selftest", &r, &cand, &tol, |c| c.max_abs == [0; 3]).unwrap_err();
    assert!(err.contains("metrics-selftest-diff.png"), "{err}");
    let paths = metrics::write_failure("metrics-selftest", &r, &cand, &tol).unwrap();
    for p in [&paths.reference, &paths.candidate, &paths.diff] {
        assert!(p.exists(), "{}", p.display());
        assert!(p.starts_with(metrics::failure_dir()));
    }
    let diff = image::open(&paths.diff).unwrap().to_rgb8();
    assert_eq!(diff.get_pixel(1, 1).0[0], 255);
    assert_eq!(diff.get_pixel(2, 1).0, [0, 0, 0]);
}
