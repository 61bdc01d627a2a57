//! The accuracy scenes and the code that measures the core
//! against the reference on each (scene, filter, mode): used by the
//! contract tests (`tests/accuracy_contract.rs`), the figures table of
//! docs/accuracy.md (`cargo run --release -p fixel-host-tests --bin accuracy`)
//! and a speed-against-error report.

mod bounds;
mod run;
mod scenes;
mod table;

pub use bounds::{
    POSITION_TOL_PX, PixelInfo, SpanStats, UvStats, colour_applies, max_abs_magnified, pixel_info,
    span_bounds, span_stats, uv_stats, uv_tolerance,
};
pub use run::{
    Outcome, TexelFn, contract_failures, core_candidate, run, run_all, run_texture, texel_fn,
};
pub use scenes::{
    Case, MODES, SIZE, Scene, all_cases, checker, filter_name, geometry, random_colors,
    ref_material, texture, wraps,
};
pub use table::table;
