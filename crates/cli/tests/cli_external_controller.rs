//! An external controller (a Python process speaking JSON lines) reproduces the built-in gravity
//! compensation bit for bit; a crashing, silent or nonsense-speaking controller stops the run with
//! a clear error and no output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn exoloop(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_exoloop")).args(args).output().unwrap()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("exoloop-cli-ext-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn python() -> Option<&'static str> {
    let ok = Command::new("python3").arg("-c").arg("import json, math").output().is_ok_and(|o| o.status.success());
    if ok {
        Some("python3")
    } else {
        exo_osim::skip_or_fail(module_path!(), "no python3 on PATH");
        None
    }
}

#[test]
fn python_gravity_compensation_equals_the_built_in_one_bitwise() {
    let Some(_) = python() else { return };
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let d = dir("bitwise");
    let ext = examples.join("external_controller.toml");
    let out = exoloop(&["run", ext.to_str().unwrap(), "--out", d.join("ext").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // the same scenario with the built-in controller
    let text = std::fs::read_to_string(&ext).unwrap();
    let builtin = text
        .replace("kind = \"external\"", "kind = \"gravity_compensation\"")
        .replace("command = [\"python3\", \"external_gravity_compensation.py\", \"--load-kg\", \"5\"]\n", "")
        .replace("timeout_s = 10.0\n", "");
    let b = d.join("builtin.toml");
    std::fs::write(&b, builtin).unwrap();
    let out = exoloop(&["run", b.to_str().unwrap(), "--out", d.join("builtin").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let name = "external_gc_fast_5kg.csv";
    let (x, y) =
        (std::fs::read(d.join("ext").join(name)).unwrap(), std::fs::read(d.join("builtin").join(name)).unwrap());
    assert!(x.len() > 10_000);
    assert_eq!(x, y, "the external controller's run differs from the built-in one");
}

#[test]
fn a_failing_controller_stops_the_run_clearly() {
    let Some(py) = python() else { return };
    let d = dir("fail");
    let cases = [
        ("crash.py", "import sys\nsys.stdin.readline()\nsys.exit(3)\n", "exited without answering"),
        (
            "nonsense.py",
            "import sys\nfor l in sys.stdin:\n    print('hello', flush=True)\n",
            "expected one JSON object",
        ),
        ("nomoment.py", "import sys\nfor l in sys.stdin:\n    print('{\"torque\": 1}', flush=True)\n", "moment_n_m"),
        ("silent.py", "import sys, time\nsys.stdin.readline()\ntime.sleep(30)\n", "did not answer within 2 s"),
    ];
    for (file, code, expected) in cases {
        // a generous timeout for the others: the machine may be busy starting Python
        let timeout = if file == "silent.py" { 2.0 } else { 20.0 };
        std::fs::write(d.join(file), code).unwrap();
        let scenario = format!(
            "name = \"x\"\n[reference]\nduration_s = 0.2\n[controller]\nkind = \"external\"\ncommand = [\"{py}\", \"{file}\"]\ntimeout_s = {timeout:?}\n"
        );
        let s = d.join("s.toml");
        std::fs::write(&s, scenario).unwrap();
        let out_dir = d.join("out");
        let start = std::time::Instant::now();
        let out = exoloop(&["run", s.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
        let e = String::from_utf8_lossy(&out.stderr);
        eprintln!("{file}: {e}");
        assert!(!out.status.success(), "{file}");
        assert!(e.contains(expected) && e.contains("t = "), "{file}: {e}");
        assert!(!out_dir.exists(), "{file}: an output folder was created");
        assert!(start.elapsed().as_secs_f64() < 30.0, "{file} took too long");
    }
    let s = d.join("s.toml");
    std::fs::write(&s, "[controller]\nkind = \"external\"\ncommand = []\n").unwrap();
    let e = String::from_utf8_lossy(&exoloop(&["run", s.to_str().unwrap()]).stderr).to_string();
    assert!(e.contains("controller.command"), "{e}");
}
