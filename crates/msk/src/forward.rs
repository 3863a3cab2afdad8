//! Forward simulation: integrate a model from a state under piecewise-constant controls,
//! stopping at every report time and every control change (multibody.md §5).

use crate::integrate::{ErrorGroups, IntegratorError, IntegratorStats, Merson, MersonSettings, OdeSystem};
use crate::model::Model;
use crate::state::State;
use crate::workspace::{EngineError, Workspace, derivatives};

/// Piecewise-constant, right-continuous controls: row k holds from `times[k]` until
/// `times[k+1]` (the first row also before its time, the last one forever).
#[derive(Clone, Debug, PartialEq)]
pub struct ControlSchedule {
    times: Vec<f64>,
    /// Row-major `times.len() × n_actuators`.
    values: Vec<f64>,
    n_actuators: usize,
}

/// Why a control schedule is invalid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScheduleError {
    /// Times must increase strictly and be finite.
    #[error("control times must be finite and strictly increasing (row {row}: {time})")]
    Times {
        /// Row index.
        row: usize,
        /// Its time.
        time: f64,
    },
    /// Wrong number of values.
    #[error("control rows must have {expected} values, row {row} has {found}")]
    Width {
        /// Row index.
        row: usize,
        /// Expected count.
        expected: usize,
        /// Found count.
        found: usize,
    },
    /// A value is not finite.
    #[error("control value at row {row}, column {column} is not finite")]
    NonFinite {
        /// Row index.
        row: usize,
        /// Column index.
        column: usize,
    },
}

impl ControlSchedule {
    /// Constant controls.
    pub fn constant(values: Vec<f64>) -> Self {
        let n = values.len();
        Self { times: vec![0.0], values, n_actuators: n }
    }

    /// A schedule from rows `(time, controls)`.
    pub fn new(times: Vec<f64>, rows: Vec<Vec<f64>>, n_actuators: usize) -> Result<Self, ScheduleError> {
        let mut values = Vec::with_capacity(rows.len() * n_actuators);
        for (k, row) in rows.iter().enumerate() {
            let t = times[k];
            if !t.is_finite() || (k > 0 && t <= times[k - 1]) {
                return Err(ScheduleError::Times { row: k, time: t });
            }
            if row.len() != n_actuators {
                return Err(ScheduleError::Width { row: k, expected: n_actuators, found: row.len() });
            }
            if let Some(c) = row.iter().position(|x| !x.is_finite()) {
                return Err(ScheduleError::NonFinite { row: k, column: c });
            }
            values.extend_from_slice(row);
        }
        if times.is_empty() {
            return Ok(Self { times: vec![0.0], values: vec![0.0; n_actuators], n_actuators });
        }
        Ok(Self { times, values, n_actuators })
    }

    /// Number of actuators.
    pub fn n_actuators(&self) -> usize {
        self.n_actuators
    }

    /// Times at which the controls change.
    pub fn change_times(&self) -> &[f64] {
        &self.times[1..]
    }

    /// The row in force at `t` (right-continuous).
    pub fn row_at(&self, t: f64) -> usize {
        self.times.partition_point(|&x| x <= t).saturating_sub(1)
    }

    /// The controls in force at `t`.
    pub fn at(&self, t: f64) -> &[f64] {
        let k = self.row_at(t);
        &self.values[k * self.n_actuators..(k + 1) * self.n_actuators]
    }
}

/// Settings of a forward run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForwardSettings {
    /// Simulated duration, s (> 0).
    pub duration_s: f64,
    /// Reports every this many seconds, from 0 to the duration inclusive.
    pub report_interval_s: f64,
    /// Integrator settings (accuracy etc.).
    pub integrator: MersonSettings,
}

/// Counters of a forward run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForwardStats {
    /// Wall time of the simulation proper (integration), s.
    pub wall_s: f64,
    /// Integrator counters.
    pub integrator: IntegratorStats,
}

/// Why a forward run stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ForwardError {
    /// Bad settings.
    #[error("invalid forward settings: {0}")]
    Settings(String),
    /// The integrator failed.
    #[error(transparent)]
    Integrator(#[from] IntegratorError<EngineError>),
}

