//! exo-bci against the established toolboxes, run side by side on MI128.gdf
//! (`tests/oracle/mne_reference.py`): MNE-Python 1.13's GDF reader, scipy.signal's butter /
//! sosfilt_zi / sosfilt / sosfiltfilt, and MNE's Epochs + mne.decoding.CSP + scikit-learn's
//! LinearDiscriminantAnalysis(solver='lsqr') over deterministic folds, in 12 settings.
//!
//! The oracles live in a venv (`.ci/setup.d/bci.sh`): `$EXOLOOP_BCI_VENV`, default
//! `$HOME/.cache/exoloop-bci-venv`. The script runs once per test binary (about 8 s).

use exo_bci::evaluate::{DecoderSettings, cross_validate, offline_epochs};
use exo_bci::filter::{Sos, butter_bandpass, frequency_response, sosfilt, sosfilt_zi, sosfiltfilt};
use exo_bci::lda::Shrinkage;
use exo_bci::{Recording, read_recording};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

struct Oracle {
    dir: PathBuf,
    json: Value,
    rec: Recording,
}

fn python() -> Option<PathBuf> {
    let venv = std::env::var_os("EXOLOOP_BCI_VENV")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/exoloop-bci-venv")))?;
    let py = venv.join("bin/python");
    let ok = Command::new(&py).args(["-c", "import mne, scipy, sklearn, numpy"]).output().ok()?.status.success();
    ok.then_some(py)
}

fn oracle() -> Option<&'static Oracle> {
    static O: OnceLock<Option<Oracle>> = OnceLock::new();
    O.get_or_init(|| {
        let shared = exo_osim::shared_or_skip(module_path!())?;
        let Some(py) = python() else {
            exo_osim::skip_or_fail(
                module_path!(),
                "the MNE/scipy/scikit-learn venv is missing (run .ci/setup.d/bci.sh)",
            );
            return None;
        };
        let gdf = shared.join("data/eeg/MI128.gdf");
        let dir = std::env::temp_dir().join(format!("exo-bci-oracle-{}", std::process::id()));
        let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/oracle/mne_reference.py");
        let out = Command::new(py).arg(script).arg(&gdf).arg(&dir).output().expect("python runs");
        assert!(out.status.success(), "oracle script failed: {}", String::from_utf8_lossy(&out.stderr));
        let json: Value = serde_json::from_slice(&std::fs::read(dir.join("reference.json")).unwrap()).unwrap();
        Some(Oracle { dir, json, rec: read_recording(&gdf).unwrap() })
    })
    .as_ref()
}

