//! Criterion benchmarks of every mode of the benchmark scenes:
//! scene x filter x interpolation x format, one frame (clear + draw) per
//! iteration. `cargo bench -p fixel-bench --bench render`.

use criterion::{Criterion, criterion_group, criterion_main};
use fixel_bench::perf::{Runner, all_modes};
use std::time::Duration;

fn modes(c: &mut Criterion) {
    let mut g = c.benchmark_group("fixel");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_millis(600));
    for mode in all_modes() {
        let mut r = Runner::new(mode);
        g.bench_function(mode.name(), |b| b.iter(|| r.frame()));
    }
    g.finish();
}

criterion_group!(benches, modes);
criterion_main!(benches);
