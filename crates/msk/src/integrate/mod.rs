//! Runge-Kutta-Merson integration with Simbody's error control (multibody.md §5).
//!
//! Merson's 4th-order, 5-stage method with its embedded error estimate (Merson 1957; Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, §II.4), with the step-size rules Simbody's
//! `RungeKuttaMersonIntegrator` applies (Sherman, Seth & Delp 2011,
//! doi:10.1016/j.piutam.2011.04.023): weighted RMS error norms over the q, u and auxiliary-state
//! groups, the larger taken, and OpenSim's tool defaults (accuracy 1e-5, steps in [1e-8, 1] s,
//! first step 0.01 s). Buffers are allocated once, in [`Merson::new`].

/// A system of first-order ODEs `ẏ = f(t, y)`.
pub trait OdeSystem {
    /// Error the derivative evaluation may report (e.g. a muscle that cannot be evaluated).
    type Error;
    /// Evaluates `ydot = f(t, y)`.
    fn derivatives(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), Self::Error>;
}

/// Integrator settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MersonSettings {
    /// Relative/absolute accuracy of the weighted RMS error norm (OpenSim default 1e-5).
    pub accuracy: f64,
    /// Smallest step, s. Default 0 (none), as OpenSim's scripting `Manager`; the tools use 1e-8,
    /// which cannot step across the jumps of path length where a wrap starts or ends.
    pub min_step_s: f64,
    /// Largest step, s (OpenSim tools: 1).
    pub max_step_s: f64,
    /// First step, s (Simbody: time scale 0.1 s / 10).
    pub initial_step_s: f64,
    /// Maximum number of attempted steps per `advance_to` call.
    pub max_attempts: u64,
}

impl Default for MersonSettings {
    fn default() -> Self {
        Self { accuracy: 1e-5, min_step_s: 0.0, max_step_s: 1.0, initial_step_s: 0.01, max_attempts: 10_000_000 }
    }
}

/// Sizes of the error-norm groups: y = [q (nq), u (nu), z (the rest)].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ErrorGroups {
    /// Number of generalised coordinates.
    pub nq: usize,
    /// Number of generalised speeds.
    pub nu: usize,
}

/// Counters, as OpenSim's integrator reports them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps_taken: u64,
    /// Attempted steps (accepted + rejected).
    pub steps_attempted: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

/// Why integration stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegratorError<E> {
    /// The derivative evaluation failed.
    #[error("derivative evaluation failed at t = {t} s: {source}")]
    Derivatives {
        /// Time of the failed evaluation, s.
        t: f64,
        /// The system's error.
        source: E,
    },
    /// The error test failed at the minimum step size.
    #[error("step size fell below the minimum {min_step_s} s at t = {t} s (error norm {error_norm})")]
    MinimumStep {
        /// Time, s.
        t: f64,
        /// Minimum step, s.
        min_step_s: f64,
        /// Error norm of the last attempt.
        error_norm: f64,
    },
    /// Too many attempted steps.
    #[error("more than {0} attempted steps")]
    TooManySteps(u64),
    /// The state became non-finite.
    #[error("the state became non-finite at t = {t} s")]
    NonFinite {
        /// Time, s.
        t: f64,
    },
}

/// A Runge-Kutta-Merson integrator with preallocated stages.
#[derive(Clone, Debug)]
pub struct Merson {
    settings: MersonSettings,
    groups: ErrorGroups,
    h: f64,
    have_f0: bool,
    f0: Vec<f64>,
    f1: Vec<f64>,
    f2: Vec<f64>,
    f3: Vec<f64>,
    f4: Vec<f64>,
    ytmp: Vec<f64>,
    y1: Vec<f64>,
    /// States that are placeholders (a muscle model without that state): left out of the
    /// error norm, as the system they model does not have them.
    placeholder: Vec<bool>,
    /// Number of auxiliary (z) states that are not placeholders.
    nz_real: usize,
    /// Counters since construction.
    pub stats: IntegratorStats,
}

impl Merson {
    /// An integrator for `n` states.
    pub fn new(n: usize, groups: ErrorGroups, settings: MersonSettings) -> Self {
        let v = vec![0.0; n];
        let h = settings.initial_step_s.clamp(settings.min_step_s, settings.max_step_s);
        Self {
            settings,
            groups,
            h,
            have_f0: false,
            f0: v.clone(),
            f1: v.clone(),
            f2: v.clone(),
            f3: v.clone(),
            f4: v.clone(),
            ytmp: v.clone(),
            y1: v,
            placeholder: vec![false; n],
            nz_real: n.saturating_sub(groups.nq + groups.nu),
            stats: IntegratorStats::default(),
        }
    }

