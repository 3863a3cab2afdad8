//! Bad input to the issue-2 commands (model, geometry, forward): a clear error naming the file,
//! element or column, a non-zero exit, and no output file.

use std::path::{Path, PathBuf};
use std::process::Command;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("exoloop-cli-errors-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs exoloop; returns (success, stderr).
fn run(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_exoloop")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn write(p: &Path, text: &str) -> String {
    std::fs::write(p, text).unwrap();
    p.display().to_string()
}

/// Asserts failure, that stderr names every `needles`, and that `out` was not written.
fn fails(args: &[&str], needles: &[&str], out: &Path) {
    let (ok, err) = run(args);
    eprintln!("{}", err.trim());
    assert!(!ok, "{args:?} should fail");
    for n in needles {
        assert!(err.contains(n), "stderr of {args:?} should name `{n}`: {err}");
    }
    assert!(!out.exists(), "{} must not be written", out.display());
    let tmp = out.with_extension("csv.tmp");
    assert!(!tmp.exists(), "no temporary file may be left");
}

/// A minimal valid 4.x model (one pendulum body, one muscle) with `body` replaced as given.
fn pendulum(mass: &str, muscle_body: &str, f_iso: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="pendulum">
    <gravity>0 -9.8066 0</gravity>
    <Ground name="ground"/>
    <BodySet><objects>
      <Body name="link"><mass>{mass}</mass><mass_center>0 -0.2 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet><objects>
      <PinJoint name="hinge">
        <socket_parent_frame>ground_offset</socket_parent_frame>
        <socket_child_frame>link_offset</socket_child_frame>
        <coordinates><Coordinate name="angle"><default_value>0</default_value></Coordinate></coordinates>
        <frames>
          <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
          <PhysicalOffsetFrame name="link_offset"><socket_parent>/bodyset/link</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
        </frames>
      </PinJoint>
    </objects></JointSet>
    <ForceSet><objects>
      <Thelen2003Muscle name="flexor">
        <GeometryPath name="path"><PathPointSet><objects>
          <PathPoint name="p1"><socket_parent_frame>/ground</socket_parent_frame><location>0.05 0 0</location></PathPoint>
          <PathPoint name="p2"><socket_parent_frame>/bodyset/{muscle_body}</socket_parent_frame><location>0.02 -0.3 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath>
        <max_isometric_force>{f_iso}</max_isometric_force>
        <optimal_fiber_length>0.1</optimal_fiber_length>
        <tendon_slack_length>0.2</tendon_slack_length>
      </Thelen2003Muscle>
    </objects></ForceSet>
  </Model>
</OpenSimDocument>
"#
    )
}

