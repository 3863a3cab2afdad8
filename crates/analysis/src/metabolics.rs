//! Umberger 2010 muscle metabolics, exactly as OpenSim 4.6's `Umberger2010MuscleMetabolicsProbe`
//! (spec metabolics-umberger.md), as pure functions of per-muscle scalars.
//!
//! Model: Umberger, Gerritsen & Martin 2003, CMBBE 6:99, doi:10.1080/1025584031000091678;
//! Umberger 2010, J R Soc Interface 7:1329, doi:10.1098/rsif.2010.0084; OpenSim's options from
//! Uchida et al. 2016, PLoS ONE 11:e0150378, doi:10.1371/journal.pone.0150378 (forbid negative
//! total power) and Bhargava et al. 2004, J Biomech 37:81, doi:10.1016/S0021-9290(03)00239-2
//! (excitation-dependent fibre recruitment).
//!
//! Whole-body rate `Ė = Ḃ + Σ_muscles m·(ḣ_AM + ḣ_SL + ẇ)` in W: [`basal_rate_w`] plus the
//! `total_w` of [`muscle_rates`] for each muscle ([`whole_body_rate_w`]).
//!
//! The reference's component columns (`*_activation_maintenance_rate`, `*_shortening_rate`,
//! `*_mechanical_work_rate`, `*_basal_rate`) come from probes with only that term on and both
//! clamps (forbid negative total, minimum heat) off; [`raw_components`] computes exactly that
//! through [`UmbergerSettings::only`].

/// Probe properties (`Umberger2010MuscleMetabolicsProbe`); `Default` is OpenSim 4.6's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UmbergerSettings {
    /// Include activation and maintenance heat ḣ_AM (default true).
    pub activation_maintenance_rate_on: bool,
    /// Include shortening/lengthening heat ḣ_SL (default true).
    pub shortening_rate_on: bool,
    /// Include the basal rate Ḃ (default true).
    pub basal_rate_on: bool,
    /// Include the mechanical work rate ẇ (default true).
    pub mechanical_work_rate_on: bool,
    /// Floor each muscle's heat rate ḣ_AM + ḣ_SL at 1 W/kg when both heat terms are on
    /// (default true).
    pub enforce_minimum_heat_rate_per_muscle: bool,
    /// Aerobic factor S (default 1.5; 1.0 for anaerobic).
    pub aerobic_factor: f64,
    /// Basal coefficient c in `Ḃ = c·M^e`, W/kg (default 1.2).
    pub basal_coefficient: f64,
    /// Basal exponent e (default 1.0).
    pub basal_exponent: f64,
    /// Factor k scaling excitation, activation and active fibre force (default 1.0).
    pub muscle_effort_scaling_factor: f64,
    /// Bhargava's excitation-dependent slow-twitch recruitment (default true); false uses the
    /// constant `ratio_slow_twitch_fibers`.
    pub use_bhargava_recruitment_model: bool,
    /// Include negative fibre work in ẇ and use α_L = 4 α_ST (default true); false drops
    /// negative work and uses α_L = 0.3 α_ST.
    pub include_negative_mechanical_work: bool,
    /// Raise ḣ_SL so that a muscle's ḣ_AM + ḣ_SL + ẇ is never negative (default true).
    pub forbid_negative_total_power: bool,
}

impl Default for UmbergerSettings {
    fn default() -> Self {
        Self {
            activation_maintenance_rate_on: true,
            shortening_rate_on: true,
            basal_rate_on: true,
            mechanical_work_rate_on: true,
            enforce_minimum_heat_rate_per_muscle: true,
            aerobic_factor: 1.5,
            basal_coefficient: 1.2,
            basal_exponent: 1.0,
            muscle_effort_scaling_factor: 1.0,
            use_bhargava_recruitment_model: true,
            include_negative_mechanical_work: true,
            forbid_negative_total_power: true,
        }
    }
}