    /// Marks states `indices` (in the z group) as placeholders: their derivative is always 0 and
    /// they are left out of the error norm (e.g. the fibre-length slot of a rigid-tendon muscle).
    pub fn set_placeholder_states(&mut self, indices: &[usize]) {
        for &i in indices {
            if i >= self.groups.nq + self.groups.nu && i < self.placeholder.len() && !self.placeholder[i] {
                self.placeholder[i] = true;
                self.nz_real -= 1;
            }
        }
    }

    /// The settings.
    pub fn settings(&self) -> &MersonSettings {
        &self.settings
    }

    /// The step size the next step will try, s.
    pub fn next_step_s(&self) -> f64 {
        self.h
    }

    /// Forget the cached derivative at the current state (call after the inputs change
    /// discontinuously, e.g. a new excitation, or after the state was edited).
    pub fn invalidate(&mut self) {
        self.have_f0 = false;
    }

    /// Weighted RMS error norm of the estimate `e` (= 0.2 |y1 - y4|, stored in `ytmp`), with
    /// weights from `y0`: the maximum over the q, u, z groups.
    fn error_norm(&self, y0: &[f64]) -> f64 {
        let (nq, nu) = (self.groups.nq, self.groups.nu);
        let e = &self.ytmp;
        let rms = |range: std::ops::Range<usize>, weighted: bool| -> f64 {
            let n = range.len();
            if n == 0 {
                return 0.0;
            }
            let mut s = 0.0;
            for i in range {
                let w = if weighted && y0[i].abs() > 1.0 { 1.0 / y0[i].abs() } else { 1.0 };
                let x = e[i] * w;
                s += x * x;
            }
            (s / n as f64).sqrt()
        };
        let n = y0.len();
        let eq = rms(0..nq, false);
        let eu = rms(nq..nq + nu, true);
        let ez = if self.nz_real == n - nq - nu {
            rms(nq + nu..n, true)
        } else {
            // placeholders left out: RMS over the real auxiliary states only
            let mut s = 0.0;
            for i in nq + nu..n {
                if !self.placeholder[i] {
                    let w = if y0[i].abs() > 1.0 { 1.0 / y0[i].abs() } else { 1.0 };
                    let x = e[i] * w;
                    s += x * x;
                }
            }
            if self.nz_real == 0 { 0.0 } else { (s / self.nz_real as f64).sqrt() }
        };
        eq.max(eu).max(ez)
    }

