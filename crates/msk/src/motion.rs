//! Motions (coordinate trajectories) in the formats users have: CSV, OpenSim `.mot` and `.sto`
//! (`inDegrees` yes or no), turned into `q`, `u` and `u̇` per row for a model.
//!
//! Columns (besides `time`): `<coord>` (value), `<coord>_speed` (also `<coord>_u`) and
//! `<coord>_acceleration`, or the OpenSim 4.x state paths `/jointset/<joint>/<coord>/value`
//! and `/speed`. In degrees files, rotational coordinates (and their speed and acceleration
//! columns) are converted to radians.
//!
//! Derivatives: a coordinate whose `_speed` column is present uses it as given, otherwise its
//! speed is the first derivative of the natural interpolating quintic spline through its values
//! (Woltring's GCVSPL with degree 5 and zero error variance, as OpenSim's tools use it;
//! [`crate::signal::QuinticSpline`]). The acceleration is the `_acceleration` column if
//! present, else the derivative of a quintic spline through the given speeds if those are
//! present, else the second derivative of the coordinate spline.
//!
//! Low-pass filtering ([`MotionOptions::lowpass_cutoff_hz`], OpenSim's
//! `lowpass_cutoff_frequency_for_coordinates`): each coordinate column is padded with n/2 samples
//! at each end by odd reflection (the time column too), resampled at the smallest time step with
//! the quintic spline if the sampling is not uniform, filtered by the third-order Butterworth
//! low-pass forward and backward (multibody.md §6), and then fitted with the quintic spline over
//! the padded span; values and derivatives are taken from that spline at the file's own rows
//! (OpenSim reports on its resampled grid instead; for uniformly sampled files the rows agree).
//! With filtering, given speed and acceleration columns are ignored (with a warning), as
//! OpenSim's tools ignore them.
//!
//! Coordinates absent from the file are held at their default value with zero speed and
//! acceleration. Locked coordinates are held at their locked value with zero speed and
//! acceleration; their columns are ignored, with a warning when they disagree with that. A column
//! naming no coordinate of the model is an error naming the file and the column; so is a time
//! column that does not increase (naming the row).

use crate::ids::CoordinateId;
use crate::model::{Model, MotionType};
use crate::signal::{
    QuinticSpline, SignalError, is_uniformly_sampled, lowpass_iir_butterworth3, min_time_step, pad_odd_reflect,
    uniform_times,
};
use exo_osim::Table;
use std::path::Path;

/// How to read a motion.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionOptions {
    /// Low-pass cutoff for the coordinates, Hz (`None`: no filtering; OpenSim's `-1`).
    pub lowpass_cutoff_hz: Option<f64>,
}

/// Where a coordinate's speed or acceleration came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DerivativeSource {
    /// A column of the file, used as given.
    Given,
    /// Differentiated from a quintic spline (of the coordinate, or of the given speed).
    Spline,
    /// The coordinate is locked or absent from the file: zero.
    Held,
}

/// A motion resolved against a model: per row, `q`, `u` and `u̇` of every coordinate (rad or m,
/// and their rates), row-major with `nq` columns each.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// The file it was read from.
    pub source: String,
    /// Row times, s (strictly increasing).
    pub times: Vec<f64>,
    /// Number of coordinates (columns of `q`, `u`, `udot`).
    pub nq: usize,
    /// Coordinates, row-major `times.len() × nq`.
    pub q: Vec<f64>,
    /// Speeds, row-major.
    pub u: Vec<f64>,
    /// Accelerations, row-major.
    pub udot: Vec<f64>,
    /// Per coordinate: where its speed came from.
    pub speed_source: Vec<DerivativeSource>,
    /// Per coordinate: where its acceleration came from.
    pub acceleration_source: Vec<DerivativeSource>,
    /// Things the user should know (ignored columns, disagreeing locked values); not errors.
    pub warnings: Vec<String>,
}

