//! write_study on SYNTHETIC test data (tests/common): every file exists, headers are exact, the
//! summary math matches hand values, the .sto header parses, the HTML is self-contained, the
//! figures are real PNG/SVG files.

mod common;

use std::path::Path;

use exo_report::{FIGURES, ReportError, write_study};
use exo_sim::results::{ConditionKey, ConditionResult, Measure, Speed, StudyResults, required_columns, rms};

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn writes_every_file_with_exact_headers() {
    let study = common::synthetic_study();
    let dir = common::out_dir("full");
    let written = write_study(&study, &dir).expect("write_study");

    // 12 x (csv, sto) + summary.csv + peaks.csv + summary.md + 6 x (png, svg) + report.html
    assert_eq!(written.len(), 24 + 3 + 2 * FIGURES.len() + 1);
    for p in &written {
        assert!(p.is_file(), "missing {}", p.display());
        assert!(std::fs::metadata(p).unwrap().len() > 0, "empty {}", p.display());
    }
    for key in ConditionKey::study() {
        for ext in ["csv", "sto"] {
            assert!(dir.join(format!("{}.{ext}", key.file_stem())).is_file());
        }
    }
    for name in
        ["summary.csv", "peaks.csv", "summary.md", "report.html", "fast_0kg_unassisted.csv", "slow_5kg_assisted.sto"]
    {
        assert!(dir.join(name).is_file(), "{name}");
    }
    // no temporary file left behind
    for e in std::fs::read_dir(&dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.contains(".tmp"), "leftover temporary {n}");
    }

    let summary = read(&dir.join("summary.csv"));
    assert_eq!(
        summary.lines().next(),
        Some("speed,load_kg,measure,unassisted_rms,assisted_rms,reduction_percent,paper_reduction_percent")
    );
    assert_eq!(summary.lines().count(), 1 + 2 * 3 * 4);
    let peaks = read(&dir.join("peaks.csv"));
    assert_eq!(
        peaks.lines().next(),
        Some("speed,load_kg,strap_normal_peak_n,strap_shear_peak_n,flexor_tension_peak_n")
    );
    assert_eq!(peaks.lines().count(), 1 + 6);

    let muscles: Vec<String> = common::MUSCLES.iter().map(|s| s.to_string()).collect();
    let expected = required_columns(&muscles).join(",") + ",biceps_activation,metabolic_rate_no_basal";
    let csv = read(&dir.join("fast_2kg_assisted.csv"));
    assert_eq!(csv.lines().next(), Some(expected.as_str()));
    assert!(expected.starts_with("time,q_ref,r_elbow_flex,r_elbow_flex_speed,TRIlong_activation,"));
    assert!(expected.ends_with(",flexor_activation,muscle_moment,device_moment,joint_reaction_force,flexor_tension,extensor_tension,strap_normal_force,strap_shear_force,metabolic_rate,so_status,biceps_activation,metabolic_rate_no_basal"));
    assert_eq!(csv.lines().count(), 1 + 121);

    let md = read(&dir.join("summary.md"));
    for needle in [
        "| Flexor activation | fast |",
        "Peak forces",
        "tracking RMS (mrad)",
        "infeasible",
        "73.72",
        "metabolic_rate_no_basal (W)",
    ] {
        assert!(md.contains(needle), "summary.md lacks {needle:?}");
    }
}