/// One term of the metabolic rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MetabolicTerm {
    /// Activation and maintenance heat ḣ_AM.
    ActivationMaintenance,
    /// Shortening/lengthening heat ḣ_SL.
    Shortening,
    /// Basal rate Ḃ.
    Basal,
    /// Mechanical work rate ẇ.
    MechanicalWork,
}

impl UmbergerSettings {
    /// Sets one option by its OpenSim property name (`aerobic_factor`, `basal_coefficient`,
    /// `basal_exponent`, `muscle_effort_scaling_factor`, and the booleans
    /// `activation_maintenance_rate_on`, `shortening_rate_on`, `basal_rate_on`,
    /// `mechanical_work_rate_on`, `enforce_minimum_heat_rate_per_muscle`,
    /// `use_Bhargava_recruitment_model`, `include_negative_mechanical_work`,
    /// `forbid_negative_total_power`). The error says what is allowed.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        let flag = |v: &str| match v {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err(format!("metabolics option `{key}`: expected true or false, found `{v}`")),
        };
        let number = |v: &str| -> Result<f64, String> {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0)
                .ok_or_else(|| format!("metabolics option `{key}`: expected a finite number >= 0, found `{v}`"))
        };
        match key {
            "activation_maintenance_rate_on" => self.activation_maintenance_rate_on = flag(value)?,
            "shortening_rate_on" => self.shortening_rate_on = flag(value)?,
            "basal_rate_on" => self.basal_rate_on = flag(value)?,
            "mechanical_work_rate_on" => self.mechanical_work_rate_on = flag(value)?,
            "enforce_minimum_heat_rate_per_muscle" => self.enforce_minimum_heat_rate_per_muscle = flag(value)?,
            "use_Bhargava_recruitment_model" | "use_bhargava_recruitment_model" => {
                self.use_bhargava_recruitment_model = flag(value)?
            }
            "include_negative_mechanical_work" => self.include_negative_mechanical_work = flag(value)?,
            "forbid_negative_total_power" => self.forbid_negative_total_power = flag(value)?,
            "aerobic_factor" => self.aerobic_factor = number(value)?,
            "basal_coefficient" => self.basal_coefficient = number(value)?,
            "basal_exponent" => self.basal_exponent = number(value)?,
            "muscle_effort_scaling_factor" => self.muscle_effort_scaling_factor = number(value)?,
            _ => {
                return Err(format!(
                    "unknown metabolics option `{key}` (options: activation_maintenance_rate_on, shortening_rate_on, \
                     basal_rate_on, mechanical_work_rate_on, enforce_minimum_heat_rate_per_muscle, \
                     use_Bhargava_recruitment_model, include_negative_mechanical_work, forbid_negative_total_power, \
                     aerobic_factor, basal_coefficient, basal_exponent, muscle_effort_scaling_factor, and per muscle \
                     specific_tension, density, ratio_slow_twitch_fibers, provided_muscle_mass)"
                ));
            }
        }
        Ok(())
    }

    /// These settings with only `term` on and both clamps (forbid negative total power,
    /// minimum heat rate) off, every other property kept: how the reference's component
    /// columns were made.
    pub fn only(&self, term: MetabolicTerm) -> Self {
        Self {
            activation_maintenance_rate_on: term == MetabolicTerm::ActivationMaintenance,
            shortening_rate_on: term == MetabolicTerm::Shortening,
            basal_rate_on: term == MetabolicTerm::Basal,
            mechanical_work_rate_on: term == MetabolicTerm::MechanicalWork,
            enforce_minimum_heat_rate_per_muscle: false,
            forbid_negative_total_power: false,
            ..*self
        }
    }
}

/// Per-muscle parameters (`Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter`);
/// `Default` is OpenSim's: σ = 0.25 MPa, ρ = 1059.7 kg/m³, r0 = 0.5, mass from the muscle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UmbergerMuscleParams {
    /// Specific tension σ, Pa.
    pub specific_tension_pa: f64,
    /// Muscle density ρ, kg/m³.
    pub density_kg_per_m3: f64,
    /// Fraction r0 of slow-twitch fibres, 0..1.
    pub ratio_slow_twitch_fibers: f64,
    /// `Some(m)` for `use_provided_muscle_mass = true` with `provided_muscle_mass = m`, kg.
    pub provided_muscle_mass_kg: Option<f64>,
}