/// The model as an ODE system under fixed controls.
pub struct EngineSystem<'a> {
    /// The model.
    pub model: &'a Model,
    /// Its workspace.
    pub ws: &'a mut Workspace,
    /// Controls in force (one per actuator).
    pub controls: &'a [f64],
}

impl OdeSystem for EngineSystem<'_> {
    type Error = EngineError;
    fn derivatives(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), EngineError> {
        derivatives(self.model, y, self.controls, self.ws, ydot)
    }
}

/// A new integrator sized for `model` (placeholder state slots left out of its error norm).
pub fn integrator_for(model: &Model, settings: MersonSettings) -> Merson {
    let mut m = Merson::new(model.n_states(), ErrorGroups { nq: model.nq(), nu: model.nq() }, settings);
    // the state slots of muscles without an activation or fibre-length state (Millard's
    // ignore_activation_dynamics / ignore_tendon_compliance) are not part of the error norm
    let mut placeholders = Vec::new();
    for (k, mu) in model.muscles.iter().enumerate() {
        let id = crate::ids::MuscleId::from_index(k);
        if !mu.model.has_activation_state() {
            placeholders.push(model.activation_index(id));
        }
        if !mu.model.has_fiber_length_state() {
            placeholders.push(model.fiber_length_index(id));
        }
    }
    m.set_placeholder_states(&placeholders);
    m
}

/// Integrates `state` from its time over `settings.duration_s`, calling `report(k, state, controls)`
/// at each report time (k = 0 at the start). Stops exactly at report times and control changes.
pub fn simulate<F>(
    model: &Model,
    state: &mut State,
    controls: &ControlSchedule,
    settings: &ForwardSettings,
    ws: &mut Workspace,
    mut report: F,
) -> Result<ForwardStats, ForwardError>
where
    F: FnMut(usize, &State, &[f64], &mut Workspace),
{
    if !(settings.duration_s > 0.0 && settings.duration_s.is_finite()) {
        return Err(ForwardError::Settings(format!("duration must be > 0 s, found {}", settings.duration_s)));
    }
    if !(settings.report_interval_s > 0.0 && settings.report_interval_s.is_finite()) {
        return Err(ForwardError::Settings(format!(
            "report interval must be > 0 s, found {}",
            settings.report_interval_s
        )));
    }
    if settings.integrator.accuracy.is_nan() || settings.integrator.accuracy <= 0.0 {
        return Err(ForwardError::Settings(format!("accuracy must be > 0, found {}", settings.integrator.accuracy)));
    }
    let t0 = state.t;
    let t_end = t0 + settings.duration_s;
    let n_reports = (settings.duration_s / settings.report_interval_s - 1e-9).ceil() as usize;
    let mut integ = integrator_for(model, settings.integrator);
    let start = std::time::Instant::now();
    let mut wall_in_reports = 0.0;
    let mut change = controls.change_times().iter().copied().filter(|&c| c > t0).peekable();
    let mut row = controls.row_at(t0);
    {
        let r = std::time::Instant::now();
        report(0, state, controls.at(t0), ws);
        wall_in_reports += r.elapsed().as_secs_f64();
    }
    let mut k = 1;
    while state.t < t_end {
        let t_report = if k <= n_reports { (t0 + k as f64 * settings.report_interval_s).min(t_end) } else { t_end };
        let t_stop = match change.peek() {
            Some(&c) if c < t_report => c,
            _ => t_report,
        };
        let u = controls.at(state.t);
        let mut sys = EngineSystem { model, ws, controls: u };
        integ.advance_to(&mut sys, &mut state.t, &mut state.y, t_stop)?;
        if change.peek() == Some(&t_stop) {
            change.next();
        }
        let new_row = controls.row_at(state.t);
        if new_row != row {
            row = new_row;
            integ.invalidate();
        }
        if t_stop == t_report && k <= n_reports {
            let r = std::time::Instant::now();
            report(k, state, controls.at(state.t), ws);
            wall_in_reports += r.elapsed().as_secs_f64();
            k += 1;
        }
    }
    Ok(ForwardStats { wall_s: start.elapsed().as_secs_f64() - wall_in_reports, integrator: integ.stats })
}
