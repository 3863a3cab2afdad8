//! Causality (spec §10): for the online detector and the EEG-driven reference source, removing
//! or replacing the EEG from sample n_T on changes nothing they output before n_T, bit for bit,
//! whenever the model is fixed (a separate training recording, or training that ends by T).

use exo_bci::evaluate::DecoderSettings;
use exo_bci::intention::{ClassTarget, IntentionReference, IntentionSettings, ReferenceSample};
use exo_bci::lda::Shrinkage;
use exo_bci::online::{DecoderModel, Detection, DetectorSettings, detect};
use exo_bci::{Recording, read_recording};

fn mi128() -> Option<Recording> {
    let shared = exo_osim::shared_or_skip(module_path!())?;
    Some(read_recording(&shared.join("data/eeg/MI128.gdf")).unwrap())
}

fn settings() -> DecoderSettings {
    DecoderSettings {
        classes: vec![774, 780],
        band_hz: (8.0, 30.0),
        order: 4,
        window_s: (0.5, 2.5),
        csp_components: 3,
        shrinkage: Shrinkage::None,
        channels: None,
    }
}

/// `rec` with every sample from `n_t` on replaced by deterministic noise of ±50 µV.
fn replaced_after(rec: &Recording, n_t: usize) -> Recording {
    let mut r = rec.clone();
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    for d in &mut r.data {
        for v in d.iter_mut().skip(n_t) {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            *v = (s % 10_000) as f64 / 100.0 - 50.0;
        }
    }
    r
}

fn same_bits(a: &Detection, b: &Detection) -> bool {
    a.sample == b.sample
        && a.class == b.class
        && a.decision.to_bits() == b.decision.to_bits()
        && a.erd_pct.to_bits() == b.erd_pct.to_bits()
}

fn check_detector(model: &DecoderModel, full: &Recording, t_cut_s: f64) -> usize {
    let det = DetectorSettings::default();
    let all = detect(model, det, full, None).unwrap();
    let n_t = (t_cut_s * 128.0).round() as usize;
    let before: Vec<&Detection> = all.iter().filter(|d| d.sample < n_t).collect();
    let variants = [
        ("--stop-s", detect(model, det, full, Some(t_cut_s)).unwrap()),
        ("truncated", detect(model, det, &full.truncated(n_t), None).unwrap()),
        ("replaced", detect(model, det, &replaced_after(full, n_t), None).unwrap()),
    ];
    for (what, v) in &variants {
        let early: Vec<&Detection> = v.iter().filter(|d| d.sample < n_t).collect();
        assert_eq!(early.len(), before.len(), "{what} at {t_cut_s} s: rows before the cut");
        for (a, b) in early.iter().zip(&before) {
            assert!(same_bits(a, b), "{what} at {t_cut_s} s: {a:?} vs {b:?}");
        }
        if *what != "replaced" {
            assert!(v.iter().all(|d| d.sample < n_t), "{what}: a row at or after the cut");
        }
    }
    before.len()
}

#[test]
fn detector_with_a_fixed_model_ignores_the_future() {
    let Some(rec) = mi128() else { return };
    // a model fitted on a separate recording: here MI128 itself as the training file, streamed
    // EEG modified after the cut
    let model = DecoderModel::fit(&rec, &settings(), None).unwrap();
    let rows = check_detector(&model, &rec, 200.0);
    assert_eq!(rows, 29, "the spec's 29 rows before 200 s");
    for t in [40.0, 100.3, 300.0, 387.0] {
        check_detector(&model, &rec, t);
    }
}

#[test]
fn detector_trained_until_t_tr_on_the_same_file_is_causal_for_t_after_t_tr() {
    let Some(rec) = mi128() else { return };
    let model = DecoderModel::fit(&rec, &settings(), Some(150.0)).unwrap();
    // the model seen from a cut file is the same model
    for t in [150.0, 170.0, 250.0] {
        let n_t = (t * 128.0) as usize;
        let cut_model = DecoderModel::fit(&rec.truncated(n_t), &settings(), Some(150.0)).unwrap();
        assert_eq!(cut_model, model, "model refitted on the file cut at {t} s");
        let replaced_model = DecoderModel::fit(&replaced_after(&rec, n_t), &settings(), Some(150.0)).unwrap();
        assert_eq!(replaced_model, model);
        check_detector(&model, &rec, t);
    }
    assert!(model.n_train_trials >= 10);
}

