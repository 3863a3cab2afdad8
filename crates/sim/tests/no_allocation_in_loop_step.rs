//! A control step of the loop allocates nothing once the loop is reset (the result's columns
//! are reserved for the whole run): a counting global allocator around `step()` for the paper's
//! assisted 5 kg condition (devices, static optimisation, activation inversion, analyses,
//! probes and the integration over the step).
#![allow(unsafe_code)] // a global allocator is unsafe by definition

use exo_sim::scenario::Scenario;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    // only the stepping thread counts: the test harness's own threads may allocate meanwhile
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn counting() -> bool {
    COUNTING.try_with(|c| c.get()).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counting() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn loop_steps_do_not_allocate() {
    let s = Scenario::paper(1.0, 5.0, true);
    let mut lp = s.build(Path::new("."), None, "t").unwrap();
    lp.reset().unwrap();
    // the first step fills the engine's caches
    lp.step().unwrap();
    COUNTING.with(|c| c.set(true));
    let mut steps = 0;
    while !lp.is_done() {
        lp.step().unwrap();
        steps += 1;
    }
    COUNTING.with(|c| c.set(false));
    let n = ALLOCATIONS.load(Ordering::Relaxed);
    eprintln!("{steps} control steps, {n} allocations");
    assert_eq!(steps, 120);
    assert_eq!(n, 0, "a control step allocated");
    assert_eq!(lp.result().unwrap().n_samples(), 121);
}