fn blob(o: &Oracle, name: &str) -> Vec<f64> {
    std::fs::read(o.dir.join(format!("{name}.f64")))
        .unwrap()
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn reading_matches_mne_to_1e_6_microvolt() {
    let Some(o) = oracle() else { return };
    let r = &o.json["read"];
    let labels: Vec<&str> = r["ch_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let ours: Vec<&str> = o.rec.channels.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(ours, labels);
    let n = r["n_times"].as_u64().unwrap() as usize;
    let raw = blob(o, "raw");
    let mut max = 0.0f64;
    for (c, d) in o.rec.data.iter().enumerate() {
        assert_eq!(d.len(), n);
        for (i, v) in d.iter().enumerate() {
            max = max.max((v - raw[c * n + i]).abs());
        }
    }
    eprintln!("reading: max |ours - MNE| = {max:e} uV over 6 x {n} samples");
    assert!(max <= 1e-6);
    let pos: Vec<u64> = r["event_pos0"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let code: Vec<u64> = r["event_code"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert_eq!(o.rec.events.len(), pos.len());
    for (e, (p, c)) in o.rec.events.iter().zip(pos.iter().zip(&code)) {
        assert_eq!(e.onset_s, *p as f64 / 128.0);
        assert_eq!(e.code, Some(*c as u16));
    }
}

fn sos_of(v: &Value) -> Sos {
    Sos {
        sections: v
            .as_array()
            .unwrap()
            .iter()
            .map(|row| {
                let r: Vec<f64> = row.as_array().unwrap().iter().map(f).collect();
                [r[0], r[1], r[2], r[3], r[4], r[5]]
            })
            .collect(),
    }
}

#[test]
fn filter_designs_match_scipy_butter() {
    let Some(o) = oracle() else { return };
    let designs = o.json["designs"].as_array().unwrap();
    let (mut max_coef, mut max_resp, mut n_free) = (0.0f64, 0.0f64, 0);
    for d in designs {
        let (n, lo, hi, fs) = (d["order"].as_u64().unwrap() as usize, f(&d["lo"]), f(&d["hi"]), f(&d["fs"]));
        let theirs = sos_of(&d["sos"]);
        let ours = butter_bandpass(n, lo, hi, fs).unwrap();
        assert_eq!(ours.sections.len(), theirs.sections.len());
        if lo + hi == fs / 2.0 {
            // poles in ±p pairs: scipy's section order is decided by round-off; compare the cascade
            n_free += 1;
            for i in 1..400 {
                let fr = fs / 2.0 * i as f64 / 400.0;
                let (a, b) = (frequency_response(&ours, fr, fs), frequency_response(&theirs, fr, fs));
                max_resp = max_resp.max((a.0 - b.0).hypot(a.1 - b.1));
            }
            continue;
        }
        for (s, t) in ours.sections.iter().zip(&theirs.sections) {
            for j in 0..6 {
                max_coef = max_coef.max((s[j] - t[j]).abs());
            }
        }
    }
    eprintln!(
        "design: {} designs, max |coefficient diff| = {max_coef:e}; {n_free} with lo + hi = fs/2: max |H diff| = {max_resp:e}",
        designs.len()
    );
    assert!(designs.len() >= 160);
    assert!(max_coef <= 1e-12, "{max_coef:e}");
    assert!(max_resp <= 2e-11, "{max_resp:e}");
}

#[test]
fn causal_and_zero_phase_filtering_match_scipy() {
    let Some(o) = oracle() else { return };
    let n = o.rec.data[0].len();
    for (lo, hi) in [(8.0, 30.0), (8.0, 13.0)] {
        let sos = butter_bandpass(4, lo, hi, 128.0).unwrap();
        let key = format!("{lo}_{hi}");
        let zi_ref = &o.json["zi"][&key];
        let zi = sosfilt_zi(&sos);
        let mut max_zi = 0.0f64;
        for (s, z) in zi.iter().enumerate() {
            for j in 0..2 {
                max_zi = max_zi.max((z[j] - f(&zi_ref[s][j])).abs());
            }
        }
        let ff = blob(o, &format!("filtfilt_{key}"));
        let sf = blob(o, &format!("sosfilt_{key}"));
        let (mut rel_ff, mut rel_sf) = (0.0f64, 0.0f64);
        for c in 0..3 {
            let y = sosfiltfilt(&sos, &o.rec.data[c]).unwrap();
            let yc = sosfilt(&sos, &o.rec.data[c]);
            let peak = ff[c * n..(c + 1) * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let peak_c = sf[c * n..(c + 1) * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                rel_ff = rel_ff.max((y[i] - ff[c * n + i]).abs() / peak);
                rel_sf = rel_sf.max((yc[i] - sf[c * n + i]).abs() / peak_c);
            }
        }
        eprintln!("{key} Hz: sosfilt_zi max diff {max_zi:e}; sosfiltfilt {rel_ff:e}, sosfilt {rel_sf:e} of max |y|");
        assert!(max_zi <= 1e-14);
        assert!(rel_ff <= 1e-12);
        assert!(rel_sf <= 1e-12);
    }
}

#[test]
fn pipeline_matches_mne_csp_and_sklearn_lda_in_every_prediction() {
    let Some(o) = oracle() else { return };
    let (mut max_feat, mut max_dec, mut max_filt, mut max_eval) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let pipes = o.json["pipelines"].as_array().unwrap();
    for p in pipes {
        let nums = |k: &str| -> Vec<f64> { p[k].as_array().unwrap().iter().map(f).collect() };
        let band = nums("band");
        let win = nums("window");
        let k = p["k"].as_u64().unwrap() as usize;
        let folds = p["folds"].as_u64().unwrap() as usize;
        let shrinkage = if p["shrinkage"] == "auto" { Shrinkage::Auto } else { Shrinkage::None };
        let classes: Vec<u16> = p["classes"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u16).collect();
        let s = DecoderSettings {
            classes,
            band_hz: (band[0], band[1]),
            order: 4,
            window_s: (win[0], win[1]),
            csp_components: k,
            shrinkage,
            channels: None,
        };
        let (epochs, cues, _) = offline_epochs(&o.rec, &s).unwrap();
        let ev = cross_validate(&epochs, &cues, k, folds, shrinkage).unwrap();
        let what = format!("{band:?} {win:?} K={k} F={folds} {shrinkage:?} {:?}", s.classes);
        let codes: Vec<u16> = p["codes"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u16).collect();
        assert_eq!(epochs.codes, codes, "{what}: trial codes");
        let cue: Vec<f64> = p["cue_sample"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() / 128.0).collect();
        let pred: Vec<u16> = p["predicted"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u16).collect();
        let dec = nums("decision");
        for (i, t) in ev.trials.iter().enumerate() {
            assert_eq!(t.cue_s, cue[i], "{what}: trial {i} cue");
            assert_eq!(t.predicted, pred[i], "{what}: trial {i} prediction");
            max_dec = max_dec.max((t.decision - dec[i]).abs());
            for j in 0..k {
                max_feat = max_feat.max((t.features[j] - f(&p["features"][i][j])).abs());
            }
        }
        for (fi, csp) in ev.fold_csp.iter().enumerate() {
            for j in 0..k {
                let theirs: Vec<f64> = p["filters"][fi][j].as_array().unwrap().iter().map(f).collect();
                let scale = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let dot: f64 = csp.filters[j].iter().zip(&theirs).map(|(a, b)| a * b).sum();
                let sign = dot.signum();
                for (a, b) in csp.filters[j].iter().zip(&theirs) {
                    max_filt = max_filt.max((sign * a - b).abs() / scale);
                }
                max_eval = max_eval.max((csp.eigenvalues[j] - f(&p["evals"][fi][j])).abs());
            }
        }
        assert_eq!(ev.accuracy, f(&p["accuracy"]), "{what}");
        assert!((ev.kappa.unwrap() - f(&p["kappa"])).abs() < 1e-12, "{what}: kappa");
        assert_eq!(ev.folds, nums("fold_accuracy"), "{what}");
    }
    eprintln!(
        "pipeline, {} settings: max |diff| features {max_feat:e}, decisions {max_dec:e}, CSP filters {max_filt:e} of max |w| (up to sign), eigenvalues {max_eval:e}; no prediction differs",
        pipes.len()
    );
    assert!(max_feat <= 1e-11, "{max_feat:e}");
    assert!(max_dec <= 1e-10, "{max_dec:e}");
    assert!(max_filt <= 1e-10, "{max_filt:e}");
    assert!(max_eval <= 1e-12, "{max_eval:e}");
}

#[test]
fn chance_bound_matches_scipy_binom_ppf() {
    let Some(o) = oracle() else { return };
    for c in o.json["chance"].as_array().unwrap() {
        let (n, k, q) =
            (c["n"].as_u64().unwrap() as usize, c["classes"].as_u64().unwrap() as usize, c["q"].as_u64().unwrap());
        assert_eq!(exo_bci::evaluate::chance_upper_95(n, k), q as f64 / n as f64, "n = {n}, {k} classes");
    }
}

#[test]
fn erd_matches_a_numpy_evaluation_of_the_definition() {
    let Some(o) = oracle() else { return };
    let s = exo_bci::erd::ErdSettings {
        classes: vec![774, 780],
        band_hz: (8.0, 13.0),
        order: 4,
        baseline_s: (-1.5, -0.5),
        span_s: None,
        channels: None,
    };
    let e = exo_bci::erd::erd_time_course(&o.rec, &s).unwrap();
    let theirs = blob(o, "erd_8_13");
    let rows = e.time_s.len();
    assert_eq!(theirs.len(), 6 * rows);
    let mut max_rel = 0.0f64;
    for (c, col) in e.columns.iter().enumerate() {
        let t = &theirs[c * rows..(c + 1) * rows];
        let peak = t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in col.erd_pct.iter().zip(t) {
            max_rel = max_rel.max((a - b).abs() / peak);
        }
    }
    eprintln!("ERD 8-13 Hz, 6 columns x {rows} rows: max |diff| = {max_rel:e} of the column's peak");
    assert!(max_rel <= 1e-12, "{max_rel:e}");
}