    /// Advances `(t, y)` to exactly `t_end` with error-controlled steps.
    pub fn advance_to<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        t_end: f64,
    ) -> Result<(), IntegratorError<S::Error>> {
        let acc = self.settings.accuracy;
        let mut attempts: u64 = 0;
        while *t < t_end {
            if !self.have_f0 {
                sys.derivatives(*t, y, &mut self.f0)
                    .map_err(|source| IntegratorError::Derivatives { t: *t, source })?;
                self.stats.rhs_evaluations += 1;
                self.have_f0 = true;
            }
            // choose t1: shorten the step to land on t_end
            let mut h = self.h;
            let limited;
            let t1 = if t_end < *t + 0.95 * h {
                limited = true;
                t_end
            } else if t_end > *t + 1.001 * h {
                limited = false;
                *t + h
            } else {
                limited = true;
                t_end
            };
            h = t1 - *t;
            attempts += 1;
            if attempts > self.settings.max_attempts {
                return Err(IntegratorError::TooManySteps(self.settings.max_attempts));
            }
            self.stats.steps_attempted += 1;
            let t0 = *t;
            let n = y.len();
            // stages
            for i in 0..n {
                self.ytmp[i] = y[i] + h / 3.0 * self.f0[i];
            }
            self.eval(sys, t0 + h / 3.0, 1)?;
            for i in 0..n {
                self.ytmp[i] = y[i] + h / 6.0 * (self.f0[i] + self.f1[i]);
            }
            self.eval(sys, t0 + h / 3.0, 2)?;
            for i in 0..n {
                self.ytmp[i] = y[i] + h / 8.0 * (self.f0[i] + 3.0 * self.f2[i]);
            }
            self.eval(sys, t0 + h / 2.0, 3)?;
            for i in 0..n {
                self.ytmp[i] = y[i] + h / 2.0 * (self.f0[i] - 3.0 * self.f2[i] + 4.0 * self.f3[i]);
            }
            self.eval(sys, t1, 4)?;
            // solution and error estimate (ytmp holds y4 before this loop)
            for i in 0..n {
                self.y1[i] = y[i] + h / 6.0 * (self.f0[i] + 4.0 * self.f3[i] + self.f4[i]);
                self.ytmp[i] = 0.2 * (self.y1[i] - self.ytmp[i]).abs();
            }
            let err = self.error_norm(y);
            // step-size control
            let mut newh = if !err.is_finite() {
                0.1 * h
            } else if err == 0.0 {
                5.0 * h
            } else {
                0.9 * h * (acc / err).powf(0.25)
            };
            if newh > h && (limited || newh < 1.2 * h) {
                newh = h;
            }
            if newh < h {
                if err <= acc {
                    newh = h;
                } else {
                    newh = newh.min(0.9 * h);
                }
            }
            newh = newh.clamp(0.1 * h, 5.0 * h).clamp(self.settings.min_step_s, self.settings.max_step_s);
            let accepted = err <= acc;
            if accepted {
                if self.y1.iter().any(|x| !x.is_finite()) {
                    return Err(IntegratorError::NonFinite { t: t1 });
                }
                y.copy_from_slice(&self.y1);
                *t = t1;
                self.have_f0 = false;
                self.stats.steps_taken += 1;
                // a step shortened to land on t_end says nothing about the step size the
                // solution allows: keep the planned one unless the error asks for more
                self.h = if limited { self.h.max(newh) } else { newh };
            } else {
                if h <= self.settings.min_step_s * (1.0 + 1e-12) {
                    return Err(IntegratorError::MinimumStep {
                        t: t0,
                        min_step_s: self.settings.min_step_s,
                        error_norm: err,
                    });
                }
                self.h = newh;
            }
        }
        Ok(())
    }

    fn eval<S: OdeSystem>(&mut self, sys: &mut S, t: f64, stage: usize) -> Result<(), IntegratorError<S::Error>> {
        let out = match stage {
            1 => &mut self.f1,
            2 => &mut self.f2,
            3 => &mut self.f3,
            _ => &mut self.f4,
        };
        self.stats.rhs_evaluations += 1;
        sys.derivatives(t, &self.ytmp, out).map_err(|source| IntegratorError::Derivatives { t, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Oscillator;
    impl OdeSystem for Oscillator {
        type Error = ();
        fn derivatives(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), ()> {
            ydot[0] = y[1];
            ydot[1] = -y[0];
            Ok(())
        }
    }

    /// Oscillator plus a decaying auxiliary state, optionally with a constant placeholder.
    struct WithAux(bool);
    impl OdeSystem for WithAux {
        type Error = ();
        fn derivatives(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), ()> {
            ydot[0] = y[1];
            ydot[1] = -y[0];
            ydot[2] = -3.0 * y[2];
            if self.0 {
                ydot[3] = 0.0;
            }
            Ok(())
        }
    }

    #[test]
    fn placeholder_states_do_not_change_the_steps() {
        let settings = MersonSettings { accuracy: 1e-6, ..Default::default() };
        let groups = ErrorGroups { nq: 1, nu: 1 };
        let mut plain = Merson::new(3, groups, settings);
        let mut with = Merson::new(4, groups, settings);
        with.set_placeholder_states(&[3]);
        let (mut y3, mut y4) = ([1.0, 0.0, 2.0], [1.0, 0.0, 2.0, 0.7]);
        let (mut t3, mut t4) = (0.0, 0.0);
        plain.advance_to(&mut WithAux(false), &mut t3, &mut y3, 3.0).unwrap();
        with.advance_to(&mut WithAux(true), &mut t4, &mut y4, 3.0).unwrap();
        assert_eq!(plain.stats, with.stats);
        assert_eq!(y3[..], y4[..3]);
        assert_eq!(y4[3], 0.7);
        // without the mark, the constant slot dilutes the z-group RMS and changes the steps
        let mut unmarked = Merson::new(4, groups, settings);
        let mut y = [1.0, 0.0, 2.0, 0.7];
        let mut t = 0.0;
        unmarked.advance_to(&mut WithAux(true), &mut t, &mut y, 3.0).unwrap();
        assert_ne!(unmarked.stats, plain.stats);
    }

    #[test]
    fn harmonic_oscillator_meets_accuracy() {
        for acc in [1e-5, 1e-8] {
            let settings = MersonSettings { accuracy: acc, ..Default::default() };
            let mut m = Merson::new(2, ErrorGroups { nq: 1, nu: 1 }, settings);
            let mut y = [1.0, 0.0];
            let mut t = 0.0;
            for k in 1..=100 {
                m.advance_to(&mut Oscillator, &mut t, &mut y, k as f64 * 0.1).unwrap();
            }
            let err = (y[0] - 10f64.cos()).abs().max((y[1] + 10f64.sin()).abs());
            assert!(err < 300.0 * acc, "acc {acc}: err {err}");
            assert!((t - 10.0).abs() < 1e-12);
        }
    }
}