impl Motion {
    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.times.len()
    }
    /// Coordinates of row `r`.
    pub fn q_row(&self, r: usize) -> &[f64] {
        &self.q[r * self.nq..(r + 1) * self.nq]
    }
    /// Speeds of row `r`.
    pub fn u_row(&self, r: usize) -> &[f64] {
        &self.u[r * self.nq..(r + 1) * self.nq]
    }
    /// Accelerations of row `r`.
    pub fn udot_row(&self, r: usize) -> &[f64] {
        &self.udot[r * self.nq..(r + 1) * self.nq]
    }
}

/// Why a motion could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// The file could not be read or parsed.
    #[error(transparent)]
    Read(#[from] exo_osim::OsimError),
    /// No `time` column.
    #[error("{file}: expected a `time` column, found columns {found}")]
    NoTime {
        /// The file.
        file: String,
        /// The labels found.
        found: String,
    },
    /// No data rows.
    #[error("{file}: expected at least one data row, found none")]
    Empty {
        /// The file.
        file: String,
    },
    /// A column names no coordinate of the model.
    #[error(
        "{file}: column `{column}` names no coordinate of the model (expected `<coord>`, `<coord>_speed` or `<coord>_acceleration` for one of: {coordinates})"
    )]
    UnknownColumn {
        /// The file.
        file: String,
        /// The column label.
        column: String,
        /// The model's coordinates, comma separated.
        coordinates: String,
    },
    /// Two columns give the same quantity.
    #[error("{file}: columns `{first}` and `{second}` both give the same quantity")]
    DuplicateColumn {
        /// The file.
        file: String,
        /// First label.
        first: String,
        /// Second label.
        second: String,
    },
    /// Time does not increase.
    #[error(
        "{file}: data row {row}: time {time} s does not come after the previous row's {previous} s (time must increase strictly)"
    )]
    TimeNotIncreasing {
        /// The file.
        file: String,
        /// 1-based data row.
        row: usize,
        /// Its time.
        time: f64,
        /// The previous row's time.
        previous: f64,
    },
    /// A value is NaN or infinite.
    #[error("{file}: data row {row}, column `{column}`: expected a finite number, found {value}")]
    NotFinite {
        /// The file.
        file: String,
        /// 1-based data row.
        row: usize,
        /// The column label.
        column: String,
        /// The value.
        value: f64,
    },
    /// A bad option.
    #[error("low-pass cutoff: expected a finite frequency >= 0 Hz, found {0}")]
    Cutoff(f64),
    /// Differentiation or filtering failed.
    #[error("{file}: column `{column}`: {source}")]
    Signal {
        /// The file.
        file: String,
        /// The column label.
        column: String,
        /// Why.
        source: SignalError,
    },
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Value,
    Speed,
    Acceleration,
}

/// The coordinate and quantity a column label names, if any.
fn classify(model: &Model, label: &str) -> Option<(CoordinateId, Quantity)> {
    let names = &model.names;
    if let Some(c) = names.coordinate(label) {
        return Some((c, Quantity::Value));
    }
    // 4.x state paths: /jointset/<joint>/<coord>/<value|speed|acceleration>
    if let Some(rest) = label.strip_prefix("/jointset/") {
        let parts: Vec<&str> = rest.split('/').collect();
        if parts.len() == 3 {
            let c = names.coordinate(parts[1])?;
            let joint = &model.joints[model.coordinates[c.index()].joint.index()];
            if joint.name != parts[0] {
                return None;
            }
            return match parts[2] {
                "value" => Some((c, Quantity::Value)),
                "speed" => Some((c, Quantity::Speed)),
                "acceleration" => Some((c, Quantity::Acceleration)),
                _ => None,
            };
        }
        return None;
    }
    for (suffix, q) in [("_speed", Quantity::Speed), ("_u", Quantity::Speed), ("_acceleration", Quantity::Acceleration)]
    {
        if let Some(base) = label.strip_suffix(suffix) {
            if let Some(c) = names.coordinate(base) {
                return Some((c, q));
            }
        }
    }
    None
}

/// Reads a motion file (CSV, `.mot`, `.sto`) for `model`. See the module docs.
pub fn read_motion(model: &Model, path: &Path, options: &MotionOptions) -> Result<Motion, MotionError> {
    let table = exo_osim::read_table(path)?;
    motion_from_table(model, &table, options)
}

