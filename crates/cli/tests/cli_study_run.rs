//! `exoloop study` and `exoloop run` end to end: the embedded paper study, a second study file
//! with its own tables and figures, `--print-resolved` (and that running its output gives
//! byte-identical files), a model read from a file, and the errors of the commands.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn exoloop(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_exoloop")).args(args).output().unwrap()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("exoloop-cli-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn ok(out: &Output) {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_second_study_file_gets_its_own_tables_and_figures() {
    let d = dir("load_distance");
    let study = examples().join("load_distance_study.toml");
    let out = exoloop(&["study", study.to_str().unwrap(), "--out", d.to_str().unwrap(), "--jobs", "2"]);
    ok(&out);
    for f in [
        "summary.csv",
        "peaks.csv",
        "summary.md",
        "report.html",
        "tracking.png",
        "moment_metabolics.svg",
        "activation_rms.png",
        "35cm_assisted.csv",
        "45cm_unassisted.sto",
    ] {
        assert!(d.join(f).is_file(), "missing {f}");
    }
    let summary = std::fs::read_to_string(d.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().next(), Some("load_distance_m,measure,unassisted_rms,assisted_rms,reduction_percent"));
    assert_eq!(summary.lines().count(), 1 + 3 * 4);
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    assert!(html.contains("Where the hand load sits") && html.contains("0.45 m"));
    // the 0.35 m conditions are the paper's fast 5 kg ones: the same reduction as in the paper study
    let line = summary.lines().find(|l| l.starts_with("0.35,flexor_activation")).unwrap();
    let paper = exo_sim::study::run_study(&exo_sim::study::Study::paper().unwrap(), 0, |_| {}).unwrap();
    let row = paper
        .summary()
        .into_iter()
        .find(|r| {
            r.measure == "flexor_activation"
                && exo_sim::study::level_text(&r.group[1].1) == "5"
                && exo_sim::study::level_text(&r.group[0].1) == "fast"
        })
        .unwrap();
    assert_eq!(line.split(',').nth(4).unwrap().parse::<f64>().unwrap(), row.reduction_percent);
}

#[test]
fn print_resolved_runs_to_the_same_bytes() {
    let d = dir("resolved");
    let scenario = examples().join("half_gravity_compensation_slow.toml");
    let out = exoloop(&["run", scenario.to_str().unwrap(), "--print-resolved"]);
    ok(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("kind = \"scaled_gravity_compensation\"") && text.contains("[[group]]"), "{text}");
    let resolved = d.join("resolved.toml");
    std::fs::write(&resolved, &text).unwrap();
    let (a, b) = (d.join("a"), d.join("b"));
    ok(&exoloop(&["run", scenario.to_str().unwrap(), "--out", a.to_str().unwrap()]));
    ok(&exoloop(&["run", resolved.to_str().unwrap(), "--out", b.to_str().unwrap()]));
    for ext in ["csv", "sto"] {
        let f = format!("slow_2kg_half_gc.{ext}");
        assert_eq!(std::fs::read(a.join(&f)).unwrap(), std::fs::read(b.join(&f)).unwrap(), "{f} differs");
    }
    assert!(!d.join("results").exists());
}

#[test]
fn runs_a_model_read_from_a_file() {
    let Some(_) = exo_osim::shared_or_skip(module_path!()) else { return };
    let d = dir("file_model");
    let scenario = examples().join("arm26_3x_file.toml");
    ok(&exoloop(&["run", scenario.to_str().unwrap(), "--out", d.to_str().unwrap()]));
    let csv = std::fs::read_to_string(d.join("arm26_3x_file.csv")).unwrap();
    let head = csv.lines().next().unwrap();
    assert!(head.contains(",flexor_activation,") && head.contains(",extensor_activation,"), "{head}");
}

#[test]
fn study_and_run_errors_name_the_input() {
    let d = dir("errors");
    let bad = d.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[[condition]]\nname = \"a\"\nset = { \"loop.kpp\" = 3 }\n").unwrap();
    let out = exoloop(&["study", bad.to_str().unwrap(), "--out", d.join("o").to_str().unwrap()]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("bad.toml") && e.contains("condition `a`") && e.contains("kpp"), "{e}");
    assert!(!d.join("o").exists());
    std::fs::write(&bad, "name = \"x\"\n[[condition]]\nname = \"a\"\nfactors = { speed = \"fast\" }\n").unwrap();
    let e = String::from_utf8_lossy(&exoloop(&["study", bad.to_str().unwrap()]).stderr).to_string();
    assert!(e.contains("factor `speed` is not declared"), "{e}");
    let out = exoloop(&["study", "--control-step", "-1", "--out", d.join("o").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--control-step"));
    std::fs::write(&bad, "[reference]\ncoordinate = \"knee\"\n").unwrap();
    let out = exoloop(&["run", bad.to_str().unwrap(), "--out", d.join("o").to_str().unwrap()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("reference.coordinate") && e.contains("knee"), "{e}");
    assert!(!d.join("o").exists());
}
