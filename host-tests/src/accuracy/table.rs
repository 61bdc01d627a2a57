//! The figures table of docs/accuracy.md.

use super::run::Outcome;
use super::scenes::filter_name;

const HEADER: &str = "| scene | filter | mode | coverage mismatches (unexcused) | identical % | max abs (unexcused; contract) | PSNR dB | uv max | uv p99.9 | vs exact: uv max / magnified / span bound / excess |\n\
     |---|---|---|---|---|---|---|---|---|---|\n";

/// The figures table (markdown) of docs/accuracy.md: the float vertex
/// path's cases, then the integer path's rows where they differ from the
/// float path's.
pub fn table(outcomes: &[Outcome]) -> String {
    let (float, int): (Vec<&Outcome>, Vec<&Outcome>) = outcomes.iter().partition(|o| !o.case.int);
    let mut s = String::from(HEADER);
    let rows: Vec<String> = float.iter().map(|o| row(o)).collect();
    for r in &rows {
        s.push_str(r);
    }
    let differ: Vec<String> = int
        .iter()
        .map(|o| row(o))
        .filter(|r| !rows.contains(r))
        .collect();
    s.push_str(&format!(
        "\nWith `IntVertices` ({} cases): {} rows differ from the float path's{}\n",
        int.len(),
        differ.len(),
        if differ.is_empty() { "." } else { ":" }
    ));
    if !differ.is_empty() {
        s.push('\n');
        s.push_str(HEADER);
        for r in differ {
            s.push_str(&r);
        }
    }
    s
}

/// One outcome's row.
fn row(o: &Outcome) -> String {
    {
        let c = &o.comparison;
        let m = |a: [u8; 3]| a.iter().copied().max().unwrap_or(0);
        let uv = if c.uv_samples > 0 {
            (
                format!("{:.5}", c.uv_max_texels),
                format!("{:.5}", c.uv_p999_texels),
            )
        } else {
            ("-".into(), "-".into())
        };
        let span = o.uv.map_or("-".into(), |sp| {
            format!(
                "{:.4} / {:.4} / {:.4} / {:+.4}",
                sp.max_err, sp.max_err_magnified, sp.max_bound, sp.max_excess
            )
        });
        let mc = o.max_abs_contract.iter().copied().fold(0.0, f64::max);
        format!(
            "| {} | {} | {} | {} ({}) | {:.2} | {} ({}; {}) | {:.1} | {} | {} | {} |\n",
            o.case.scene.name(),
            filter_name(o.case.filter),
            o.case.mode.name(),
            c.coverage_mismatch,
            c.coverage_mismatch_unexcused,
            c.identical_pct,
            m(c.max_abs),
            m(c.max_abs_unexcused),
            mc,
            c.psnr,
            uv.0,
            uv.1,
            span,
        )
    }
}
