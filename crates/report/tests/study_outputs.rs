//! write_study on SYNTHETIC test data (tests/common) laid out by the paper study's spec: every
//! file exists, headers are exact, the summary math matches hand values, the .sto header parses,
//! the HTML is self-contained, the figures are real PNG/SVG files; a run is written by the same
//! writer as a study's condition.

mod common;

use std::path::Path;

use exo_report::{ReportError, write_run, write_study};
use exo_sim::scenario::OutputFormat;
use exo_sim::study::{StudyResults, level_text};

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn figure_stems(s: &StudyResults) -> Vec<String> {
    s.spec.figures.iter().map(|f| f.file.clone()).collect()
}

#[test]
fn writes_every_file_with_exact_headers() {
    let study = common::synthetic_study();
    let dir = common::out_dir("full");
    let written = write_study(&study, &dir).expect("write_study");
    let figures = figure_stems(&study);
    assert_eq!(figures.len(), 6);
    // 12 x (csv, sto) + summary.csv + peaks.csv + summary.md + 6 x (png, svg) + report.html
    assert_eq!(written.len(), 24 + 3 + 2 * figures.len() + 1);
    for p in &written {
        assert!(p.is_file(), "missing {}", p.display());
        assert!(std::fs::metadata(p).unwrap().len() > 0, "empty {}", p.display());
    }
    for c in &study.spec.conditions {
        for ext in ["csv", "sto"] {
            assert!(dir.join(format!("{}.{ext}", c.name)).is_file());
        }
    }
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
    let expected: Vec<String> = common::columns().into_iter().map(|c| c.name).collect();
    let csv = read(&dir.join("fast_2kg_assisted.csv"));
    assert_eq!(csv.lines().next(), Some(expected.join(",").as_str()));
    assert_eq!(csv.lines().count(), 1 + 121);
    let md = read(&dir.join("summary.md"));
    for needle in [
        "| Flexor activation | fast |",
        "Peak values",
        "tracking RMS (mrad)",
        "infeasible",
        "73.72",
        "metabolic_rate_no_basal (W)",
        "Known causes",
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
        let (u, a): (f64, f64) = (f[3].parse().unwrap(), f[4].parse().unwrap());
        let red: f64 = f[5].parse().unwrap();
        // independent RMS: sqrt(sum x^2 / n) by a plain loop over the named run
        let col = |assist: &str| -> f64 {
            let run = study
                .runs
                .iter()
                .find(|r| {
                    r.level("speed").map(level_text).as_deref() == Some(f[0])
                        && r.level("load_kg").map(level_text).as_deref() == Some(f[1])
                        && r.level("assistance").map(level_text).as_deref() == Some(assist)
                })
                .unwrap();
            let x = run.result.column(f[2]).unwrap();
            let mut s = 0.0;
            for v in x {
                s += v * v;
            }
            (s / x.len() as f64).sqrt()
        };
        assert!((u - col("unassisted")).abs() <= 1e-12 * u.abs().max(1.0), "{line}");
        assert!((a - col("assisted")).abs() <= 1e-12 * a.abs().max(1.0), "{line}");
        assert!((red - 100.0 * (u - a) / u).abs() < 1e-9, "{line}");
        let _paper: f64 = f[6].parse().expect("paper value present for study loads");
        checked += 1;
    }
    assert_eq!(checked, 24);
    assert!(text.contains("\nfast,0,flexor_activation,") && text.lines().nth(1).unwrap().ends_with(",73.72"));
    assert!(text.lines().last().unwrap().ends_with(",75.89"));
}

#[test]
fn sto_header_parses_and_round_trips() {
    let study = common::synthetic_study();
    let dir = common::out_dir("sto");
    write_study(&study, &dir).expect("write_study");
    let c = &study.runs.iter().find(|r| r.spec.name == "slow_5kg_assisted").unwrap().result;
    let path = dir.join("slow_5kg_assisted.sto");
    let text = read(&path);
    let head: Vec<&str> = text.lines().take(6).collect();
    assert_eq!(head[0], "slow_5kg_assisted");
    assert_eq!(head[1], "version=1");
    assert_eq!(head[2].trim(), format!("nRows={}", c.n_samples()));
    assert_eq!(head[3], format!("nColumns={}", c.columns().len()));
    assert_eq!(head[4], "inDegrees=no");
    assert_eq!(head[5], "endheader");
    let labels: Vec<&str> = text.lines().nth(6).unwrap().split('\t').collect();
    assert_eq!(labels, c.column_names());
    let t = exo_osim::read_table(&path).expect("our .sto parses with exo-osim's reader");
    assert_eq!(t.rows.len(), 241);
    assert!(!t.in_degrees);
    let q = t.column_values("r_elbow_flex").unwrap();
    assert_eq!(q.as_slice(), c.column("r_elbow_flex").unwrap());
    let csv = exo_osim::read_table(&dir.join("slow_5kg_assisted.csv")).unwrap();
    assert_eq!(csv.rows, t.rows);
}

#[test]
fn a_run_is_written_by_the_same_writer() {
    let study = common::synthetic_study();
    let dir = common::out_dir("run");
    let r = &study.runs[3].result;
    let files = write_run(r, &dir, &[OutputFormat::Csv, OutputFormat::Sto, OutputFormat::Json]).unwrap();
    assert_eq!(files.len(), 3);
    let json: serde_json::Value = serde_json::from_str(&read(&dir.join(format!("{}.json", r.name)))).unwrap();
    assert_eq!(json["samples"], 121);
    assert_eq!(json["tracking"][0]["coordinate"], "r_elbow_flex");
    assert!(json["tracking_rms_rad"].as_f64().unwrap() > 0.0);
    let study_dir = common::out_dir("run_vs_study");
    write_study(&study, &study_dir).unwrap();
    assert_eq!(read(&dir.join(format!("{}.csv", r.name))), read(&study_dir.join(format!("{}.csv", r.name))));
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
    let stems = figure_stems(&study);
    assert_eq!(html.matches("data:image/png;base64,").count(), stems.len());
    for stem in &stems {
        assert!(html.contains(&format!("id=\"{stem}\"")), "{stem} not embedded");
    }
    for needle in [
        "73.72",
        "Peak values",
        "Method",
        "Sambhav",
        "OpenSim",
        "tracking RMS",
        "doi:10.3389/frobt.2022.768841",
        "kp 900",
        "0.008333 s",
    ] {
        assert!(html.contains(needle), "report.html lacks {needle:?}");
    }
    for stem in &stems {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png signature");
        assert!(png.len() > 30_000, "{stem}.png suspiciously small: {} bytes", png.len());
        assert_eq!(u32::from_be_bytes([png[16], png[17], png[18], png[19]]), 1600);
        assert_eq!(u32::from_be_bytes([png[20], png[21], png[22], png[23]]), 1000);
        let svg = read(&dir.join(format!("{stem}.svg")));
        assert!(svg.starts_with("<svg"), "{stem}.svg");
        assert!(svg.contains("</svg>") && svg.len() > 10_000, "{stem}.svg");
    }
    // the activation figures draw both muscle rows (flexors from the scenario's group, triceps as the rest)
    let svg = read(&dir.join("fig4_activations_fast.svg"));
    assert!(svg.contains("0 kg load — flexors") && svg.contains("0 kg load — extensors (triceps)"));
}

#[test]
fn errors_name_the_problem() {
    let dir = common::out_dir("errors");
    let mut empty = common::synthetic_study();
    empty.runs.clear();
    assert!(matches!(write_study(&empty, &dir), Err(ReportError::Empty)));
}
