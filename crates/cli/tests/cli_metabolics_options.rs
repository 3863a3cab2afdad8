//! Every Umberger 2010 option is a setting of `exoloop analyze` (`--metabolics-option`).

use std::process::Command;

fn exoloop(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_exoloop")).args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn metabolics_options_change_the_rates_and_bad_ones_are_named() {
    let d = std::env::temp_dir().join(format!("exoloop-metab-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let states = d.join("states.csv");
    let exc = d.join("exc.csv");
    std::fs::write(&exc, "time,BIClong,BICshort,BRA\n0,0.5,0.5,0.5\n").unwrap();
    let (ok, err) = exoloop(&[
        "forward",
        "--lock",
        "r_shoulder_elev",
        "--excitations",
        exc.to_str().unwrap(),
        "--duration",
        "0.1",
        "--out",
        states.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let total = |opts: &[&str]| -> Vec<f64> {
        let out = d.join("an.csv");
        let mut args =
            vec!["analyze", "--lock", "r_shoulder_elev", "--states", states.to_str().unwrap(), "--metabolics"];
        args.extend_from_slice(opts);
        args.extend_from_slice(&["--out", out.to_str().unwrap()]);
        let (ok, err) = exoloop(&args);
        assert!(ok, "{err}");
        let t = exo_osim::read_table(&out).unwrap();
        let c = t.column("metabolic_rate_total").unwrap();
        t.rows.iter().map(|r| r[c]).collect()
    };
    let base = total(&[]);
    let no_basal = total(&["--metabolics-option", "basal_rate_on=false"]);
    let basal = 1.2 * 3.398887;
    for (a, b) in base.iter().zip(&no_basal) {
        assert!((a - b - basal).abs() < 1e-9, "{a} - {b} != basal {basal}");
    }
    let fast =
        total(&["--metabolics-option", "all.ratio_slow_twitch_fibers=0.2", "--metabolics-option", "BRA.density=1000"]);
    assert!(fast.iter().zip(&base).any(|(a, b)| (a - b).abs() > 1e-6));
    for (bad, needle) in
        [("aerobic=2", "aerobic"), ("basal_rate_on=maybe", "true or false"), ("BRAX.density=1", "BRAX")]
    {
        let (ok, err) = exoloop(&[
            "analyze",
            "--states",
            states.to_str().unwrap(),
            "--metabolics",
            "--metabolics-option",
            bad,
            "--out",
            d.join("x.csv").to_str().unwrap(),
        ]);
        assert!(!ok && err.contains(needle), "{bad}: {err}");
        assert!(!d.join("x.csv").exists());
    }
}
