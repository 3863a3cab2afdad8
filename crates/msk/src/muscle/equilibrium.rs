//! Initial fibre equilibrium of OpenSim's Thelen2003Muscle (computeInitialFiberEquilibrium,
//! Millard et al. 2013, J Biomech Eng 135:021005, doi:10.1115/1.4023390): a damped Newton
//! search on fibre length for the force balance F_M cos φ = F_T, with the force-velocity
//! multiplier lagged by one iteration.

use super::curves::FvInverseError;
use super::thelen2003::Thelen2003;
use super::{SIGNIFICANT_REAL, SQRT_EPS};

/// Maximum outer iterations of the equilibrium search (OpenSim: 20).
pub const EQUILIBRIUM_MAX_ITERATIONS: u32 = 20;

/// Outcome of [`Thelen2003::equilibrate`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Equilibrium {
    /// Equilibrium fibre length (m): the value to store in the `fiber_length` state.
    pub fiber_length_m: f64,
    /// Tendon length at that fibre length (m).
    pub tendon_length_m: f64,
    /// Tendon force f_T F_iso (N) (the actuation).
    pub tendon_force_n: f64,
    /// Passive fibre force f_PE F_iso (N).
    pub passive_fiber_force_n: f64,
    /// Force-velocity multiplier of the last velocity update.
    pub force_velocity_multiplier: f64,
    /// Final force residual F_M cos φ - F_T (N).
    pub residual_n: f64,
    /// Outer iterations used.
    pub iterations: u32,
    /// Warning: the search did not converge but ended at l_M,min, which is used (OpenSim logs a
    /// warning and carries on).
    pub at_minimum_fiber_length: bool,
}

/// Failure of the equilibrium search.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// OpenSim's MuscleCannotEquilibrate.
    #[error(
        "{muscle_model} fibre equilibrium: expected |force residual| < {tolerance_n} N within {iterations} \
         iterations, found {residual_n} N at fibre length {fiber_length_m} m (path length {path_length_m} m)"
    )]
    CannotEquilibrate {
        /// The muscle model (OpenSim class name).
        muscle_model: &'static str,
        /// Path length (m).
        path_length_m: f64,
        /// Last fibre length (m).
        fiber_length_m: f64,
        /// Last residual (N).
        residual_n: f64,
        /// Tolerance (N).
        tolerance_n: f64,
        /// Iterations used.
        iterations: u32,
    },
    /// The force-velocity inverse inside the velocity update failed.
    #[error("Thelen2003 fibre equilibrium: {0}")]
    ForceVelocity(#[from] FvInverseError),
}

// working variables of the search, mirroring OpenSim's locals
struct Search<'a> {
    m: &'a Thelen2003,
    ma: f64,
    path_length_m: f64,
    path_speed: f64,
    tol: f64,
    l_m: f64,
    cos_phi: f64,
    sin_phi: f64,
    l_t: f64,
    l_norm: f64,
    t_norm: f64,
    f_t: f64,
    df_t: f64,
    f_al: f64,
    df_al: f64,
    f_pe: f64,
    df_pe: f64,
    f_v: f64,
    f_m_n: f64,
    ferr: f64,
    dfmat_dlce: f64,
    dfmat_dlceat: f64,
    dft_dtl: f64,
    dft_dlce: f64,
}