impl Default for UmbergerMuscleParams {
    fn default() -> Self {
        Self {
            specific_tension_pa: 0.25e6,
            density_kg_per_m3: 1059.7,
            ratio_slow_twitch_fibers: 0.5,
            provided_muscle_mass_kg: None,
        }
    }
}

impl UmbergerMuscleParams {
    /// Sets one per-muscle property by its OpenSim name: `specific_tension` (Pa), `density`
    /// (kg/m³), `ratio_slow_twitch_fibers` (0..1), `provided_muscle_mass` (kg; also turns on
    /// `use_provided_muscle_mass`). The error says what is allowed.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        let v: f64 = value.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0).ok_or_else(|| {
            format!("muscle metabolics option `{key}`: expected a finite number > 0, found `{value}`")
        })?;
        match key {
            "specific_tension" => self.specific_tension_pa = v,
            "density" => self.density_kg_per_m3 = v,
            "ratio_slow_twitch_fibers" if v <= 1.0 => self.ratio_slow_twitch_fibers = v,
            "ratio_slow_twitch_fibers" => return Err(format!("`ratio_slow_twitch_fibers`: expected 0..1, found {v}")),
            "provided_muscle_mass" => self.provided_muscle_mass_kg = Some(v),
            _ => {
                return Err(format!(
                    "unknown muscle metabolics option `{key}` (options: specific_tension, density, \
                     ratio_slow_twitch_fibers, provided_muscle_mass)"
                ));
            }
        }
        Ok(())
    }

    /// Muscle mass m, kg: the provided mass if any, else `(F_iso/σ)·ρ·l_opt`.
    pub fn muscle_mass_kg(&self, max_isometric_force_n: f64, optimal_fiber_length_m: f64) -> f64 {
        match self.provided_muscle_mass_kg {
            Some(m) => m,
            None => max_isometric_force_n / self.specific_tension_pa * self.density_kg_per_m3 * optimal_fiber_length_m,
        }
    }
}

/// The muscle quantities the rates depend on, at one state, before effort scaling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetabolicInputs {
    /// Excitation (control) u.
    pub excitation: f64,
    /// Activation a (the clamped activation for Thelen2003Muscle).
    pub activation: f64,
    /// Active fibre force `a·f_AL·f_V·F_iso` F_CE, N (along the fibre).
    pub active_fiber_force_n: f64,
    /// Normalised fibre length `l_M / l_opt`.
    pub normalized_fiber_length: f64,
    /// Fibre velocity `dl_M/dt` v_CE, m/s (positive = lengthening).
    pub fiber_velocity_m_per_s: f64,
    /// Optimal fibre length l_opt, m.
    pub optimal_fiber_length_m: f64,
    /// Active force-length multiplier f_AL(l̃).
    pub active_force_length_multiplier: f64,
    /// Maximum contraction velocity v_max, optimal fibre lengths per second.
    pub max_contraction_velocity: f64,
}

/// One muscle's metabolic rates.
///
/// The three components are the rates as they enter `total_w`: after the forbid-negative-total
/// correction and the 1 W/kg heat floor (both folded into `shortening_w_per_kg`), and 0 when
/// the term's flag is off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleMetabolicRates {
    /// Activation and maintenance heat rate ḣ_AM, W/kg.
    pub activation_maintenance_w_per_kg: f64,
    /// Shortening/lengthening heat rate ḣ_SL, W/kg.
    pub shortening_w_per_kg: f64,
    /// Mechanical work rate ẇ, W/kg.
    pub mechanical_work_w_per_kg: f64,
    /// Muscle total `Ė_m = m·(H + ẇ)`, W, with the flags and clamps of the settings.
    pub total_w: f64,
    /// Muscle mass m used, kg.
    pub mass_kg: f64,
}

