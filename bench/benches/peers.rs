//! Criterion benchmarks of the peers on sphere_floor (embedded-3dgfx 0.7,
//! euc 0.5) beside fixel's nearest modes: one frame per iteration (the
//! peers' clear is included here, unlike in the report).
//! `cargo bench -p fixel-bench --bench peers`.

use criterion::{Criterion, criterion_group, criterion_main};
use fixel::Interp;
use fixel_bench::perf::peers::{Euc, Gfx};
use fixel_bench::perf::{Filter, Format, Mode, Runner, SceneId};
use std::time::Duration;

fn peers(c: &mut Criterion) {
    let mut g = c.benchmark_group("sphere_floor");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for interp in [Interp::Span16, Interp::Perspective] {
        let mut r = Runner::new(Mode {
            scene: SceneId::SphereFloor,
            filter: Filter::Nearest,
            interp,
            format: Format::Rgb565,
        });
        g.bench_function(format!("fixel nearest {interp:?}"), |b| {
            b.iter(|| r.frame())
        });
    }
    let mut gfx = Gfx::new();
    g.bench_function("embedded-3dgfx 0.7", |b| b.iter(|| gfx.frame()));
    let mut euc = Euc::new();
    g.bench_function("euc 0.5", |b| b.iter(|| euc.frame()));
    g.finish();
}

criterion_group!(benches, peers);
criterion_main!(benches);