#[test]
fn summary_csv_matches_independent_rms() {
    let study = common::synthetic_study();
    let dir = common::out_dir("summary_math");
    write_study(&study, &dir).expect("write_study");
    let text = read(&dir.join("summary.csv"));
    let mut checked = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 7, "{line}");
        let speed = Speed::parse(f[0]).expect("speed");
        let load: f64 = f[1].parse().expect("load is a number");
        let measure = Measure::parse(f[2]).expect("measure");
        let (u, a): (f64, f64) = (f[3].parse().unwrap(), f[4].parse().unwrap());
        let red: f64 = f[5].parse().unwrap();
        // independent RMS: sqrt(sum x^2 / n) by a plain loop
        let col = |assisted: bool| -> f64 {
            let c = study.find(speed, load, assisted).unwrap();
            let x = c.column(measure.column()).unwrap();
            let mut s = 0.0;
            for v in x {
                s += v * v;
            }
            (s / x.len() as f64).sqrt()
        };
        assert!((u - col(false)).abs() <= 1e-12 * u.abs().max(1.0), "{line}");
        assert!((a - col(true)).abs() <= 1e-12 * a.abs().max(1.0), "{line}");
        assert!((red - 100.0 * (u - a) / u).abs() < 1e-9, "{line}");
        let paper: f64 = f[6].parse().expect("paper value present for study loads");
        assert_eq!(Some(paper), measure.paper_reduction_percent(speed, load));
        checked += 1;
    }
    assert_eq!(checked, 24);
    assert_eq!(Measure::FlexorActivation.paper_reduction_percent(Speed::Fast, 0.0), Some(73.72));
    assert_eq!(Measure::MetabolicRate.paper_reduction_percent(Speed::Slow, 5.0), Some(75.89));
}

/// A tiny hand-made study: values whose RMS and reduction are known exactly.
fn hand_study() -> StudyResults {
    let muscles = vec!["BIClong".to_string()];
    let mk = |assisted: bool, v: [f64; 4]| {
        let key = ConditionKey { speed: Speed::Slow, load_kg: 2.0, assisted };
        let mut c = ConditionResult::new(key, muscles.clone(), 4);
        for (k, x) in v.iter().enumerate() {
            let t = k as f64 * 0.5;
            // time q_ref q qd act exc flex moment device jrf T1 T2 normal shear metab status
            c.push_sample(&[t, 0.1 * t, 0.1 * t, 0.1, 0.2, 0.2, *x, *x, 0.0, 10.0 * x, -x, 0.0, *x, -2.0 * x, *x, 0.0])
                .unwrap();
        }
        c
    };
    StudyResults {
        // unassisted RMS 3 (|x| = 3 everywhere), assisted RMS 1 -> reduction 66.67 %
        conditions: vec![mk(false, [3.0, -3.0, 3.0, -3.0]), mk(true, [1.0, -1.0, 1.0, 1.0])],
        simulation_wall_s: 0.01,
        control_step_s: 0.5,
        jobs: 1,
        settings: vec![],
    }
}

#[test]
fn summary_and_peaks_hand_values() {
    let s = hand_study();
    let rows = s.summary();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let scale = if r.measure == Measure::JointReactionForce { 10.0 } else { 1.0 };
        assert!((r.unassisted_rms - 3.0 * scale).abs() < 1e-12, "{r:?}");
        assert!((r.assisted_rms - scale).abs() < 1e-12, "{r:?}");
        assert!((r.reduction_percent - 200.0 / 3.0).abs() < 1e-9, "{r:?}");
        assert_eq!(r.speed, Speed::Slow);
    }
    assert_eq!(rows[2].paper_reduction_percent, Some(49.1));
    let p = s.peaks();
    assert_eq!(p.len(), 1);
    assert_eq!((p[0].strap_normal_peak_n, p[0].strap_shear_peak_n, p[0].flexor_tension_peak_n), (1.0, 2.0, 1.0));
    assert_eq!(rms(&[3.0, -3.0, 3.0, -3.0]), Some(3.0));

    // the writers on the hand study: one load, one speed
    let dir = common::out_dir("hand");
    write_study(&s, &dir).expect("write_study");
    let text = read(&dir.join("summary.csv"));
    assert!(text.contains("\nslow,2,flexor_activation,3,1,66.66666666666667,80.9\n"), "{text}");
    let peaks = read(&dir.join("peaks.csv"));
    assert_eq!(peaks.lines().nth(1), Some("slow,2,1,2,1"));
}

