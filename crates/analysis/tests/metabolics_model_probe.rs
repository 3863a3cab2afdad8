//! A model's own Umberger2010MuscleMetabolicsProbe (Umberger 2010, doi:10.1098/rsif.2010.0084)
//! on Millard2012EquilibriumMuscles: gait10dof18musc's `subject01_metabolics.osim` (18 Millard
//! muscles, per-muscle slow-twitch ratios, basal rate off) against OpenSim 4.6's probe outputs
//! at random states, controls, activations and fibre lengths. The oracle runs in the test (a
//! Python with `opensim`: $OPENSIM_PYTHON or ~/.cache/opensim-4.6-venv).

use exo_analysis::metabolics::ModelMetabolics;
use exo_msk::Model;
use exo_msk::ids::MuscleId;
use exo_msk::state::State;
use exo_msk::workspace::{Workspace, realize_dynamics, realize_position, realize_velocity};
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

struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

#[test]
fn model_probe_is_read() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let path = shared.join("models/opensim-models/Gait10dof18musc/subject01_metabolics.osim");
    let model = Model::from_file(&path, &Default::default()).unwrap();
    let mm = ModelMetabolics::from_model(&model).expect("the model has a probe");
    assert_eq!(mm.name, "metabolics");
    assert!(!mm.settings.basal_rate_on && mm.settings.shortening_rate_on);
    assert_eq!(mm.listed.len(), 18);
    let ham = mm.muscles[model.names.muscle("hamstrings_r").unwrap().index()].unwrap();
    assert_eq!(ham.ratio_slow_twitch_fibers, 0.49);
    assert!(model.muscles.iter().all(|m| m.model.millard().is_some()));
    // a model without a probe has none
    assert!(ModelMetabolics::from_model(&exo_msk::model::arm26()).is_none());
}

#[test]
fn probe_outputs_match_opensim_on_millard_muscles() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let Some(py) = opensim_python() else {
        exo_osim::skip_or_fail(module_path!(), "no Python with `opensim` (set OPENSIM_PYTHON; .ci/run installs one)");
        return;
    };
    let path = shared.join("models/opensim-models/Gait10dof18musc/subject01_metabolics.osim");
    let model = Model::from_file(&path, &Default::default()).unwrap();
    let mm = ModelMetabolics::from_model(&model).unwrap();
    let nq = model.nq();
    let nm = model.n_muscles();
    assert_eq!(model.n_actuators(), nm);

    // states: coordinates near their defaults, speeds, activations, fibre lengths, controls
    let mut g = Lcg(99);
    let n = 12;
    let mut ys = Vec::new();
    let mut us = Vec::new();
    for _ in 0..n {
        let mut y = State::default_for(&model).y;
        for c in 0..nq {
            let (lo, hi) = (model.coordinates[c].range[0], model.coordinates[c].range[1]);
            y[c] = lo + (hi - lo) * g.uniform(0.3, 0.7);
            y[nq + c] = g.uniform(-2.0, 2.0);
        }
        for m in 0..nm {
            let id = MuscleId::from_index(m);
            let l_opt = model.muscles[m].model.params().optimal_fiber_length_m;
            y[model.activation_index(id)] = g.uniform(0.02, 1.0);
            y[model.fiber_length_index(id)] = l_opt * g.uniform(0.7, 1.3);
        }
        ys.push(y);
        us.push((0..nm).map(|_| g.uniform(0.0, 1.0)).collect::<Vec<f64>>());
    }
    let lines: Vec<String> = ys
        .iter()
        .zip(&us)
        .map(|(y, u)| y.iter().chain(u.iter()).map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(" "))
        .collect();
    let coord_names: Vec<String> = model.coordinates.iter().map(|c| format!("'{}'", c.name)).collect();
    let muscle_names: Vec<String> = model.names.muscles.iter().map(|m| format!("'{m}'")).collect();
    let script = format!(
        "import opensim as osim\nosim.Logger.setLevelString('error')\nm = osim.Model(r'{path}')\ns = m.initSystem()\n\
         coords = [{coords}]\nmuscles = [{muscles}]\nacts = m.getActuators()\n\
         assert [acts.get(i).getName() for i in range(acts.getSize())] == muscles\n\
         probe = m.getProbeSet().get('metabolics')\nnq = len(coords)\n\
         for line in '''{lines}'''.split('\\n'):\n    v = [float(x) for x in line.split()]\n    \
         for i, c in enumerate(coords):\n        m.getCoordinateSet().get(c).setValue(s, v[i], False)\n        \
         m.getCoordinateSet().get(c).setSpeedValue(s, v[nq + i])\n    \
         for k, name in enumerate(muscles):\n        mu = osim.Millard2012EquilibriumMuscle.safeDownCast(m.getMuscles().get(name))\n        \
         mu.setActivation(s, v[2 * nq + 2 * k])\n        mu.setFiberLength(s, v[2 * nq + 2 * k + 1])\n    \
         m.realizeVelocity(s)\n    ctl = m.updControls(s)\n    for k in range(len(muscles)):\n        ctl.set(k, v[2 * nq + 2 * len(muscles) + k])\n    \
         m.setControls(s, ctl)\n    m.realizeAcceleration(s)\n    out = probe.getProbeOutputs(s)\n    \
         print(' '.join(repr(out.get(i)) for i in range(out.size())))\n",
        path = path.display(),
        coords = coord_names.join(", "),
        muscles = muscle_names.join(", "),
        lines = lines.join("\n"),
    );
    let out = Command::new(&py).args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "OpenSim: {}", String::from_utf8_lossy(&out.stderr));
    let reference: Vec<Vec<f64>> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(reference.len(), n);

    let mut ws = Workspace::new(&model);
    let mut rates = Vec::new();
    let mut worst = 0.0f64;
    for ((y, u), r) in ys.iter().zip(&us).zip(&reference) {
        realize_position(&model, &y[..nq], &mut ws);
        realize_velocity(&model, &y[nq..2 * nq], &mut ws);
        realize_dynamics(&model, y, u, &mut ws);
        mm.rates_w(&model, &ws.muscles, u, &mut rates);
        assert_eq!(rates.len(), r.len(), "outputs: total, basal, 18 muscles");
        for (k, (ours, theirs)) in rates.iter().zip(r).enumerate() {
            let e = (ours - theirs).abs() / theirs.abs().max(1e-3);
            worst = worst.max(e);
            // README: metabolics 1e-4 of each sample's value
            assert!(e < 1e-4, "output {k}: {ours} vs OpenSim {theirs}");
        }
    }
    eprintln!("probe outputs vs OpenSim: worst {worst:.1e} relative");
}
