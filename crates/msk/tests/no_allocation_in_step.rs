//! The integration step allocates nothing: a counting global allocator around `advance_to`
//! (arm26, shoulder locked, run b excitations, 0.2 s at accuracy 1e-8, thousands of evaluations).
#![allow(unsafe_code)] // a global allocator is unsafe by definition

use exo_msk::State;
use exo_msk::forward::{EngineSystem, integrator_for};
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, equilibrate_muscles};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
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
fn integration_steps_do_not_allocate() {
    let mut model = Model::from_document(&exo_msk::model::builtin::arm26_document()).unwrap();
    let c = model.names.coordinate("r_shoulder_elev").unwrap();
    model.lock_coordinate(c, None);
    let controls: Vec<f64> =
        model.names.actuators.iter().map(|n| if n.starts_with("TRI") { 0.05 } else { 0.5 }).collect();
    let mut state = State::default_for(&model);
    let mut ws = Workspace::new(&model);
    equilibrate_muscles(&model, &mut state, &mut ws).unwrap();
    let mut integ = integrator_for(&model, MersonSettings { accuracy: 1e-8, ..Default::default() });
    let mut sys = EngineSystem { model: &model, ws: &mut ws, controls: &controls };
    // warm up (first evaluation fills caches)
    integ.advance_to(&mut sys, &mut state.t, &mut state.y, 0.01).unwrap();
    let before = integ.stats;
    COUNTING.with(|c| c.set(true));
    integ.advance_to(&mut sys, &mut state.t, &mut state.y, 0.2).unwrap();
    COUNTING.with(|c| c.set(false));
    let evaluations = integ.stats.rhs_evaluations - before.rhs_evaluations;
    let n = ALLOCATIONS.load(Ordering::SeqCst);
    eprintln!("{evaluations} right-hand-side evaluations, {n} allocations");
    assert!(evaluations > 100);
    assert_eq!(n, 0, "allocations inside integration steps");
}
