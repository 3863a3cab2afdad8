//! `[reference] kind = "bci"`: the loop driven by EEG (MI128.gdf through the online detector).
//! The reference is the intention generator's, the arm follows it, the EEG columns are recorded,
//! and a bad BCI key is an error naming it.

use exo_sim::Scenario;
use std::path::Path;

fn scenario(shared: &Path, extra: &str) -> String {
    format!(
        r#"
name = "bci_test"
[reference]
kind = "bci"
file = "{}"
train_trials = 20
targets = {{ "0x0306" = 0.35, "0x030C" = 1.4 }}
initial_rad = 0.35
[loop]
duration_s = 14.0
{extra}
"#,
        shared.join("data/eeg/MI128.gdf").display()
    )
}

#[test]
fn the_arm_follows_the_decoded_intention() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let s = Scenario::from_toml(&scenario(&shared, ""), "bci_test.toml").unwrap();
    let mut lp = s.build(Path::new("."), None, "bci_test.toml").unwrap();
    let r = lp.run().unwrap();
    let col = |name: &str| r.column(name).unwrap_or_else(|| panic!("no column {name}")).to_vec();
    let (t, q_ref, q) = (col("time"), col("q_ref"), col("r_elbow_flex"));
    let (class, n, cue, erd) = (col("bci_class"), col("bci_detections"), col("bci_cue"), col("bci_erd_pct"));
    // the generator alone, sampled at the same times, gives the same reference
    let spec = match &s.reference[0].motion {
        exo_sim::scenario::Motion::Bci(b) => b.clone(),
        _ => unreachable!(),
    };
    let mut g = spec.build(Path::new(".")).unwrap();
    for (k, tk) in t.iter().enumerate() {
        assert_eq!(g.sample(*tk).q, q_ref[k], "q_ref at {tk}");
    }
    // MI128, first 14 s: the detector fires at 6.87 s ("up", before any cue) and 12.87 s ("down")
    let first = t.iter().position(|&x| x >= 6.8671875).unwrap();
    assert_eq!(n[first - 1], 0.0);
    assert_eq!(n[first], 1.0);
    assert_eq!(class[first], 780.0);
    assert!(erd[first] <= -30.0);
    let up_done = t.iter().position(|&x| x >= 6.8671875 + 1.0).unwrap();
    assert_eq!(q_ref[up_done], 1.4);
    let second = t.iter().position(|&x| x >= 12.8671875).unwrap();
    assert_eq!((n[second], class[second]), (2.0, 774.0));
    // the first cue (0x0306 "down") is shown from 11.4921875 s for 4.5 s
    let c0 = t.iter().position(|&x| x >= 11.4921875).unwrap();
    assert_eq!((cue[c0 - 1], cue[c0]), (0.0, 774.0));
    // the arm tracks the decoded reference
    let max_err = q.iter().zip(&q_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(max_err < 5e-3, "max tracking error {max_err} rad");
    assert!(r.summary.tracking_rms_rad() < 1e-3);
}

#[test]
fn bad_bci_keys_are_errors_naming_the_key() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let bad = scenario(&shared, "").replace("train_trials = 20", "train_trials = 20\nband_hz = [8.0, 70.0]");
    let s = Scenario::from_toml(&bad, "bad.toml").unwrap();
    let e = s.build(Path::new("."), None, "bad.toml").err().expect("an error").to_string();
    assert!(e.contains("reference.band_hz"), "{e}");
    let bad = scenario(&shared, "").replace("targets = {", "target = {");
    let e = Scenario::from_toml(&bad, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("target"), "{e}");
    let bad = scenario(&shared, "").replace("\"0x030C\" = 1.4", "\"0x030D\" = 1.4");
    let e = Scenario::from_toml(&bad, "bad.toml").err().map(|e| e.to_string()).unwrap_or_else(|| {
        Scenario::from_toml(&bad, "bad.toml").unwrap().validate("bad.toml").unwrap_err().to_string()
    });
    assert!(e.contains("reference.targets"), "{e}");
    let bad = scenario(&shared, "").replace("MI128.gdf", "MISSING.gdf");
    let s = Scenario::from_toml(&bad, "bad.toml").unwrap();
    let e = s.build(Path::new("."), None, "bad.toml").err().expect("an error").to_string();
    assert!(e.contains("reference.file") && e.contains("MISSING.gdf"), "{e}");
}