/// Raw per-muscle components in W (mass times each term alone, clamps off), the reference's
/// `<muscle>_activation_maintenance_rate`, `_shortening_rate` and `_mechanical_work_rate`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawMetabolicComponents {
    /// `m·ḣ_AM`, W.
    pub activation_maintenance_w: f64,
    /// `m·ḣ_SL`, W.
    pub shortening_w: f64,
    /// `m·ẇ`, W.
    pub mechanical_work_w: f64,
}

/// Basal rate `Ḃ = c·M^e`, W, or 0 if `basal_rate_on` is false; `body_mass_kg` is the whole
/// model's mass.
pub fn basal_rate_w(settings: &UmbergerSettings, body_mass_kg: f64) -> f64 {
    if settings.basal_rate_on { settings.basal_coefficient * body_mass_kg.powf(settings.basal_exponent) } else { 0.0 }
}

/// Whole-body rate `Ḃ + Σ Ė_m`, W.
pub fn whole_body_rate_w(settings: &UmbergerSettings, body_mass_kg: f64, muscles: &[MuscleMetabolicRates]) -> f64 {
    muscles.iter().fold(basal_rate_w(settings, body_mass_kg), |acc, m| acc + m.total_w)
}

/// Fraction r of slow-twitch fibres recruited at (scaled) excitation u.
pub fn slow_twitch_fraction(settings: &UmbergerSettings, r0: f64, excitation: f64) -> f64 {
    if settings.use_bhargava_recruitment_model {
        // Bhargava 2004: sinusoidal slow, cosine fast recruitment
        if excitation == 0.0 {
            1.0
        } else {
            let half_pi_u = std::f64::consts::FRAC_PI_2 * excitation;
            let us = r0 * half_pi_u.sin();
            let uf = (1.0 - r0) * (1.0 - half_pi_u.cos());
            us / (us + uf)
        }
    } else {
        r0
    }
}