/// Resolves an already read table against `model`. See the module docs.
pub fn motion_from_table(model: &Model, table: &Table, options: &MotionOptions) -> Result<Motion, MotionError> {
    let file = table.source.clone();
    if let Some(fc) = options.lowpass_cutoff_hz {
        if !(fc >= 0.0 && fc.is_finite()) {
            return Err(MotionError::Cutoff(fc));
        }
    }
    let time_col = table.column("time").ok_or_else(|| MotionError::NoTime {
        file: file.clone(),
        found: table.labels.iter().map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", "),
    })?;
    let n = table.rows.len();
    if n == 0 {
        return Err(MotionError::Empty { file });
    }
    let nq = model.nq();

    // map columns: per coordinate the column of its value, speed, acceleration
    let mut cols: Vec<[Option<usize>; 3]> = vec![[None; 3]; nq];
    for (k, label) in table.labels.iter().enumerate() {
        if k == time_col {
            continue;
        }
        let (c, what) = classify(model, label).ok_or_else(|| MotionError::UnknownColumn {
            file: file.clone(),
            column: label.clone(),
            coordinates: model.names.coordinates.join(", "),
        })?;
        let slot = &mut cols[c.index()][what as usize];
        if let Some(prev) = *slot {
            return Err(MotionError::DuplicateColumn {
                file: file.clone(),
                first: table.labels[prev].clone(),
                second: label.clone(),
            });
        }
        *slot = Some(k);
    }

    // times and finiteness
    let times: Vec<f64> = table.rows.iter().map(|r| r[time_col]).collect();
    for (r, row) in table.rows.iter().enumerate() {
        for (k, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(MotionError::NotFinite { file, row: r + 1, column: table.labels[k].clone(), value: v });
            }
        }
        if r > 0 && times[r] <= times[r - 1] {
            return Err(MotionError::TimeNotIncreasing { file, row: r + 1, time: times[r], previous: times[r - 1] });
        }
    }

    let mut warnings = Vec::new();
    let mut q = vec![0.0; n * nq];
    let mut u = vec![0.0; n * nq];
    let mut udot = vec![0.0; n * nq];
    let mut speed_source = vec![DerivativeSource::Held; nq];
    let mut acceleration_source = vec![DerivativeSource::Held; nq];
    let filtered = options.lowpass_cutoff_hz;

    for (ci, coord) in model.coordinates.iter().enumerate() {
        let scale = if table.in_degrees && coord.motion_type == MotionType::Rotational {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        };
        let column = |k: usize| -> Vec<f64> { table.rows.iter().map(|r| r[k] * scale).collect() };
        let [value_col, speed_col, acc_col] = cols[ci];

        // locked: held; columns checked and ignored
        if coord.locked {
            let held = coord.default_value;
            let tol = 1e-9 * held.abs().max(1.0);
            for (what, col, target) in
                [("value", value_col, held), ("speed", speed_col, 0.0), ("acceleration", acc_col, 0.0)]
            {
                if let Some(k) = col {
                    let worst = column(k).iter().map(|v| (v - target).abs()).fold(0.0, f64::max);
                    if worst > tol {
                        warnings.push(format!(
                            "{file}: column `{}` is ignored: `{}` is locked at {held} (its {what} is held at {target}), \
                             but the column differs from that by up to {worst:e}",
                            table.labels[k], coord.name
                        ));
                    }
                }
            }
            for r in 0..n {
                q[r * nq + ci] = held;
            }
            continue;
        }

        let Some(vk) = value_col else {
            for (what, col) in [("speed", speed_col), ("acceleration", acc_col)] {
                if let Some(k) = col {
                    warnings.push(format!(
                        "{file}: column `{}` is ignored: the file has no values of `{}` (held at its default {}), so its {what} is 0",
                        table.labels[k], coord.name, coord.default_value
                    ));
                }
            }
            for r in 0..n {
                q[r * nq + ci] = coord.default_value;
            }
            continue;
        };
        let values = column(vk);
        let label = &table.labels[vk];
        let sig = |source: SignalError| MotionError::Signal { file: file.clone(), column: label.clone(), source };

        if let Some(fc) = filtered {
            for col in [speed_col, acc_col].into_iter().flatten() {
                warnings.push(format!(
                    "{file}: column `{}` is ignored: with low-pass filtering the derivatives come from the filtered `{}`",
                    table.labels[col], coord.name
                ));
            }
            let spline = filtered_spline(&times, &values, fc).map_err(sig)?;
            for (r, &t) in times.iter().enumerate() {
                q[r * nq + ci] = spline.value(t);
                u[r * nq + ci] = spline.derivative(t, 1);
                udot[r * nq + ci] = spline.derivative(t, 2);
            }
            speed_source[ci] = DerivativeSource::Spline;
            acceleration_source[ci] = DerivativeSource::Spline;
            continue;
        }

        for r in 0..n {
            q[r * nq + ci] = values[r];
        }
        let (speeds, accs): (Vec<f64>, Vec<f64>) = match (speed_col, acc_col) {
            (Some(sk), Some(ak)) => {
                speed_source[ci] = DerivativeSource::Given;
                acceleration_source[ci] = DerivativeSource::Given;
                (column(sk), column(ak))
            }
            (Some(sk), None) => {
                // accelerations from a spline of the given speeds
                speed_source[ci] = DerivativeSource::Given;
                acceleration_source[ci] = DerivativeSource::Spline;
                let speeds = column(sk);
                let s = fit(&times, &speeds).map_err(|source| MotionError::Signal {
                    file: file.clone(),
                    column: table.labels[sk].clone(),
                    source,
                })?;
                let accs = times.iter().map(|&t| s.derivative(t, 1)).collect();
                (speeds, accs)
            }
            (None, acc) => {
                let s = fit(&times, &values).map_err(sig)?;
                speed_source[ci] = DerivativeSource::Spline;
                let speeds = times.iter().map(|&t| s.derivative(t, 1)).collect();
                let accs = match acc {
                    Some(ak) => {
                        acceleration_source[ci] = DerivativeSource::Given;
                        column(ak)
                    }
                    None => {
                        acceleration_source[ci] = DerivativeSource::Spline;
                        times.iter().map(|&t| s.derivative(t, 2)).collect()
                    }
                };
                (speeds, accs)
            }
        };
        for r in 0..n {
            u[r * nq + ci] = speeds[r];
            udot[r * nq + ci] = accs[r];
        }
    }

    Ok(Motion { source: file, times, nq, q, u, udot, speed_source, acceleration_source, warnings })
}

