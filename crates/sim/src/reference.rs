//! Reference trajectories: what the virtual human intends to do. Implement
//! [`TrajectorySource`] to plug in your own (e.g. a brain-computer interface's estimate).

use exo_msk::signal::QuinticSpline;

/// Desired position, speed and acceleration of one coordinate at a time (rad, rad/s, rad/s²
/// for rotations; m, m/s, m/s² for translations).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefSample {
    /// Desired value.
    pub q: f64,
    /// Desired speed.
    pub qd: f64,
    /// Desired acceleration.
    pub qdd: f64,
}

/// A source of reference motion for one coordinate. The loop calls [`TrajectorySource::reset`]
/// before a run and then [`TrajectorySource::sample`] at non-decreasing sample times, so a source
/// may be causal and stateful (e.g. a decoder that reads a recording up to `t_s` only).
pub trait TrajectorySource: Send {
    /// The reference at time `t_s`.
    fn sample(&mut self, t_s: f64) -> RefSample;
    /// How long the motion lasts, s (the run ends at the longest reference unless the loop's
    /// duration is set).
    fn duration_s(&self) -> f64;
    /// Forget any internal state before a new run.
    fn reset(&mut self) {}
}

/// Minimum-jerk motion from `q0` to `q1` over `duration_s` (Flash & Hogan 1985, J Neurosci 5:1688,
/// doi:10.1523/JNEUROSCI.05-07-01688.1985): `q = q0 + (q1 - q0)(10 s³ - 15 s⁴ + 6 s⁵)`, `s = t/T`,
/// held at the ends outside [0, T].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinimumJerk {
    /// Start value.
    pub q0: f64,
    /// End value.
    pub q1: f64,
    /// Duration T, s.
    pub duration_s: f64,
}

impl MinimumJerk {
    /// The reference at `t_s`.
    pub fn at(&self, t_s: f64) -> RefSample {
        let t = self.duration_s;
        let s = (t_s / t).clamp(0.0, 1.0);
        let d = self.q1 - self.q0;
        let inside = (0.0..=t).contains(&t_s);
        let s2 = s * s;
        let s3 = s2 * s;
        RefSample {
            q: self.q0 + d * (10.0 * s3 - 15.0 * s3 * s + 6.0 * s3 * s2),
            qd: if inside { d * (30.0 * s2 - 60.0 * s3 + 30.0 * s3 * s) / t } else { 0.0 },
            qdd: if inside { d * (60.0 * s - 180.0 * s2 + 120.0 * s3) / (t * t) } else { 0.0 },
        }
    }
}

impl TrajectorySource for MinimumJerk {
    fn sample(&mut self, t_s: f64) -> RefSample {
        self.at(t_s)
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// A coordinate held at one value (zero speed and acceleration) for `duration_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant {
    /// The value (rad or m).
    pub value: f64,
    /// Duration, s.
    pub duration_s: f64,
}

impl TrajectorySource for Constant {
    fn sample(&mut self, _t_s: f64) -> RefSample {
        RefSample { q: self.value, qd: 0.0, qdd: 0.0 }
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// A reference through sampled values (e.g. a column of a motion file), interpolated with a
/// quintic spline; speeds and accelerations are the spline's derivatives. Time is shifted so the
/// run starts at the first sample.
#[derive(Clone, Debug)]
pub struct SplineTrajectory {
    q: QuinticSpline,
    duration_s: f64,
    t0_s: f64,
}

impl SplineTrajectory {
    /// A reference through the samples `(t, q)` (times increasing; the run spans them).
    pub fn new(t: &[f64], q: &[f64]) -> Result<Self, exo_msk::signal::SignalError> {
        let spline = QuinticSpline::fit(t, q)?;
        let t0 = t.first().copied().unwrap_or(0.0);
        let t1 = t.last().copied().unwrap_or(0.0);
        Ok(Self { q: spline, duration_s: t1 - t0, t0_s: t0 })
    }
}

impl TrajectorySource for SplineTrajectory {
    fn sample(&mut self, t_s: f64) -> RefSample {
        let t = t_s + self.t0_s;
        RefSample { q: self.q.value(t), qd: self.q.derivative(t, 1), qdd: self.q.derivative(t, 2) }
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_matches_the_paper_reference() {
        let mut m = MinimumJerk { q0: 0.0, q1: 1.57, duration_s: 1.0 };
        assert_eq!(m.sample(0.0).q, 0.0);
        assert!((m.sample(1.0).q - 1.57).abs() < 1e-15);
        assert!((m.sample(0.5).q - 0.785).abs() < 1e-12);
        // derivatives by central differences
        let h = 1e-6;
        for t in [0.1, 0.37, 0.8] {
            let d = (m.sample(t + h).q - m.sample(t - h).q) / (2.0 * h);
            let dd = (m.sample(t + h).qd - m.sample(t - h).qd) / (2.0 * h);
            assert!((d - m.sample(t).qd).abs() < 1e-7);
            assert!((dd - m.sample(t).qdd).abs() < 1e-6);
        }
        // peak acceleration of the fast reference: 9.07 rad/s² (paper-platform §5)
        let peak = (0..=1000).map(|k| m.sample(k as f64 / 1000.0).qdd.abs()).fold(0.0, f64::max);
        assert!((peak - 9.07).abs() < 0.01, "{peak}");
    }
}
