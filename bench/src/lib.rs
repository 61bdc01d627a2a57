//! Speed of fixel: the benchmark scenes and modes, frame timing, the error
//! of each mode against the float reference of `fixel-host-tests`, and the
//! peer renderers, for the criterion benchmarks (`cargo bench -p
//! fixel-bench`) and the speed-against-error report (`cargo run --release
//! -p fixel-bench --bin report`).
#![warn(missing_docs)]

pub mod perf;
