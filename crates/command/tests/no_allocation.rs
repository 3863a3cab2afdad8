//! The fast solve and the activation inversion allocate nothing (counting global allocator).
#![allow(unsafe_code)]

mod common;

use common::{Rng, random_feasible, random_infeasible};
use exo_command::{ActivationDynamics, StaticOptimizer};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    // only the solving thread counts: the test harness's own threads may allocate meanwhile
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.try_with(|c| c.get()).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn solve_and_inversion_do_not_allocate() {
    let mut rng = Rng(0xa110c);
    let mut problems = Vec::new();
    for n_eq in 1..=3 {
        for case in 0..10 {
            problems.push(random_feasible(&mut rng, n_eq, 6 + 3 * case, case % 2 == 0, true));
            problems.push(random_infeasible(&mut rng, n_eq, 6 + 3 * case, false));
        }
    }
    let mut opt = StaticOptimizer::new(3, 40);
    let mut x = vec![0.0; 40];
    let dynamics = ActivationDynamics::ARM26;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    let mut checksum = 0.0;
    for d in &problems {
        let prob = d.problem(if d.n_var % 2 == 0 { 2.0 } else { 3.0 });
        let out = opt.solve(&prob, &mut x[..d.n_var]);
        checksum += out.objective;
        let cmd = dynamics.invert_exact(0.2, 0.1 + x[0].clamp(0.0, 0.8), 1.0 / 120.0).unwrap();
        checksum += cmd.excitation;
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(checksum.is_finite());
    assert_eq!(after - before, 0, "{} allocations in {} solves", after - before, problems.len());
}