impl Search<'_> {
    fn position(&mut self) {
        let p = &self.m.p;
        let pen = self.m.pennation(self.l_m);
        self.cos_phi = pen.cos;
        self.sin_phi = pen.sin;
        self.l_t = self.path_length_m - self.l_m * self.cos_phi;
        self.l_norm = self.l_m / p.optimal_fiber_length_m;
        self.t_norm = self.l_t / p.tendon_slack_length_m;
    }

    fn multipliers(&mut self) {
        (self.f_t, self.df_t) = self.m.tendon_force_length_with_derivative(self.t_norm - 1.0);
        self.f_al = self.m.active_force_length(self.l_norm);
        self.df_al = self.m.active_force_length_derivative_from(self.l_norm, self.f_al);
        (self.f_pe, self.df_pe) = self.m.passive_force_length_with_derivative(self.l_norm);
    }

    fn err(&mut self) {
        let f_iso = self.m.p.max_isometric_force_n;
        self.f_m_n = (self.ma * self.f_al * self.f_v + self.f_pe) * f_iso;
        self.ferr = self.f_m_n * self.cos_phi - self.f_t * f_iso;
    }

    fn partials(&mut self) {
        let p = &self.m.p;
        let f_iso = p.max_isometric_force_n;
        let h = self.m.height_m;
        let l = self.l_m;
        let dfm_dlce = ((self.ma * self.f_v) * self.df_al + self.df_pe) * f_iso / p.optimal_fiber_length_m;
        // pennation terms vanish for a non-pennate fibre (and would be 0/0 at l_M = l_M,min = 0)
        let (dcos_dlce, dphi_dlce) = if h != 0.0 {
            let w = h / l;
            (h * h / (l * l * l * (1.0 - h * h / (l * l)).sqrt()), -h / (l * l * (1.0 - w * w).sqrt()))
        } else {
            (0.0, 0.0)
        };
        self.dfmat_dlce = dfm_dlce * self.cos_phi + self.f_m_n * dcos_dlce;
        self.dfmat_dlceat = self.dfmat_dlce * self.cos_phi;
        self.dft_dtl = self.df_t * f_iso / p.tendon_slack_length_m;
        self.dft_dlce = self.df_t * (f_iso / p.tendon_slack_length_m) * (-self.cos_phi + l * self.sin_phi * dphi_dlce);
    }

    fn velocity(&mut self) -> Result<(), FvInverseError> {
        let p = &self.m.p;
        let denom = self.dfmat_dlceat + self.dft_dtl;
        let dtl = if denom.abs() > SIGNIFICANT_REAL && self.l_t > p.tendon_slack_length_m {
            self.dfmat_dlceat / denom * self.path_speed
        } else {
            self.path_speed
        };
        let dlce = (self.path_speed - dtl) * self.cos_phi;
        let dlce_n = dlce / (p.max_contraction_velocity * p.optimal_fiber_length_m);
        self.f_v = self.m.calc_fv_inv(self.ma, self.f_al, dlce_n, self.tol, 100)?.force_velocity_multiplier;
        Ok(())
    }
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Thelen2003 {
    /// Initial fibre equilibrium (spec §7, OpenSim computeInitialFiberEquilibrium) at path
    /// length `path_length_m`, lengthening speed `path_speed_m_per_s` and activation
    /// `activation` (clamped to [a_min, 1] first). Tolerance max(1e-8 F_iso, 10 SignificantReal)
    /// N, at most 20 outer iterations with step halving. If it does not converge but ends at
    /// l_M,min, l_M,min is returned with `at_minimum_fiber_length` set; otherwise an error.
    pub fn equilibrate(
        &self,
        path_length_m: f64,
        path_speed_m_per_s: f64,
        activation: f64,
    ) -> Result<Equilibrium, EquilibriumError> {
        let p = &self.p;
        let f_iso = p.max_isometric_force_n;
        let tol = self.equilibrium_tolerance_n;
        let l_min = self.min_fiber_length_m;
        let mut s = Search {
            m: self,
            ma: self.clamp_activation(activation),
            path_length_m,
            path_speed: path_speed_m_per_s,
            tol,
            l_m: self.fiber_length_from_tendon_length(path_length_m, 1.01 * p.tendon_slack_length_m),
            cos_phi: 1.0,
            sin_phi: 0.0,
            l_t: 0.0,
            l_norm: 0.0,
            t_norm: 0.0,
            f_t: 0.0,
            df_t: 0.0,
            f_al: 0.0,
            df_al: 0.0,
            f_pe: 0.0,
            df_pe: 0.0,
            f_v: 1.0,
            f_m_n: 0.0,
            ferr: 0.0,
            dfmat_dlce: 0.0,
            dfmat_dlceat: 0.0,
            dft_dtl: 0.0,
            dft_dlce: 0.0,
        };

        s.position();
        s.multipliers();
        s.partials();
        s.velocity()?;
        s.err();
        s.partials();

        let mut ferr_prev = s.ferr;
        let mut l_prev = s.l_m;
        let mut iter = 0u32;
        while s.ferr.abs() > tol && iter < EQUILIBRIUM_MAX_ITERATIONS {
            let slope = s.dfmat_dlce - s.dft_dlce;
            let mut h_step = 1.0f64;
            // step halving until the residual decreases (runs at least once)
            while s.ferr.abs() >= ferr_prev.abs() {
                let delta = -h_step * ferr_prev / slope;
                if delta.abs() > SIGNIFICANT_REAL {
                    s.l_m = l_prev + delta;
                } else {
                    s.l_m = l_prev - sign(delta) * SQRT_EPS;
                    h_step = 0.0;
                }
                if s.l_m < l_min {
                    s.l_m = l_min;
                }
                s.position();
                s.multipliers();
                s.err();
                if h_step <= SQRT_EPS {
                    break;
                }
                h_step *= 0.5;
            }
            ferr_prev = s.ferr;
            l_prev = s.l_m;
            s.partials();
            s.velocity()?;
            iter += 1;
        }

        let mut at_min = false;
        if s.ferr.abs() < tol {
            // converged
        } else if s.l_m <= l_min {
            s.l_m = l_min;
            s.position();
            s.multipliers();
            at_min = true;
        } else {
            return Err(EquilibriumError::CannotEquilibrate {
                muscle_model: "Thelen2003Muscle",
                path_length_m,
                fiber_length_m: s.l_m,
                residual_n: s.ferr,
                tolerance_n: tol,
                iterations: iter,
            });
        }
        Ok(Equilibrium {
            fiber_length_m: s.l_m,
            tendon_length_m: s.l_t,
            tendon_force_n: s.f_t * f_iso,
            passive_fiber_force_n: s.f_pe * f_iso,
            force_velocity_multiplier: s.f_v,
            residual_n: s.ferr,
            iterations: iter,
            at_minimum_fiber_length: at_min,
        })
    }
}
