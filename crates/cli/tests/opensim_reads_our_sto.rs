//! The `.sto` that `exoloop forward` writes loads in OpenSim 4.x as a states trajectory.
//! Needs a Python with the `opensim` package ($OPENSIM_PYTHON, or the venv that
//! ../shared/bench/opensim_baseline.sh makes at ~/.cache/opensim-4.6-venv) and ../shared;
//! says SKIPPED loudly without them, and fails under `EXOLOOP_REQUIRE_SHARED=1`.

use std::path::PathBuf;
use std::process::Command;

fn opensim_python() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("OPENSIM_PYTHON").map(PathBuf::from),
        std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/opensim-4.6-venv/bin/python")),
    ];
    candidates.into_iter().flatten().find(|p| {
        p.exists() && Command::new(p).args(["-c", "import opensim"]).output().is_ok_and(|o| o.status.success())
    })
}

#[test]
fn opensim_loads_forward_states_sto() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let Some(py) = opensim_python() else {
        exo_osim::skip_or_fail(module_path!(), "no Python with `opensim` (set OPENSIM_PYTHON; .ci/run installs one)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("exoloop-sto-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sto = dir.join("states.sto");
    let model = shared.join("models/arm26.osim");
    let out = Command::new(env!("CARGO_BIN_EXE_exoloop"))
        .args(["forward", "--model", model.to_str().unwrap(), "--lock", "r_shoulder_elev", "--duration", "0.2"])
        .args(["--out", sto.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let script = format!(
        "import opensim as osim\nosim.Logger.setLevelString('error')\nm = osim.Model(r'{}')\nm.initSystem()\n\
         t = osim.TimeSeriesTable(r'{}')\ntraj = osim.StatesTrajectory.createFromStatesTable(m, t)\nprint(traj.getSize())\n",
        model.display(),
        sto.display()
    );
    let r = Command::new(&py).args(["-c", &script]).output().unwrap();
    assert!(r.status.success(), "OpenSim could not load the states: {}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(String::from_utf8_lossy(&r.stdout).trim(), "21");
}
