//! `exoloop eeg` and `exoloop bci` through the built binary on MI128.gdf: the spec's facts and
//! file formats (bci.md §11), the online detector's cut by --stop-s, and bad input (non-zero exit,
//! a message naming the file or flag, no output file).

use std::path::{Path, PathBuf};
use std::process::Command;

const EXO: &str = env!("CARGO_BIN_EXE_exoloop");

fn mi128() -> Option<PathBuf> {
    Some(exo_osim::shared_or_skip(module_path!())?.join("data/eeg/MI128.gdf"))
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("exoloop-cli-bci-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(EXO).args(args).output().expect("exoloop runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "exoloop panicked: {stderr}");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).to_string(), stderr)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn info_json_gives_the_spec_facts() {
    let Some(g) = mi128() else { return };
    let (ok, out, err) = run(&["eeg", "info", s(&g), "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["format"], "GDF 2.10");
    assert_eq!(v["duration_s"], 388.0703125);
    let ch = v["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 6);
    assert_eq!(ch[0]["label"], "eeg:C3");
    assert_eq!(ch[0]["unit"], "");
    assert_eq!(ch[0]["rate_hz"], 128.0);
    assert_eq!(ch[0]["digital_min"], -128.0);
    assert_eq!(ch[0]["physical_max"].as_f64().unwrap() - ch[0]["physical_min"].as_f64().unwrap(), 298.19942336659347);
    let ev = v["events"].as_array().unwrap();
    assert_eq!(ev.len(), 280);
    assert_eq!(ev[0]["onset_s"], 9.9921875);
    assert_eq!(ev[3]["code"], 774);
    assert_eq!(ev[3]["duration_s"], 4.5);
    let (ok, text, _) = run(&["eeg", "info", s(&g)]);
    assert!(ok && text.contains("6 channels") && text.contains("280 events"));
}

#[test]
fn export_writes_every_sample_and_the_events() {
    let Some(g) = mi128() else { return };
    let d = dir("export");
    let (x, e) = (d.join("x.csv"), d.join("e.csv"));
    let (ok, _, err) = run(&["eeg", "export", s(&g), "--out", s(&x), "--events", s(&e)]);
    assert!(ok, "{err}");
    let t = exo_osim::read_table(&x).unwrap();
    assert_eq!(t.labels, ["time", "eeg:C3", "eeg:Cz", "eeg:C4", "eog:L", "eog:R", "eog:C"]);
    assert_eq!(t.rows.len(), 49673);
    assert_eq!(t.rows[0][1], -1.4838183576208301);
    assert_eq!(t.rows[49672][0], 388.0625);
    let rec = exo_bci::read_recording(&g).unwrap();
    for (i, r) in t.rows.iter().enumerate().step_by(101) {
        for c in 0..6 {
            assert_eq!(r[c + 1], rec.data[c][i]);
        }
    }
    let ev = std::fs::read_to_string(&e).unwrap();
    let lines: Vec<&str> = ev.lines().collect();
    assert_eq!(lines[0], "onset_s,duration_s,code");
    assert_eq!(lines.len(), 281);
    assert_eq!(lines[4], "11.4921875,4.5,774");
}

#[test]
fn erd_and_evaluate_write_the_spec_files() {
    let Some(g) = mi128() else { return };
    let d = dir("evaluate");
    let erd = d.join("erd.csv");
    let (ok, _, err) = run(&[
        "bci",
        "erd",
        "--eeg",
        s(&g),
        "--classes",
        "0x0306,0x030C",
        "--band",
        "8,13",
        "--baseline",
        "-1.5,-0.5",
        "--out",
        s(&erd),
    ]);
    assert!(ok, "{err}");
    let t = exo_osim::read_table(&erd).unwrap();
    assert_eq!(t.labels[0], "time_s");
    assert_eq!(t.labels[1], "0x0306_eeg:C3");
    assert_eq!(t.labels[6], "0x030C_eeg:C4");
    assert_eq!(t.rows.len(), 768);
    let out = d.join("ev");
    let (ok, _, err) = run(&[
        "bci",
        "evaluate",
        "--eeg",
        s(&g),
        "--classes",
        "774,780",
        "--band",
        "8,13",
        "--order",
        "4",
        "--window",
        "1,4",
        "--csp",
        "3",
        "--folds",
        "5",
        "--out",
        s(&out),
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["accuracy"], 0.95);
    assert!((v["kappa"].as_f64().unwrap() - 0.9).abs() < 1e-12);
    assert_eq!(v["folds"], serde_json::json!([1.0, 1.0, 0.875, 1.0, 0.875]));
    assert_eq!(v["chance_upper_95"], 0.625);
    assert_eq!(v["n_trials"], 40);
    assert_eq!(v["classes"], serde_json::json!([774, 780]));
    assert_eq!(v["confusion"], serde_json::json!([[20, 0], [2, 18]]));
    let tr = exo_osim::read_table(&out.join("trials.csv")).unwrap();
    assert_eq!(tr.labels, ["trial", "cue_s", "code", "fold", "predicted", "decision"]);
    assert_eq!(tr.rows.len(), 40);
    assert_eq!(tr.rows[0][..5], [0.0, 11.4921875, 774.0, 0.0, 774.0]);
    let fe = exo_osim::read_table(&out.join("features.csv")).unwrap();
    assert_eq!(fe.labels, ["trial", "csp1", "csp2", "csp3"]);
    assert_eq!(fe.rows.len(), 40);
}

#[test]
fn online_rows_before_the_stop_are_those_of_the_full_run() {
    let Some(g) = mi128() else { return };
    let d = dir("online");
    let (full, cut) = (d.join("full.csv"), d.join("cut.csv"));
    let base = [
        "bci",
        "online",
        "--eeg",
        s(&g),
        "--classes",
        "774,780",
        "--band",
        "8,30",
        "--order",
        "4",
        "--window",
        "0.5,2.5",
        "--csp",
        "3",
    ];
    let (ok, _, err) = run(&[&base[..], &["--out", s(&full)]].concat());
    assert!(ok, "{err}");
    let (ok, _, err) = run(&[&base[..], &["--stop-s", "200", "--out", s(&cut)]].concat());
    assert!(ok, "{err}");
    let f = std::fs::read_to_string(&full).unwrap();
    let c = std::fs::read_to_string(&cut).unwrap();
    let fl: Vec<&str> = f.lines().collect();
    let cl: Vec<&str> = c.lines().collect();
    assert_eq!(fl[0], "detected_s,class,decision,erd_pct");
    assert_eq!(fl.len(), 53);
    assert_eq!(cl.len(), 30);
    assert_eq!(cl[..], fl[..30]);
    // a model trained until 150 s, streamed to 170 s
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    let (ok, _, err) = run(&[&base[..], &["--train-until", "150", "--out", s(&a)]].concat());
    assert!(ok, "{err}");
    let (ok, _, err) = run(&[&base[..], &["--train-until", "150", "--stop-s", "170", "--out", s(&b)]].concat());
    assert!(ok, "{err}");
    let a = std::fs::read_to_string(&a).unwrap();
    let b = std::fs::read_to_string(&b).unwrap();
    let n = b.lines().count();
    assert!(n > 5);
    assert_eq!(b.lines().collect::<Vec<_>>()[..], a.lines().collect::<Vec<_>>()[..n]);
}

#[test]
fn bad_input_fails_naming_the_flag_or_file_and_writes_nothing() {
    let Some(g) = mi128() else { return };
    let d = dir("errors");
    let out = d.join("o.csv");
    let ev = d.join("ev");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["eeg".into(), "info".into(), s(&d.join("missing.gdf")).into()], "missing.gdf"),
        (
            vec![
                "bci",
                "erd",
                "--eeg",
                s(&g),
                "--classes",
                "774,780",
                "--band",
                "8,70",
                "--baseline",
                "-1.5,-0.5",
                "--out",
                s(&out),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "--band",
        ),
        (
            vec![
                "bci",
                "erd",
                "--eeg",
                s(&g),
                "--classes",
                "774,999",
                "--band",
                "8,13",
                "--baseline",
                "-1.5,-0.5",
                "--out",
                s(&out),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "--classes",
        ),
        (
            vec![
                "bci",
                "erd",
                "--eeg",
                s(&g),
                "--classes",
                "774,x",
                "--band",
                "8,13",
                "--baseline",
                "-1.5,-0.5",
                "--out",
                s(&out),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "--classes",
        ),
        (
            vec![
                "bci",
                "evaluate",
                "--eeg",
                s(&g),
                "--classes",
                "774,780",
                "--band",
                "8,30",
                "--window",
                "0.5,2.5",
                "--csp",
                "4",
                "--folds",
                "5",
                "--out",
                s(&ev),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "--csp",
        ),
        (
            vec![
                "bci",
                "evaluate",
                "--eeg",
                s(&g),
                "--classes",
                "774,780",
                "--band",
                "8,30",
                "--window",
                "0.5,2.5",
                "--csp",
                "3",
                "--folds",
                "1",
                "--out",
                s(&ev),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "--folds",
        ),
        (
            vec![
                "bci",
                "evaluate",
                "--eeg",
                s(&g),
                "--classes",
                "774,780",
                "--band",
                "8,30",
                "--window",
                "0.5,2.5",
                "--csp",
                "3",
                "--folds",
                "5",
                "--channels",
                "eeg:C3,eeg:C5",
                "--out",
                s(&ev),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "eeg:C5",
        ),
        (
            vec![
                "bci",
                "online",
                "--eeg",
                s(&g),
                "--classes",
                "774,780",
                "--band",
                "8,30",
                "--window",
                "0.5,2.5",
                "--csp",
                "3",
                "--train-until",
                "20",
                "--out",
                s(&out),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "training",
        ),
        (
            vec![
                "bci",
                "online",
                "--eeg",
                s(&g),
                "--classes",
                "774,780",
                "--band",
                "8,30",
                "--window",
                "0.5,2.5",
                "--csp",
                "3",
                "--hop",
                "0.001",
                "--out",
                s(&out),
            ]
            .into_iter()
            .map(String::from)
            .collect(),
            "--hop",
        ),
        (vec!["eeg".into(), "export".into(), s(&g).into(), "--out".into(), s(&d).into()], "--out"),
    ];
    for (args, needle) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, err) = run(&a);
        assert!(!ok, "{a:?} succeeded");
        assert!(err.contains(needle), "{a:?}: message does not name `{needle}`: {err}");
        if err.starts_with("exoloop: error:") {
            assert_eq!(err.trim().lines().count(), 1, "one line on stderr: {err}");
        }
        assert!(!out.exists(), "{a:?} left {}", out.display());
        assert!(!ev.exists(), "{a:?} left {}", ev.display());
    }
    // a GDF cut inside its data records
    let bytes = std::fs::read(&g).unwrap();
    let bad = d.join("cut.gdf");
    std::fs::write(&bad, &bytes[..100_000]).unwrap();
    let (ok, _, err) = run(&["eeg", "export", s(&bad), "--out", s(&out)]);
    assert!(!ok && err.contains("cut.gdf") && err.contains("data records"), "{err}");
    assert!(!out.exists());
}

#[test]
fn bci_report_runs_the_scenario_with_the_suit_on_and_off() {
    let Some(g) = mi128() else { return };
    let d = dir("report");
    let scenario =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/bci_mi128.toml"))
            .unwrap()
            .replace("../../shared/data/eeg/MI128.gdf", s(&g));
    let sc = d.join("bci.toml");
    std::fs::write(&sc, scenario).unwrap();
    let out = d.join("out");
    let (ok, md, err) = run(&["bci", "report", "--scenario", s(&sc), "--out", s(&out), "--duration", "15"]);
    assert!(ok, "{err}");
    assert!(md.contains("accuracy 87.5 %"), "{md}");
    for f in [
        "bci_erd_maps.png",
        "bci_erd_maps.svg",
        "bci_decoder.png",
        "bci_loop.png",
        "bci_summary.json",
        "bci_summary.md",
        "bci_mi128_assisted.csv",
        "bci_mi128_unassisted.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bci_summary.json")).unwrap()).unwrap();
    assert_eq!(v["accuracy"], 0.875);
    assert_eq!(v["chance_upper_95"], 0.625);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs[0]["tracking_rms_rad"].as_f64().unwrap() < 2e-3);
    let t = exo_osim::read_table(&out.join("bci_mi128_assisted.csv")).unwrap();
    for c in ["q_ref", "r_elbow_flex", "bci_erd_pct", "bci_class", "bci_decision", "bci_detections", "bci_cue"] {
        assert!(t.column(c).is_some(), "no column {c}");
    }
    // not a BCI scenario
    let plain = d.join("plain.toml");
    std::fs::write(&plain, "name = \"x\"\n").unwrap();
    let (ok, _, err) = run(&["bci", "report", "--scenario", s(&plain), "--out", s(&d.join("o2"))]);
    assert!(!ok && err.contains("kind = \"bci\""), "{err}");
    assert!(!d.join("o2").exists());
}
