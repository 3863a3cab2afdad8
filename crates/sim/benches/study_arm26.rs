//! The paper's 12 closed-loop simulations on one thread (h = 1/120 s, RKM at 1e-8), without
//! output or plotting. An OpenSim 4.6 implementation of the same loop takes about 12.4 s here.

use criterion::{Criterion, criterion_group, criterion_main};
use exo_sim::study::{Study, run_study};

fn bench(c: &mut Criterion) {
    let study = Study::paper().expect("the embedded paper study parses");
    let mut group = c.benchmark_group("study_arm26");
    group.sample_size(10);
    group.bench_function("twelve_simulations_one_thread", |b| {
        b.iter(|| run_study(&study, 1, |_| {}).expect("study runs"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
