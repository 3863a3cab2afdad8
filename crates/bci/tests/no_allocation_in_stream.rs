//! Streaming allocates nothing: a counting global allocator around `OnlineDetector::push` over
//! the whole of MI128 (3105 updates, 52 detections), and around `IntentionReference::sample` at
//! 120 Hz over the recording (the loop's reference source).
#![allow(unsafe_code)] // a global allocator is unsafe by definition

use exo_bci::evaluate::DecoderSettings;
use exo_bci::intention::{ClassTarget, IntentionReference, IntentionSettings};
use exo_bci::lda::Shrinkage;
use exo_bci::online::{DecoderModel, DetectorSettings, OnlineDetector};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    // only this test's thread counts: the harness's threads may allocate meanwhile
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

fn counted<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    (r, ALLOCATIONS.load(Ordering::Relaxed) - before)
}

#[test]
fn detector_and_reference_source_do_not_allocate_while_streaming() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let rec = exo_bci::read_recording(&shared.join("data/eeg/MI128.gdf")).unwrap();
    let s = DecoderSettings {
        classes: vec![774, 780],
        band_hz: (8.0, 30.0),
        order: 4,
        window_s: (0.5, 2.5),
        csp_components: 3,
        shrinkage: Shrinkage::None,
        channels: None,
    };
    let model = DecoderModel::fit(&rec, &s, None).unwrap();
    let mut det = OnlineDetector::new(model.clone(), DetectorSettings::default()).unwrap();
    let mut x = [0.0; 3];
    let (n, allocs) = counted(|| {
        let mut n = 0;
        for i in 0..rec.data[0].len() {
            for c in 0..3 {
                x[c] = rec.data[c][i];
            }
            n += usize::from(det.push(&x).is_some());
        }
        n
    });
    assert_eq!(n, 52);
    assert_eq!(allocs, 0, "OnlineDetector::push allocated");
    let settings = IntentionSettings {
        initial_q: 0.2,
        targets: vec![ClassTarget { code: 774, target: 0.2 }, ClassTarget { code: 780, target: 1.4 }],
        latency_s: 0.3,
        movement_duration_s: 1.0,
    };
    let mut r = IntentionReference::new(model, DetectorSettings::default(), &rec, settings).unwrap();
    let (q, allocs) = counted(|| (0..(388.0 * 120.0) as usize).map(|k| r.sample(k as f64 / 120.0).q).sum::<f64>());
    assert!(q.is_finite());
    assert_eq!(r.detections().len(), 52);
    assert_eq!(allocs, 0, "IntentionReference::sample allocated");
    // reset gives the same run again
    let first: Vec<_> = r.movements().to_vec();
    r.reset();
    for k in 0..(388.0 * 120.0) as usize {
        r.sample(k as f64 / 120.0);
    }
    assert_eq!(r.movements(), &first[..]);
}
