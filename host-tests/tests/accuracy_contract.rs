//! The accuracy contract (docs/accuracy.md), one test per line, over every
//! (scene, filter, mode) of `fixel_host_tests::accuracy`. Each test prints
//! the measured figure beside its bound, and on failure names the failing
//! cases and writes their images under target/fixel-failures.

use fixel::Interp;
use fixel_host_tests::accuracy::{Outcome, Scene, run_all};
use fixel_host_tests::metrics::{TOL, Tolerances, write_failure};
use fixel_host_tests::reference::Filter;
use std::sync::OnceLock;

fn outcomes() -> &'static [Outcome] {
    static O: OnceLock<Vec<Outcome>> = OnceLock::new();
    O.get_or_init(run_all)
}

/// Fails with the list of cases that broke a bound (and their images).
fn verdict(line: &str, failures: Vec<(String, &Outcome)>) {
    if failures.is_empty() {
        return;
    }
    let mut msg = format!("{line}: {} case(s) out of bound\n", failures.len());
    for (m, o) in &failures {
        let files = write_failure(
            &o.case.name(),
            &o.reference,
            &o.candidate,
            &Tolerances::default(),
        )
        .map_or_else(|e| format!("(no images: {e})"), |p| p.to_string());
        msg.push_str(&format!("  {}: {m}; images: {files}\n", o.case.name()));
    }
    panic!("{msg}");
}

/// Coverage identical to the reference except at pixels whose centre is
/// within 2^-8 px of an edge: 0 unexcused mismatches in every case.
#[test]
fn coverage_identical_except_within_2_8_px_of_an_edge() {
    let mut bad = Vec::new();
    for o in outcomes() {
        let c = &o.comparison;
        println!(
            "{:32} coverage mismatches {:4} unexcused {} (bound 0)",
            o.case.name(),
            c.coverage_mismatch,
            c.coverage_mismatch_unexcused
        );
        if c.coverage_mismatch_unexcused > 0 {
            bad.push((
                format!(
                    "{} unexcused mismatches, first {:?}",
                    c.coverage_mismatch_unexcused, c.first_coverage_mismatch
                ),
                o,
            ));
        }
    }
    verdict("coverage", bad);
}

/// Perspective-correct per pixel: uv error at most 2^-8 texel (plus 2^-8 px
/// times the exact texel gradient, the uv change of the core's 1/256 px
/// vertex snapping; below 1 texel/px this is at most 2^-9 more), for every
/// 2-D texture scene in perspective mode.
#[test]
fn perspective_uv_within_2_8_texel() {
    let mut bad = Vec::new();
    for o in outcomes()
        .iter()
        .filter(|o| o.case.mode == Interp::Perspective)
    {
        let (Some(u), true) = (o.uv, o.case.scene.interpolated_uv()) else {
            continue;
        };
        println!(
            "{:32} uv max {:.5} texel (not minified {:.5}), max over allowance {:+.5} (bound <= 0), worst {:?}",
            o.case.name(),
            u.max_err,
            u.max_err_magnified,
            u.max_excess,
            u.worst
        );
        if u.max_excess > 0.0 || u.max_excess.is_nan() {
            bad.push((
                format!(
                    "uv error {:.5} texel, {:+.5} over 2^-8 (1 + gradient), at {:?}",
                    u.max_err, u.max_excess, u.worst
                ),
                o,
            ));
        }
    }
    verdict("perspective uv", bad);
}

/// Span modes: the uv error against exact perspective is within
/// d (sqrt(r) - 1) / (sqrt(r) + 1) of the pixel's span (d its texel extent,
/// r the ratio of h at its ends) plus the per-pixel allowance of
/// `perspective_uv_within_2_8_texel`.
#[test]
fn span_uv_within_affine_span_bound() {
    let mut bad = Vec::new();
    for o in outcomes() {
        if !matches!(o.case.mode, Interp::Span8 | Interp::Span16 | Interp::Span32)
            || !o.case.scene.interpolated_uv()
        {
            continue;
        }
        let Some(u) = o.uv else { continue };
        println!(
            "{:32} measured max {:.5} texel, largest span bound {:.5}, max over bound + allowance {:+.5} (<= 0)",
            o.case.name(),
            u.max_err,
            u.max_bound,
            u.max_excess
        );
        if u.max_excess > 0.0 || u.max_excess.is_nan() {
            bad.push((
                format!(
                    "{:+.5} texel over bound + allowance; worst (pixel, error, span bound) {:?}",
                    u.max_excess, u.worst
                ),
                o,
            ));
        }
    }
    verdict("span bound", bad);
}

fn colour_line(line: &str, bound: f64, select: impl Fn(&Outcome) -> bool) {
    let mut bad = Vec::new();
    for o in outcomes().iter().filter(|o| select(o)) {
        let m = o.max_abs_contract.iter().copied().fold(0.0, f64::max);
        println!(
            "{:32} max abs {:?} (all pixels {:?}), bound {bound}, worst {:?}",
            o.case.name(),
            o.max_abs_contract,
            o.comparison.max_abs,
            o.worst_contract
        );
        if m > bound {
            bad.push((
                format!("max abs {m} > {bound} at {:?}", o.worst_contract),
                o,
            ));
        }
    }
    verdict(line, bad);
}

/// Nearest: the same texel as the reference (identical colour: the scenes'
/// neighbouring texels all differ) except where the exact sample point is
/// within 2^-8 texel of a texel boundary, or the texture is minified
/// (gradient over 1 texel/px, where the uv line's allowance exceeds 2^-8).
#[test]
fn nearest_same_texel() {
    colour_line("nearest", 0.0, |o| {
        o.case.mode == Interp::Perspective
            && o.case.filter == Some(Filter::Nearest)
            && o.case.scene.interpolated_uv()
    });
}

/// Bilinear and Hermite: at most 1 LSB per 8-bit channel, away from
/// excused edge pixels and minified pixels.
#[test]
fn bilinear_and_hermite_within_1_lsb() {
    colour_line("bilinear/hermite", 1.0, |o| {
        o.case.mode == Interp::Perspective
            && matches!(o.case.filter, Some(Filter::Bilinear | Filter::Hermite))
            && o.case.scene.interpolated_uv()
    });
}

/// Solid textures (stripes, smooth stripes, marble, noise volume) and the
/// sphere map: at most 1 LSB per channel away from texel and stripe
/// boundaries (2^-8 texel, 2^-8 radian) and edges.
#[test]
fn solids_and_sphere_map_within_1_lsb() {
    colour_line("solids/sphere map", 1.0, |o| {
        o.case.mode == Interp::Perspective && !o.case.scene.interpolated_uv()
    });
}

/// The figures table of docs/accuracy.md (run with `--nocapture`).
#[test]
fn print_table() {
    println!("{}", fixel_host_tests::accuracy::table(outcomes()));
    assert!(outcomes().iter().any(|o| o.case.scene == Scene::Cube));
}

/// Each case measured something: the scenes are on screen.
#[test]
fn every_case_draws() {
    for o in outcomes() {
        assert!(
            o.comparison.compared > 500,
            "{}: {}",
            o.case.name(),
            o.comparison
        );
    }
    let _ = TOL;
}