/// One muscle's rates (spec §2-§3), `mass_kg` from [`UmbergerMuscleParams::muscle_mass_kg`].
///
/// The effort factor k multiplies excitation, activation and active fibre force here.
pub fn muscle_rates(
    settings: &UmbergerSettings,
    params: &UmbergerMuscleParams,
    mass_kg: f64,
    inputs: &MetabolicInputs,
) -> MuscleMetabolicRates {
    let s = settings;
    let k = s.muscle_effort_scaling_factor;
    let a = k * inputs.activation;
    let u = k * inputs.excitation;
    let f_ce = k * inputs.active_fiber_force_n;
    let l_norm = inputs.normalized_fiber_length;
    let v_ce = inputs.fiber_velocity_m_per_s;
    // in optimal fibre lengths per second, not divided by v_max
    let v_norm = v_ce / inputs.optimal_fiber_length_m;
    let f_al = inputs.active_force_length_multiplier;
    let aer = s.aerobic_factor;

    let big_a = if u > a { u } else { (u + a) / 2.0 };
    let r = slow_twitch_fraction(s, params.ratio_slow_twitch_fibers, u);

    // activation and maintenance heat
    let mut am = 0.0;
    if s.activation_maintenance_rate_on || s.forbid_negative_total_power {
        let h0 = 128.0 * (1.0 - r) + 25.0;
        am = if l_norm <= 1.0 {
            aer * big_a.powf(0.6) * h0
        } else {
            aer * big_a.powf(0.6) * (0.4 * h0 + 0.6 * h0 * f_al)
        };
    }

    // shortening/lengthening heat
    let mut sl = 0.0;
    if s.shortening_rate_on || s.forbid_negative_total_power {
        let vmax_ft = inputs.max_contraction_velocity;
        let vmax_st = inputs.max_contraction_velocity / 2.5;
        let alpha_ft = 153.0 / vmax_ft;
        let alpha_st = 100.0 / vmax_st;
        let alpha_l = if s.include_negative_mechanical_work { 4.0 * alpha_st } else { 0.3 * alpha_st };
        sl = if v_norm <= 0.0 {
            // the 100 W/kg cap is on the slow-twitch term only
            let s_st = (-alpha_st * v_norm).min(100.0);
            let s_ft = alpha_ft * v_norm * (1.0 - r);
            aer * big_a.powi(2) * (s_st * r - s_ft)
        } else {
            aer * big_a * alpha_l * v_norm
        };
        if l_norm > 1.0 {
            sl *= f_al;
        }
    }

    // mechanical work of the contractile element
    let mut w = 0.0;
    if s.mechanical_work_rate_on || s.forbid_negative_total_power {
        let f = f_ce.max(0.0);
        if s.include_negative_mechanical_work || v_ce <= 0.0 {
            w = -f * v_ce;
        }
        w /= mass_kg;
    }

    // Uchida 2016: no negative total, before the heat floor
    if s.forbid_negative_total_power && am + sl + w < 0.0 {
        sl -= am + sl + w;
    }

    let am_in = if s.activation_maintenance_rate_on { am } else { 0.0 };
    let mut sl_in = if s.shortening_rate_on { sl } else { 0.0 };
    let w_in = if s.mechanical_work_rate_on { w } else { 0.0 };

    // Umberger 2003 p. 104: at least 1 W/kg of heat per muscle
    let mut heat = am_in + sl_in;
    if s.enforce_minimum_heat_rate_per_muscle && s.activation_maintenance_rate_on && s.shortening_rate_on && heat < 1.0
    {
        heat = 1.0;
        sl_in = 1.0 - am_in;
    }

    MuscleMetabolicRates {
        activation_maintenance_w_per_kg: am_in,
        shortening_w_per_kg: sl_in,
        mechanical_work_w_per_kg: w_in,
        total_w: mass_kg * (heat + w_in),
        mass_kg,
    }
}

/// The raw components of one muscle, W, exactly as the reference's component columns: each is
/// `muscle_rates(settings.only(term), ..).total_w`.
pub fn raw_components(
    settings: &UmbergerSettings,
    params: &UmbergerMuscleParams,
    mass_kg: f64,
    inputs: &MetabolicInputs,
) -> RawMetabolicComponents {
    let part = |term| muscle_rates(&settings.only(term), params, mass_kg, inputs).total_w;
    RawMetabolicComponents {
        activation_maintenance_w: part(MetabolicTerm::ActivationMaintenance),
        shortening_w: part(MetabolicTerm::Shortening),
        mechanical_work_w: part(MetabolicTerm::MechanicalWork),
    }
}

impl MetabolicInputs {
    /// The inputs of `muscle` from its evaluated state `state` (after the dynamics stage) and its
    /// `excitation`, for either muscle model: the clamped activation, the active fibre force
    /// `a f_AL f_V F_iso` (without Millard's damping force), `l_M/l_opt`, `dl_M/dt` and f_AL
    /// (spec metabolics-umberger.md; millard2012-muscle.md §11).
    pub fn from_muscle(muscle: &exo_msk::model::Muscle, state: &exo_msk::muscle::MuscleState, excitation: f64) -> Self {
        let p = muscle.model.params();
        Self {
            excitation,
            activation: state.activation,
            active_fiber_force_n: state.active_fiber_force_n,
            normalized_fiber_length: state.normalized_fiber_length,
            fiber_velocity_m_per_s: state.fiber_velocity_m_per_s,
            optimal_fiber_length_m: p.optimal_fiber_length_m,
            active_force_length_multiplier: state.active_force_length_multiplier,
            max_contraction_velocity: p.max_contraction_velocity,
        }
    }
}

