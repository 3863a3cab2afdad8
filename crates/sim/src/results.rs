//! The one result type of a closed-loop run: named, unit-carrying columns sampled at the control
//! steps (one per probe), with a width-checked push, plus the run's summary (tracking error,
//! step statuses, timing). `exoloop run`, the study, sweeps and the report all read this type.
//!
//! Units: SI throughout (s, rad, rad/s, N, N·m, W); activations and excitations are dimensionless.

/// One column: the probe's name and unit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// Column name (the probe's), e.g. `r_elbow_flex`.
    pub name: String,
    /// Unit (`""` for dimensionless).
    pub unit: String,
    /// Display name for reports.
    pub title: String,
}

/// Why a result cannot take a row.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResultsError {
    /// A row has the wrong number of values.
    #[error("{run}: sample {sample}: expected {expected} values (one per column), found {found}")]
    Width {
        /// The run's name.
        run: String,
        /// 0-based sample index.
        sample: usize,
        /// Number of columns.
        expected: usize,
        /// Number of values given.
        found: usize,
    },
    /// A value is not finite: nothing computed is ever written as NaN.
    #[error("{run}: sample {sample}: column `{column}` is not finite ({value})")]
    NotFinite {
        /// The run's name.
        run: String,
        /// 0-based sample index.
        sample: usize,
        /// The column.
        column: String,
        /// The value.
        value: f64,
    },
    /// Two columns share a name.
    #[error("{run}: two columns are named `{column}`")]
    DuplicateColumn {
        /// The run's name.
        run: String,
        /// The name.
        column: String,
    },
}

/// Tracking error of one tracked coordinate over the samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackingError {
    /// The coordinate.
    pub coordinate: String,
    /// RMS of q_ref - q, rad (or m).
    pub rms: f64,
    /// Max |q_ref - q|, rad (or m).
    pub max: f64,
}

/// What happened over a run: tracking, the numerical statuses of its steps, cost.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Per tracked coordinate, in track order.
    pub tracking: Vec<TrackingError>,
    /// Samples recorded.
    pub samples: usize,
    /// Steps whose static optimisation was infeasible (the target out of reach; saturated).
    pub infeasible_steps: usize,
    /// Steps whose static optimisation stopped at its iteration limit.
    pub max_iteration_steps: usize,
    /// Muscle-steps whose excitation hit 1 or the minimum activation (the target activation was
    /// not reachable within the step).
    pub saturated_excitations: usize,
    /// Steps in which a device could not apply what its controller asked (e.g. no cable with a
    /// usable moment arm in the needed direction).
    pub device_limited_steps: usize,
    /// Worst relative KKT residual (stationarity or primal) over the optimal steps.
    pub worst_kkt: f64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Integrator right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

impl RunSummary {
    /// RMS tracking error of the first tracked coordinate, rad (0 if none).
    pub fn tracking_rms_rad(&self) -> f64 {
        self.tracking.first().map_or(0.0, |t| t.rms)
    }
    /// Max tracking error of the first tracked coordinate, rad (0 if none).
    pub fn tracking_max_rad(&self) -> f64 {
        self.tracking.first().map_or(0.0, |t| t.max)
    }
}

/// The samples of one run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunResult {
    /// The run's name (its file stem).
    pub name: String,
    columns: Vec<Column>,
    data: Vec<Vec<f64>>,
    /// Run summary.
    pub summary: RunSummary,
}

impl RunResult {
    /// An empty result with these columns, each with room for `capacity` samples.
    pub fn new(name: &str, columns: Vec<Column>, capacity: usize) -> Result<Self, ResultsError> {
        for (i, c) in columns.iter().enumerate() {
            if columns[..i].iter().any(|o| o.name == c.name) {
                return Err(ResultsError::DuplicateColumn { run: name.into(), column: c.name.clone() });
            }
        }
        let data = columns.iter().map(|_| Vec::with_capacity(capacity)).collect();
        Ok(Self { name: name.into(), columns, data, summary: RunSummary::default() })
    }