fn reference(model: &DecoderModel, eeg: &Recording) -> IntentionReference {
    let s = IntentionSettings {
        initial_q: 0.2,
        targets: vec![ClassTarget { code: 774, target: 0.2 }, ClassTarget { code: 780, target: 1.4 }],
        latency_s: 0.3,
        movement_duration_s: 1.0,
    };
    IntentionReference::new(model.clone(), DetectorSettings::default(), eeg, s).unwrap()
}

fn bits(r: ReferenceSample) -> [u64; 3] {
    [r.q.to_bits(), r.qd.to_bits(), r.qdd.to_bits()]
}

#[test]
fn reference_source_ignores_the_future() {
    let Some(rec) = mi128() else { return };
    let model = DecoderModel::fit(&rec, &settings(), Some(150.0)).unwrap();
    let dt = 1.0 / 120.0;
    let steps = (388.0 / dt) as usize;
    let mut full = reference(&model, &rec);
    let full_out: Vec<[u64; 3]> = (0..steps).map(|k| bits(full.sample(k as f64 * dt))).collect();
    assert!(full.movements().len() > 20, "the reference moves: {} movements", full.movements().len());
    for t_cut in [160.0, 230.5, 330.0] {
        let n_t = (t_cut * 128.0) as usize;
        for (what, eeg) in [("truncated", rec.truncated(n_t)), ("replaced", replaced_after(&rec, n_t))] {
            let mut r = reference(&model, &eeg);
            for (k, want) in full_out.iter().enumerate() {
                let t = k as f64 * dt;
                if t * 128.0 >= n_t as f64 {
                    break;
                }
                assert_eq!(bits(r.sample(t)), *want, "{what} at {t_cut} s: reference at t = {t}");
            }
        }
    }
    // asking about the past again returns what was output then
    let mut r = reference(&model, &rec);
    let late = bits(r.sample(300.0));
    assert_eq!(late, full_out[(300.0 / dt) as usize]);
    for k in (0..steps).step_by(97) {
        assert_eq!(bits(r.sample(k as f64 * dt)), full_out[k], "re-asked at step {k}");
    }
}

#[test]
fn training_on_the_first_trials_sees_nothing_after_them() {
    let Some(rec) = mi128() else { return };
    use exo_bci::online::Training;
    let model = DecoderModel::fit_on(&rec, &settings(), Training::FirstTrials(20)).unwrap();
    assert_eq!(model.n_train_trials, 20);
    let end = model.n_train_samples;
    // the 20th cue's window ends there: cutting the file there gives the same model
    let cut = DecoderModel::fit_on(&rec.truncated(end), &settings(), Training::FirstTrials(20)).unwrap();
    assert_eq!(cut, model);
    check_detector(&model, &rec, end as f64 / 128.0 + 30.0);
    assert!(DecoderModel::fit_on(&rec, &settings(), Training::FirstTrials(41)).is_err());
}

#[test]
fn a_scenario_spec_builds_the_reference_source() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let spec: exo_bci::config::BciSpec = toml::from_str(
        r#"
        file = "data/eeg/MI128.gdf"
        targets = { "0x0306" = 0.3, "0x030C" = 1.4 }
        train_trials = 20
        latency_s = 0.25
        initial_rad = 0.3
        "#,
    )
    .unwrap();
    let mut r = spec.build(&shared).unwrap();
    assert_eq!(r.cues().len(), 40);
    assert_eq!(r.cue_at(11.5), Some(774));
    assert_eq!(r.cue_at(11.4), None);
    assert_eq!(r.sample(0.0).q, 0.3);
    let _ = r.sample(388.0);
    assert!(!r.detections().is_empty());
    let m = r.movements()[0];
    assert_eq!(m.start_s, m.detection.detected_s + 0.25);
    let bad = exo_bci::config::BciSpec { file: "nope.gdf".into(), ..spec };
    let e = bad.build(&shared).err().unwrap().to_string();
    assert!(e.contains("nope.gdf"), "{e}");
}