/// Quintic spline through the samples; a single sample is a constant (zero derivatives).
fn fit(t: &[f64], x: &[f64]) -> Result<QuinticSpline, SignalError> {
    if t.len() == 1 {
        return QuinticSpline::fit(&[t[0], t[0] + 1.0], &[x[0], x[0]]);
    }
    QuinticSpline::fit(t, x)
}

/// OpenSim's coordinate filtering: pad n/2 by odd reflection, resample at the minimum step if
/// not uniform, Butterworth forward-backward, then the quintic spline over the padded span.
fn filtered_spline(t: &[f64], x: &[f64], cutoff_hz: f64) -> Result<QuinticSpline, SignalError> {
    let n = t.len();
    if n < 2 {
        return fit(t, x);
    }
    let pad = n / 2;
    let tp = pad_odd_reflect(t, pad);
    let xp = pad_odd_reflect(x, pad);
    let (tg, xg) = if is_uniformly_sampled(&tp) {
        (tp, xp)
    } else {
        let s = QuinticSpline::fit(&tp, &xp)?;
        let dt = min_time_step(&tp).ok_or(SignalError::TooFewPoints { needed: 2, found: tp.len() })?;
        let tg = uniform_times(tp[0], tp[tp.len() - 1], dt)?;
        let xg = tg.iter().map(|&ti| s.value(ti)).collect();
        (tg, xg)
    };
    let dt = (tg[tg.len() - 1] - tg[0]) / (tg.len() - 1) as f64;
    let xf = lowpass_iir_butterworth3(&xg, dt, cutoff_hz);
    QuinticSpline::fit(&tg, &xf)
}
