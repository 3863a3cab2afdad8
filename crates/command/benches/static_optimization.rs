//! Static-optimisation solve times: 6 muscles with one and two equalities (fast solver, cold and warm),
//! plus the Clarabel oracle (tests/common/clarabel_oracle.rs) for comparison, and the exact activation inversion.

use criterion::{Criterion, criterion_group, criterion_main};
use exo_command::{ActivationDynamics, SoProblem, StaticOptimizer};
use std::hint::black_box;

#[path = "../tests/common/clarabel_oracle.rs"]
mod clarabel_oracle;

// arm26-like: moment arm (m) x optimal force (N) per unit activation, elbow row and shoulder row
const A1: [f64; 6] = [-0.02 * 798.5, -0.02 * 624.3, -0.019 * 624.3, 0.035 * 435.6, 0.03 * 987.3, 0.028 * 624.3];
const A2: [f64; 12] = [
    -0.02 * 798.5,
    -0.02 * 624.3,
    -0.019 * 624.3,
    0.035 * 435.6,
    0.03 * 987.3,
    0.028 * 624.3,
    -0.015 * 798.5,
    0.01 * 624.3,
    0.0,
    0.012 * 435.6,
    0.0,
    0.0,
];

fn bench(c: &mut Criterion) {
    let lower = [0.01; 6];
    let upper = [1.0; 6];
    let b1 = [12.0];
    let p1 = SoProblem::new(1, 6, &A1, &b1, &lower, &upper).unwrap();
    let b2 = [12.0, 3.0];
    let p2 = SoProblem::new(2, 6, &A2, &b2, &lower, &upper).unwrap();
    let mut x = [0.0; 6];

    let mut cold = StaticOptimizer::new(2, 6).with_warm_start(false);
    let mut warm = StaticOptimizer::new(2, 6);
    c.bench_function("so_6_muscles_1_eq_cold", |bch| bch.iter(|| cold.solve(black_box(&p1), &mut x)));
    c.bench_function("so_6_muscles_1_eq_warm", |bch| bch.iter(|| warm.solve(black_box(&p1), &mut x)));
    c.bench_function("so_6_muscles_2_eq_cold", |bch| bch.iter(|| cold.solve(black_box(&p2), &mut x)));
    c.bench_function("so_6_muscles_2_eq_warm", |bch| bch.iter(|| warm.solve(black_box(&p2), &mut x)));
    c.bench_function("so_6_muscles_1_eq_clarabel", |bch| bch.iter(|| clarabel_oracle::solve(black_box(&p1))));
    c.bench_function("so_6_muscles_2_eq_clarabel", |bch| bch.iter(|| clarabel_oracle::solve(black_box(&p2))));
    let dynamics = ActivationDynamics::ARM26;
    c.bench_function("activation_invert_exact", |bch| {
        bch.iter(|| dynamics.invert_exact(black_box(0.2), black_box(0.3), 1.0 / 120.0))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