#[test]
fn sto_header_parses_and_round_trips() {
    let study = common::synthetic_study();
    let dir = common::out_dir("sto");
    write_study(&study, &dir).expect("write_study");
    let c = study.find(Speed::Slow, 5.0, true).unwrap();
    let path = dir.join("slow_5kg_assisted.sto");
    let text = read(&path);
    let head: Vec<&str> = text.lines().take(6).collect();
    assert_eq!(head[0], "slow_5kg_assisted");
    assert_eq!(head[1], "version=1");
    assert_eq!(head[2].trim(), format!("nRows={}", c.n_samples()));
    assert_eq!(head[3], format!("nColumns={}", c.columns.len()));
    assert_eq!(head[4], "inDegrees=no");
    assert_eq!(head[5], "endheader");
    let labels: Vec<&str> = text.lines().nth(6).unwrap().split('\t').collect();
    assert_eq!(labels, c.column_names());
    let t = exo_osim::read_table(&path).expect("our .sto parses with exo-osim's reader");
    assert_eq!(t.rows.len(), 241);
    assert_eq!(t.labels.len(), c.columns.len());
    assert!(!t.in_degrees);
    let k = t.column("so_status").unwrap();
    assert!(t.rows.iter().all(|r| r[k] == 0.0 || r[k] == 1.0));
    let q = t.column_values("r_elbow_flex").unwrap();
    assert_eq!(q.as_slice(), c.column("r_elbow_flex").unwrap());
    let csv = exo_osim::read_table(&dir.join("slow_5kg_assisted.csv")).unwrap();
    assert_eq!(csv.rows, t.rows);
}

#[test]
fn html_is_self_contained_and_figures_are_real() {
    let study = common::synthetic_study();
    let dir = common::out_dir("html");
    write_study(&study, &dir).expect("write_study");
    let html = read(&dir.join("report.html"));
    assert!(html.starts_with("<!DOCTYPE html>"));
    let lower = html.to_ascii_lowercase();
    assert!(!lower.contains("http://") && !lower.contains("https://"), "network reference in report.html");
    assert!(!lower.contains("<script"), "scripts in report.html");
    assert!(!lower.contains("<link"), "external stylesheet in report.html");
    assert_eq!(html.matches("data:image/png;base64,").count(), FIGURES.len());
    for (stem, _) in FIGURES {
        assert!(html.contains(&format!("id=\"{stem}\"")), "{stem} not embedded");
    }
    for needle in
        ["73.72", "Peak forces", "Method", "Sambhav", "OpenSim", "tracking RMS", "doi:10.3389/frobt.2022.768841"]
    {
        assert!(html.contains(needle), "report.html lacks {needle:?}");
    }
    for (stem, _) in FIGURES {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png signature");
        assert!(png.len() > 30_000, "{stem}.png suspiciously small: {} bytes", png.len());
        // IHDR: width and height of 1600 x 1000
        assert_eq!(u32::from_be_bytes([png[16], png[17], png[18], png[19]]), 1600);
        assert_eq!(u32::from_be_bytes([png[20], png[21], png[22], png[23]]), 1000);
        let svg = read(&dir.join(format!("{stem}.svg")));
        assert!(svg.starts_with("<svg"), "{stem}.svg");
        assert!(svg.contains("</svg>") && svg.len() > 10_000, "{stem}.svg");
    }
}

#[test]
fn errors_name_the_problem() {
    let dir = common::out_dir("errors");
    let empty = StudyResults::default();
    assert!(matches!(write_study(&empty, &dir), Err(ReportError::Empty)));
    let mut bad = common::synthetic_study();
    bad.conditions[3].columns[2].0 = "elbow".into();
    let e = write_study(&bad, &dir).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("expected 'r_elbow_flex', found 'elbow'"), "{msg}");
    let mut short = common::synthetic_study();
    short.conditions[0].columns[5].1.pop();
    let msg = write_study(&short, &dir).unwrap_err().to_string();
    assert!(msg.contains("expected 121 samples"), "{msg}");
}