/// A model's Umberger2010MuscleMetabolicsProbe as the settings and per-muscle parameters of
/// this module: what OpenSim computes for that probe.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelMetabolics {
    /// The probe's name (`"default"` for [`ModelMetabolics::defaults`]).
    pub name: String,
    /// Its settings.
    pub settings: UmbergerSettings,
    /// By muscle id: the muscle's parameters, or `None` if the probe does not list it (then it
    /// contributes nothing).
    pub muscles: Vec<Option<UmbergerMuscleParams>>,
    /// The listed muscles in the probe's set order (the order of its outputs).
    pub listed: Vec<exo_msk::ids::MuscleId>,
}

impl ModelMetabolics {
    /// OpenSim 4.6's defaults with every muscle listed at default parameters.
    pub fn defaults(model: &exo_msk::Model) -> Self {
        Self {
            name: "default".into(),
            settings: UmbergerSettings::default(),
            muscles: vec![Some(UmbergerMuscleParams::default()); model.n_muscles()],
            listed: (0..model.n_muscles()).map(exo_msk::ids::MuscleId::from_index).collect(),
        }
    }

    /// The settings and parameters of one of the model's probes.
    pub fn from_probe(model: &exo_msk::Model, probe: &exo_msk::probe::UmbergerProbe) -> Self {
        let settings = UmbergerSettings {
            activation_maintenance_rate_on: probe.activation_maintenance_rate_on,
            shortening_rate_on: probe.shortening_rate_on,
            basal_rate_on: probe.basal_rate_on,
            mechanical_work_rate_on: probe.mechanical_work_rate_on,
            enforce_minimum_heat_rate_per_muscle: probe.enforce_minimum_heat_rate_per_muscle,
            aerobic_factor: probe.aerobic_factor,
            basal_coefficient: probe.basal_coefficient,
            basal_exponent: probe.basal_exponent,
            muscle_effort_scaling_factor: probe.muscle_effort_scaling_factor,
            use_bhargava_recruitment_model: probe.use_bhargava_recruitment_model,
            include_negative_mechanical_work: probe.include_negative_mechanical_work,
            forbid_negative_total_power: probe.forbid_negative_total_power,
        };
        let mut muscles = vec![None; model.n_muscles()];
        for m in &probe.muscles {
            muscles[m.muscle.index()] = Some(UmbergerMuscleParams {
                specific_tension_pa: m.specific_tension_pa,
                density_kg_per_m3: m.density_kg_per_m3,
                ratio_slow_twitch_fibers: m.ratio_slow_twitch_fibers,
                provided_muscle_mass_kg: m.provided_muscle_mass_kg,
            });
        }
        Self { name: probe.name.clone(), settings, muscles, listed: probe.muscles.iter().map(|m| m.muscle).collect() }
    }

    /// The model's first enabled Umberger probe, if it has one.
    pub fn from_model(model: &exo_msk::Model) -> Option<Self> {
        model.metabolics_probes.iter().find(|p| p.enabled).map(|p| Self::from_probe(model, p))
    }

    /// OpenSim's probe outputs at one evaluated state: `[total, basal, each listed muscle's
    /// total in set order]` in W (the probe's value when `report_total_metabolics_only` is
    /// false; the first entry alone when it is true). `excitations` by actuator slot.
    pub fn rates_w(
        &self,
        model: &exo_msk::Model,
        states: &[exo_msk::muscle::MuscleState],
        excitations: &[f64],
        out: &mut Vec<f64>,
    ) {
        out.clear();
        let basal = basal_rate_w(&self.settings, model.total_mass_kg());
        out.push(basal);
        out.push(basal);
        for &id in &self.listed {
            let m = id.index();
            if let Some(params) = &self.muscles[m] {
                let muscle = &model.muscles[m];
                let p = muscle.model.params();
                let mass = params.muscle_mass_kg(p.max_isometric_force_n, p.optimal_fiber_length_m);
                let inputs = MetabolicInputs::from_muscle(muscle, &states[m], excitations[muscle.actuator.index()]);
                let w = muscle_rates(&self.settings, params, mass, &inputs).total_w;
                out[0] += w;
                out.push(w);
            }
        }
    }
}
