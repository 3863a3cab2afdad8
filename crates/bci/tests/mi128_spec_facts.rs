//! MI128.gdf against the facts and reference figures of ../shared/spec/bci.md (§1, §6.2, §9,
//! §13.3): header, events and durations, the first physical sample, the ERD table, the three
//! cross-validated settings and the online detector's informative figures.

use exo_bci::epochs::code_name;
use exo_bci::erd::{ErdSettings, erd_time_course};
use exo_bci::evaluate::{DecoderSettings, evaluate};
use exo_bci::lda::Shrinkage;
use exo_bci::online::{DecoderModel, DetectorSettings, detect, match_cues};
use exo_bci::{Recording, read_recording};

fn mi128() -> Option<Recording> {
    let shared = exo_osim::shared_or_skip(module_path!())?;
    Some(read_recording(&shared.join("data/eeg/MI128.gdf")).expect("MI128 reads"))
}

fn settings(band: (f64, f64), window: (f64, f64), shrinkage: Shrinkage) -> DecoderSettings {
    DecoderSettings {
        classes: vec![774, 780],
        band_hz: band,
        order: 4,
        window_s: window,
        csp_components: 3,
        shrinkage,
        channels: None,
    }
}

#[test]
fn header_channels_and_events() {
    let Some(r) = mi128() else { return };
    assert_eq!(r.format, "GDF 2.10");
    assert_eq!(r.duration_s, 388.0703125);
    let labels: Vec<&str> = r.channels.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["eeg:C3", "eeg:Cz", "eeg:C4", "eog:L", "eog:R", "eog:C"]);
    for c in &r.channels {
        assert_eq!(c.rate_hz, 128.0);
        assert_eq!(c.unit, "");
    }
    assert!(r.data.iter().all(|d| d.len() == 49673));
    // first sample of C3: d = 12, cal = 298.19942336659347/255
    assert_eq!(r.data[0][0], -1.4838183576208301);
    assert_eq!(r.events.len(), 280);
    assert_eq!(r.events[0].onset_s, 9.9921875);
    for e in &r.events {
        let want = match e.code.unwrap() {
            0x0311 => 0.0,
            0x0312 | 0x0300 => 6.5,
            0x0306 | 0x030C => 4.5,
            c if c & 0x8000 != 0 => 0.0,
            c => panic!("unexpected code {c:#x}"),
        };
        assert_eq!(e.duration_s, want, "code {:#06x} at {}", e.code.unwrap(), e.onset_s);
    }
    let cues: Vec<_> = r.events.iter().filter(|e| matches!(e.code, Some(774) | Some(780))).collect();
    assert_eq!(cues.len(), 40);
    assert_eq!(cues[0].onset_s, 11.4921875);
    assert_eq!(cues[0].code, Some(774));
}