#[test]
fn the_pendulum_fixture_itself_is_valid() {
    let d = dir("valid");
    let m = write(&d.join("pendulum.osim"), &pendulum("1.0", "link", "500"));
    let out = d.join("o.csv");
    let (ok, err) = run(&["forward", "--model", &m, "--duration", "0.1", "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.exists());
}

#[test]
fn model_file_errors() {
    let d = dir("model");
    let out = d.join("o.csv");
    let o = out.to_str().unwrap();
    // missing file
    fails(
        &["forward", "--model", "/nonexistent/arm.osim", "--duration", "1", "--out", o],
        &["/nonexistent/arm.osim"],
        &out,
    );
    // malformed XML: names the file and the line
    let bad = write(
        &d.join("bad.osim"),
        "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n<Model name=\"x\">\n<BodySet>\n</Model>\n",
    );
    fails(&["forward", "--model", &bad, "--duration", "1", "--out", o], &["bad.osim", "5"], &out);
    // NaN mass: names the element
    let nan = write(&d.join("nan.osim"), &pendulum("NaN", "link", "500"));
    fails(&["forward", "--model", &nan, "--duration", "1", "--out", o], &["nan.osim", "mass"], &out);
    // negative max isometric force
    let neg = write(&d.join("neg.osim"), &pendulum("1.0", "link", "-500"));
    fails(&["forward", "--model", &neg, "--duration", "1", "--out", o], &["neg.osim", "max_isometric_force"], &out);
    // unknown body in a path point socket
    let unk = write(&d.join("unknown.osim"), &pendulum("1.0", "forearm", "500"));
    fails(&["forward", "--model", &unk, "--duration", "1", "--out", o], &["unknown.osim", "forearm"], &out);
    // geometry and model commands fail the same way
    fails(&["geometry", "--model", &nan, "--poses", "/dev/null", "--out", o], &["nan.osim"], &out);
    let (ok, _) = run(&["model", "--model", &unk]);
    assert!(!ok);
}

#[test]
fn forward_argument_and_table_errors() {
    let d = dir("forward");
    let out = d.join("o.csv");
    let o = out.to_str().unwrap();
    // duration <= 0
    fails(&["forward", "--duration", "0", "--out", o], &["--duration"], &out);
    fails(&["forward", "--duration", "-1", "--out", o], &["--duration"], &out);
    // unknown muscle column
    let e = write(&d.join("e1.csv"), "time,TRIlong,NOTAMUSCLE\n0,0.1,0.2\n");
    fails(&["forward", "--excitations", &e, "--duration", "0.1", "--out", o], &["e1.csv", "NOTAMUSCLE"], &out);
    // non-numeric cell: names the file, line and column
    let e = write(&d.join("e2.csv"), "time,TRIlong\n0,0.1\n0.5,high\n");
    fails(&["forward", "--excitations", &e, "--duration", "0.1", "--out", o], &["e2.csv", "3"], &out);
    // missing time column
    let e = write(&d.join("e3.csv"), "TRIlong,BRA\n0.1,0.2\n");
    fails(&["forward", "--excitations", &e, "--duration", "0.1", "--out", o], &["e3.csv", "time"], &out);
    // a short row
    let e = write(&d.join("e4.csv"), "time,TRIlong,BRA\n0,0.1\n");
    fails(&["forward", "--excitations", &e, "--duration", "0.1", "--out", o], &["e4.csv"], &out);
    // unknown coordinate / body
    fails(&["forward", "--lock", "r_wrist", "--duration", "0.1", "--out", o], &["r_wrist"], &out);
    fails(&["forward", "--init", "r_elbow_flex=abc", "--duration", "0.1", "--out", o], &["abc"], &out);
    fails(&["forward", "--point-mass", "hand:2:0,-0.35,0", "--duration", "0.1", "--out", o], &["hand"], &out);
    fails(
        &["forward", "--point-mass", "r_ulna_radius_hand:-2:0,-0.35,0", "--duration", "0.1", "--out", o],
        &["mass"],
        &out,
    );
    // geometry: a pose column naming no coordinate
    let p = write(&d.join("poses.csv"), "r_elbow_flex,r_knee\n0,0\n");
    fails(&["geometry", "--poses", &p, "--out", o], &["poses.csv", "r_knee"], &out);
}

#[test]
fn forward_writes_states_sto_and_stats() {
    let d = dir("sto");
    let sto = d.join("states.sto");
    let stats = d.join("stats.json");
    let (ok, err) = run(&[
        "forward",
        "--lock",
        "r_shoulder_elev",
        "--duration",
        "0.05",
        "--out",
        sto.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let t = exo_osim::read_table(&sto).unwrap();
    assert_eq!(t.labels[1], "/jointset/r_shoulder/r_shoulder_elev/value");
    assert!(t.labels.iter().any(|l| l == "/forceset/BRA/fiber_length"));
    assert_eq!(t.rows.len(), 6);
    let s = std::fs::read_to_string(&stats).unwrap();
    for k in ["wall_s", "steps_taken", "steps_attempted", "rhs_evaluations"] {
        assert!(s.contains(k), "{s}");
    }
}
