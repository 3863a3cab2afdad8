//! Speed of exo-bci on MI128.gdf, to be read side by side with `bench/bci_mne_baseline.py`
//! (the same pipeline in MNE-Python + scipy + scikit-learn):
//! - `evaluate_mi128`: read the file, zero-phase band-pass, epochs, 5 folds of CSP + LDA
//!   (`exoloop bci evaluate ... --band 8,30 --order 4 --window 0.5,2.5 --csp 3 --folds 5`);
//! - `online_detector_mi128`: the causal detector over the whole 388.07 s recording with a
//!   fitted decoder (real time / this = the speed-up over real time);
//! - `intention_reference_mi128`: the EEG-driven reference sampled at 120 Hz over the recording.

use criterion::{Criterion, criterion_group, criterion_main};
use exo_bci::evaluate::{DecoderSettings, evaluate};
use exo_bci::intention::{ClassTarget, IntentionReference, IntentionSettings};
use exo_bci::lda::Shrinkage;
use exo_bci::online::{DecoderModel, DetectorSettings, detect};
use exo_bci::read_recording;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let gdf = shared.join("data/eeg/MI128.gdf");
    let s = DecoderSettings {
        classes: vec![774, 780],
        band_hz: (8.0, 30.0),
        order: 4,
        window_s: (0.5, 2.5),
        csp_components: 3,
        shrinkage: Shrinkage::None,
        channels: None,
    };
    let rec = read_recording(&gdf).expect("MI128 reads");
    let mut g = c.benchmark_group("bci");
    g.sample_size(30);
    g.bench_function("evaluate_mi128", |b| {
        b.iter(|| {
            let r = read_recording(&gdf).unwrap();
            black_box(evaluate(&r, &s, 5).unwrap().accuracy)
        })
    });
    let model = DecoderModel::fit(&rec, &s, None).unwrap();
    g.bench_function("online_detector_mi128", |b| {
        b.iter(|| black_box(detect(&model, DetectorSettings::default(), &rec, None).unwrap().len()))
    });
    let settings = IntentionSettings {
        initial_q: 0.2,
        targets: vec![ClassTarget { code: 774, target: 0.2 }, ClassTarget { code: 780, target: 1.4 }],
        latency_s: 0.3,
        movement_duration_s: 1.0,
    };
    g.bench_function("intention_reference_mi128", |b| {
        b.iter(|| {
            let mut r =
                IntentionReference::new(model.clone(), DetectorSettings::default(), &rec, settings.clone()).unwrap();
            let mut acc = 0.0;
            for k in 0..(388.07 * 120.0) as usize {
                acc += r.sample(k as f64 / 120.0).q;
            }
            black_box(acc)
        })
    });
    g.finish();
    eprintln!("recording: {} s of EEG (real-time ratio = this / the online time)", rec.duration_s);
}

criterion_group!(benches, bench);
criterion_main!(benches);