#[test]
fn erd_reference_table() {
    let Some(r) = mi128() else { return };
    let s = ErdSettings {
        classes: vec![774, 780],
        band_hz: (8.0, 13.0),
        order: 4,
        baseline_s: (-1.5, -0.5),
        span_s: None,
        channels: None,
    };
    let e = erd_time_course(&r, &s).unwrap();
    assert_eq!(e.time_s.len(), 768);
    assert_eq!(e.time_s[0], -1.5);
    assert_eq!(*e.time_s.last().unwrap(), 4.4921875);
    // (column, mean 0.5-2.5 s, mean 1-4 s, minimum, time of the minimum)
    let table = [
        ("0x0306_eeg:C3", -36.07, -42.16, -77.30, 3.672),
        ("0x0306_eeg:Cz", 50.90, 46.60, -29.64, -0.609),
        ("0x0306_eeg:C4", -51.52, -59.89, -81.54, 4.492),
        ("0x030C_eeg:C3", 22.43, 32.31, -49.78, -0.969),
        ("0x030C_eeg:Cz", -12.21, -29.93, -56.95, 3.531),
        ("0x030C_eeg:C4", -9.33, -17.60, -56.57, 3.492),
    ];
    let mean = |v: &[f64], a: f64, b: f64| {
        let x: Vec<f64> = e.time_s.iter().zip(v).filter(|(t, _)| **t >= a && **t < b).map(|(_, v)| *v).collect();
        x.iter().sum::<f64>() / x.len() as f64
    };
    for (name, m1, m2, mn, tmin) in table {
        let col = e.columns.iter().find(|c| c.name() == name).unwrap_or_else(|| panic!("no column {name}"));
        let v = &col.erd_pct;
        assert!((mean(v, 0.5, 2.5) - m1).abs() < 0.006, "{name}: mean 0.5-2.5 = {}", mean(v, 0.5, 2.5));
        assert!((mean(v, 1.0, 4.0) - m2).abs() < 0.006, "{name}: mean 1-4 = {}", mean(v, 1.0, 4.0));
        let (i, m) =
            v.iter().enumerate().fold((0, f64::INFINITY), |(bi, bm), (i, &x)| if x < bm { (i, x) } else { (bi, bm) });
        assert!((m - mn).abs() < 0.006, "{name}: min {m}");
        assert!((e.time_s[i] - tmin).abs() < 0.001, "{name}: min at {}", e.time_s[i]);
    }
    assert_eq!(code_name(780), "0x030C");
}

#[test]
fn cross_validated_reference_results() {
    let Some(r) = mi128() else { return };
    // (band, window, shrinkage, accuracy, kappa, folds, confusion)
    let cases = [
        ((8.0, 30.0), (0.5, 2.5), Shrinkage::None, 0.875, 0.75, [0.875, 1.0, 0.875, 0.75, 0.875], [[19, 1], [4, 16]]),
        ((8.0, 13.0), (1.0, 4.0), Shrinkage::None, 0.95, 0.90, [1.0, 1.0, 0.875, 1.0, 0.875], [[20, 0], [2, 18]]),
        ((8.0, 30.0), (0.5, 2.5), Shrinkage::Auto, 0.875, 0.75, [0.875, 1.0, 0.875, 0.75, 0.875], [[19, 1], [4, 16]]),
    ];
    for (band, window, shrink, acc, kappa, folds, confusion) in cases {
        let ev = evaluate(&r, &settings(band, window, shrink), 5).unwrap();
        assert_eq!(ev.accuracy, acc, "{band:?} {shrink:?}");
        assert!((ev.kappa.unwrap() - kappa).abs() < 1e-12, "{band:?}: kappa {:?}", ev.kappa);
        assert_eq!(ev.folds, folds);
        assert_eq!(ev.confusion, confusion);
        assert_eq!(ev.chance_upper_95, 0.625);
        assert_eq!(ev.classes, [774, 780]);
        assert_eq!(ev.trials.len(), 40);
    }
}

#[test]
fn online_detector_informative_figures() {
    let Some(r) = mi128() else { return };
    let model = DecoderModel::fit(&r, &settings((8.0, 30.0), (0.5, 2.5), Shrinkage::None), None).unwrap();
    let cues: Vec<(f64, u16)> = r
        .events
        .iter()
        .filter(|e| matches!(e.code, Some(774) | Some(780)))
        .map(|e| (e.onset_s, e.code.unwrap()))
        .collect();
    let summary = |threshold: f64| {
        let det =
            detect(&model, DetectorSettings { threshold_pct: threshold, ..Default::default() }, &r, None).unwrap();
        let m = match_cues(&det, &cues, 6.5);
        assert_eq!(m.n_after_cue + m.n_elsewhere, det.len());
        (det.len(), m.n_after_cue, m.n_correct, m.median_latency_s.unwrap(), m.n_elsewhere)
    };
    let (n, after, correct, median, elsewhere) = summary(-30.0);
    assert_eq!((n, after, correct, elsewhere), (52, 36, 28, 16));
    assert!((median - 2.21).abs() < 0.005, "median latency {median}");
    let (n, after, correct, _, _) = summary(-50.0);
    assert_eq!((n, after, correct), (34, 25, 20));
}