    /// Appends one sample: one finite value per column, in column order.
    pub fn push_row(&mut self, values: &[f64]) -> Result<(), ResultsError> {
        if values.len() != self.columns.len() {
            return Err(ResultsError::Width {
                run: self.name.clone(),
                sample: self.n_samples(),
                expected: self.columns.len(),
                found: values.len(),
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(ResultsError::NotFinite {
                run: self.name.clone(),
                sample: self.n_samples(),
                column: self.columns[i].name.clone(),
                value: values[i],
            });
        }
        for (col, v) in self.data.iter_mut().zip(values) {
            col.push(*v);
        }
        Ok(())
    }

    /// The columns, in order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Column names, in order.
    pub fn column_names(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }

    /// The samples of a column, by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().position(|c| c.name == name).map(|i| self.data[i].as_slice())
    }

    /// The unit of a column, by name.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.columns.iter().find(|c| c.name == name).map(|c| c.unit.as_str())
    }

    /// The display title of a column, by name.
    pub fn title(&self, name: &str) -> Option<&str> {
        self.columns.iter().find(|c| c.name == name).map(|c| c.title.as_str())
    }

    /// The samples of column `i`.
    pub fn column_at(&self, i: usize) -> &[f64] {
        &self.data[i]
    }

    /// Number of samples.
    pub fn n_samples(&self) -> usize {
        self.data.first().map_or(0, |c| c.len())
    }

    /// Sample times, s (empty without a `time` column).
    pub fn time_s(&self) -> &[f64] {
        self.column("time").unwrap_or(&[])
    }

    /// Row-major copy of all columns (for table writers).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        (0..self.n_samples()).map(|k| self.data.iter().map(|c| c[k]).collect()).collect()
    }

    /// RMS of a column over all samples (`None` if absent or empty).
    pub fn rms(&self, name: &str) -> Option<f64> {
        self.column(name).and_then(rms)
    }

    /// Max |x| of a column over all samples (`None` if absent or empty).
    pub fn max_abs(&self, name: &str) -> Option<f64> {
        self.column(name).and_then(max_abs)
    }

    /// Time integral of a column by the trapezoidal rule on `time` (unit of the column times s,
    /// e.g. J for `metabolic_rate`); `None` if either column is absent or has fewer than 2 samples.
    pub fn integral(&self, name: &str) -> Option<f64> {
        let (t, x) = (self.column("time")?, self.column(name)?);
        if t.len() < 2 {
            return None;
        }
        Some(t.windows(2).zip(x.windows(2)).map(|(t, x)| 0.5 * (x[0] + x[1]) * (t[1] - t[0])).sum())
    }
}

/// Root mean square sqrt(mean(x²)); `None` for an empty slice.
pub fn rms(x: &[f64]) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    Some((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// Largest |x|; `None` for an empty slice.
pub fn max_abs(x: &[f64]) -> Option<f64> {
    x.iter().map(|v| v.abs()).fold(None, |m, v| Some(m.map_or(v, |m: f64| m.max(v))))
}

/// Percentage reduction 100 (u - a) / u; NaN when u is 0 or not finite.
pub fn reduction_percent(unassisted: f64, assisted: f64) -> f64 {
    if unassisted == 0.0 || !unassisted.is_finite() { f64::NAN } else { 100.0 * (unassisted - assisted) / unassisted }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(names: &[&str]) -> Vec<Column> {
        names.iter().map(|n| Column { name: n.to_string(), unit: String::new(), title: n.to_string() }).collect()
    }

    #[test]
    fn push_is_width_and_finiteness_checked() {
        let mut r = RunResult::new("r", cols(&["time", "x"]), 2).unwrap();
        r.push_row(&[0.0, 1.0]).unwrap();
        assert!(matches!(r.push_row(&[1.0]), Err(ResultsError::Width { expected: 2, found: 1, .. })));
        let e = r.push_row(&[1.0, f64::NAN]).unwrap_err();
        assert!(e.to_string().contains("`x`"), "{e}");
        assert_eq!(r.n_samples(), 1);
        assert!(RunResult::new("r", cols(&["a", "a"]), 0).is_err());
    }

    #[test]
    fn statistics() {
        assert_eq!(rms(&[3.0, -3.0, 3.0, -3.0]), Some(3.0));
        assert_eq!(rms(&[]), None);
        assert_eq!(max_abs(&[1.0, -4.0, 2.0]), Some(4.0));
        assert!((reduction_percent(4.0, 1.0) - 75.0).abs() < 1e-12);
        assert!(reduction_percent(0.0, 1.0).is_nan());
        let mut r = RunResult::new("r", cols(&["time", "metabolic_rate"]), 3).unwrap();
        for (t, w) in [(0.0, 2.0), (0.5, 4.0), (1.0, 2.0)] {
            r.push_row(&[t, w]).unwrap();
        }
        assert!((r.integral("metabolic_rate").unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(r.integral("nope"), None);
    }
}
