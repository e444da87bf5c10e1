//! Model parameters (docs/model.md §2): one validated struct, the `pogox` preset,
//! TOML files and single `key=value` overrides.
//!
//! Every key is listed once, in [`KEYS`]; that table drives the
//! unknown-key message, the comments of [`Params::to_toml`] and the order in
//! which [`Params::validate`] checks the fields. Values reach the struct by a
//! single path, [`Params::set_value`], whether they come from a file
//! ([`Params::from_toml_str`], [`Params::from_file`]) or from the command line
//! ([`Params::apply_set`]). [`Params::resolve`] chains them for the CLI:
//!
//! ```text
//! pogox preset → keys of the file, if any → each --set key=value, in order → validate
//! ```

use std::path::PathBuf;

use crate::controller::swing::{Bezier, Swing};
use crate::integrate::Method;
use crate::ErrorClass;

mod keys;
mod rules;
mod source;

pub(crate) use keys::short;
use keys::{describe, key_list};
pub use keys::{parse_angle, ParamInfo, KEYS};

/// Every parameter of the energy-controlled damped SLIP, in SI units, and
/// those of the rigid-body plant (`foot_mass` to `stance_attitude`, read by
/// [`RigidParams::from_slip`](crate::rigid::RigidParams::from_slip) only: the
/// SLIP, its map, orbits and tables do not depend on them).
///
/// Build one with [`Params::pogox`] and change fields, then call
/// [`Params::validate`]; everything downstream assumes a validated struct.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Mass `m` (kg). Must be > 0.
    pub m: f64,
    /// Gravity `g` (m/s²). Must be > 0.
    pub g: f64,
    /// Leg stiffness `k` (N/m). Must be > 0.
    pub k: f64,
    /// Leg damping `d` (N·s/m). Must be ≥ 0.
    pub d: f64,
    /// Leg rest length `l0`, CoM to foot (m). Must be > 0.
    pub l0: f64,
    /// Leg stroke limit `s_max` (m): the largest compression the hollow
    /// support allows. Must be in (0, l0].
    pub s_max: f64,
    /// Minimum total thrust `F_min` (N). Must be ≥ 0 and < m g (so the
    /// equivalent gravity `g_e = g − F_min/m` is positive).
    pub f_min: f64,
    /// Maximum total thrust `F_max` (N). Must be ≥ `F_min`.
    pub f_max: f64,
    /// CLF convergence rate `γ` (1/s). Must be > 0.
    pub gamma: f64,
    /// CLF-QP smoothing weight `p` (J²·s⁻²·N⁻²). Must be ≥ 0.
    pub p: f64,
    /// Neutral leg angle at apex `θn` (rad), from the vertical, positive with
    /// the foot ahead. Must be in (−π/2, π/2).
    pub theta_n: f64,
    /// Ascent swing fraction `c_up` (-). Must be in (0, 1].
    pub c_up: f64,
    /// Descent swing fraction `c_down` (-). Must be in (0, 1].
    pub c_down: f64,
    /// Swing Bézier coefficients `β` (-). Must start at 0 and end at 1.
    pub bezier: Bezier,
    /// Swing mode.
    pub swing: Swing,
    /// The integrator's embedded pair (Dormand–Prince 5(4) by default).
    /// Each pair has its own default tolerances ([`Params::with_method`]).
    pub method: Method,
    /// Relative integration tolerance (-). Must be in `[1e-14, 1)`: below
    /// about 100 ulp no step can meet it.
    pub rtol: f64,
    /// Absolute integration tolerance (state units). Must be > 0.
    pub atol: f64,
    /// Rigid plant: foot mass `m_f` (kg), the lower, sliding part of the
    /// leg; the body is `m − m_f`. Must be > 0 (and < `m`, which the rigid
    /// model checks: a SLIP of any mass keeps the preset foot).
    pub foot_mass: f64,
    /// Rigid plant: the body's principal moment of inertia about its CoM,
    /// body x (roll) axis (kg·m²). Must be > 0, and the three moments must
    /// satisfy the triangle inequality (each at most the sum of the others).
    pub inertia_xx: f64,
    /// Rigid plant: principal moment about the body y (pitch) axis (kg·m²).
    /// Rules as `inertia_xx`.
    pub inertia_yy: f64,
    /// Rigid plant: principal moment about the body z (yaw) axis (kg·m²).
    /// Rules as `inertia_xx`.
    pub inertia_zz: f64,
    /// Rigid plant: arm length `L`, centre to rotor axis (m). Must be > 0.
    pub rotor_arm: f64,
    /// Rigid plant: least thrust of one rotor (N). Must be ≥ 0.
    pub rotor_min: f64,
    /// Rigid plant: greatest thrust of one rotor (N). Must be > `rotor_min`.
    pub rotor_max: f64,
    /// Rigid plant: yaw-moment coefficient `c_τ` (m), a rotor's drag torque
    /// per newton of thrust. Must be > 0.
    pub rotor_c_tau: f64,
    /// Rigid plant: attitude-loop rate (Hz). Must be > 0.
    pub attitude_rate: f64,
    /// Rigid plant: attitude-loop proportional gain `k_p` (1/s²). Must be ≥ 0.
    pub attitude_kp: f64,
    /// Rigid plant: attitude-loop rate gain `k_d` (1/s). Must be ≥ 0.
    pub attitude_kd: f64,
    /// Rigid plant: attitude-loop integral gain `k_i` (1/s³). Must be ≥ 0.
    pub attitude_ki: f64,
    /// Rigid plant: what the rotors do while the foot is on the ground.
    pub stance_attitude: StanceAttitude,
}

/// What the rigid plant's rotors do in stance (docs/model.md §12): the
/// contact sensor tells the flight controller the foot is down, so it may
/// choose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StanceAttitude {
    /// No differential thrust from touchdown to liftoff: the commanded total
    /// thrust, zero rotor torque, the attitude loop's integral frozen. The
    /// body pivots freely about the foot (the default).
    Free,
    /// The attitude loop keeps tracking the commanded attitude in stance.
    Track,
}

impl StanceAttitude {
    /// Every mode, in the order of the parameter's documentation.
    pub const ALL: [StanceAttitude; 2] = [StanceAttitude::Free, StanceAttitude::Track];

    /// The name used in parameter files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            StanceAttitude::Free => "free",
            StanceAttitude::Track => "track",
        }
    }
}

impl Params {
    /// The `pogox` preset of docs/model.md §2. The rigid plant's values are
    /// explained where they are used: the masses and the inertia estimate at
    /// [`RigidParams::from_slip`](crate::rigid::RigidParams::from_slip), the
    /// rotors at [`Airframe::pogox`](crate::rigid::airframe::Airframe::pogox),
    /// the attitude gains at
    /// [`AttitudeGains::pogox`](crate::rigid::AttitudeGains::pogox).
    pub const fn pogox() -> Params {
        Params {
            m: 2.5,
            g: 9.81,
            k: 4848.5,
            d: 15.0,
            l0: 0.35,
            s_max: 0.10,
            f_min: 15.25,
            f_max: 22.0,
            gamma: 50.0,
            p: 1e-4,
            theta_n: 0.0,
            c_up: 0.8,
            c_down: 0.8,
            bezier: Bezier::CUBIC,
            swing: Swing::Bezier,
            method: Method::Dp5,
            rtol: 1e-10,
            atol: 1e-12,
            foot_mass: 0.1,
            inertia_xx: 0.013,
            inertia_yy: 0.013,
            inertia_zz: 0.010,
            rotor_arm: 0.165,
            rotor_min: 0.0,
            rotor_max: 10.0,
            rotor_c_tau: 0.016,
            attitude_rate: 1000.0,
            attitude_kp: 1875.0,
            attitude_kd: 75.0,
            attitude_ki: 15625.0,
            stance_attitude: StanceAttitude::Free,
        }
    }

    /// The same parameters integrated with `method`. A tolerance that holds
    /// the current method's default ([`Method::default_tolerances`]) takes
    /// the new method's; one set to anything else is kept. So in a file or a
    /// series of `--set`, `method` may come before or after `rtol`, and an
    /// explicit `rtol` wins — unless it was set, before `method`, to exactly
    /// the old method's default.
    pub fn with_method(self, method: Method) -> Params {
        let (rtol0, atol0) = self.method.default_tolerances();
        let (rtol1, atol1) = method.default_tolerances();
        Params {
            method,
            rtol: if self.rtol == rtol0 { rtol1 } else { self.rtol },
            atol: if self.atol == atol0 { atol1 } else { self.atol },
            ..self
        }
    }

    /// The integrator's options for these parameters: the pair and the
    /// tolerances, the other limits at their defaults.
    pub fn integrator_options(&self) -> crate::integrate::Options {
        crate::integrate::Options {
            method: self.method,
            ..crate::integrate::Options::new(self.rtol, self.atol)
        }
    }

    /// Equivalent gravity `g_e = g − F_min/m` (m/s²) (paper, Remark 1).
    pub fn g_e(&self) -> f64 {
        self.g - self.f_min / self.m
    }

    /// Thrust-to-weight ratio `F_max/(m g)` (-).
    pub fn twr(&self) -> f64 {
        self.f_max / (self.m * self.g)
    }

    /// The embedded controller's constants for this model: planar, 200 Hz,
    /// `u_max = 0.35` rad, yaw 0 (change the fields for other choices).
    pub fn controller(&self) -> crate::controller::Config {
        crate::controller::Config {
            m: self.m,
            g: self.g,
            l0: self.l0,
            k: self.k,
            d: self.d,
            f_min: self.f_min,
            f_max: self.f_max,
            gamma: self.gamma,
            p: self.p,
            theta_n: self.theta_n,
            c_up: self.c_up,
            c_down: self.c_down,
            bezier: self.bezier,
            swing: self.swing,
            u_max: crate::controller::Config::U_MAX,
            rate_hz: crate::controller::Config::RATE_HZ,
            yaw: 0.0,
            lateral: false,
            bias_correction: false,
        }
    }

    /// Stance half-period of the undamped spring `T_s = π sqrt(m/k)` (s).
    pub fn stance_time(&self) -> f64 {
        core::f64::consts::PI * (self.m / self.k).sqrt()
    }

    /// True when the model conserves energy, so that its orbit equations are
    /// dependent: no damping and a constant thrust (`F_min = F_max`) that is
    /// zero or keeps a fixed direction in flight (a held leg); in stance the
    /// thrust acts along the leg, a central force.
    pub fn is_conservative(&self) -> bool {
        self.d == 0.0
            && self.f_min == self.f_max
            && (self.f_max == 0.0 || self.swing == Swing::Hold)
    }
}

/// The keys of the three principal moments, in axis order.
const KEYS_INERTIA: [&str; 3] = ["inertia_xx", "inertia_yy", "inertia_zz"];

/// The tightest relative tolerance accepted (about 100 ulp of 1).
pub const RTOL_MIN: f64 = 1e-14;
/// Loosest relative tolerance: at `1e-6` the map's `A` is right to about
/// 3e-5 and the orbit's energy balance holds to 4e-6 of the thrust work;
/// at `1e-4` they are off by 4e-4 (measured at 1.1 m / 0.5 m/s).
pub const RTOL_MAX: f64 = 1e-6;
/// Smallest absolute tolerance (state units): below it `1/(atol + rtol |y|)`
/// overflows for a component at zero.
pub const ATOL_MIN: f64 = 1e-20;
/// Largest absolute tolerance (state units), as [`RTOL_MAX`].
pub const ATOL_MAX: f64 = 1e-6;

impl Default for Params {
    fn default() -> Self {
        Params::pogox()
    }
}

/// Why a parameter set was refused. Every variant names the key (or the file,
/// or the argument) and carries the offending value.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// A value of the right type that breaks the field's rule.
    #[error("invalid parameter `{key}` = {value}: {rule}{}", describe(key))]
    Invalid {
        /// The key, as in [`KEYS`].
        key: &'static str,
        /// The value as written back (`{:?}` of the `f64`, so it round-trips).
        value: String,
        /// The rule broken, with the numbers it involves, e.g.
        /// `must be ≥ f_min = 15.25 N`.
        rule: String,
    },
    /// A key that is not in [`KEYS`].
    #[error("unknown parameter `{key}`; valid keys are: {}", key_list())]
    UnknownKey {
        /// The key as given.
        key: String,
    },
    /// A value of the wrong type or shape (a string where a number is wanted,
    /// a Bézier array of the wrong length, a swing mode that does not exist).
    #[error(
        "bad value for parameter `{key}` = {value}: expected {expected}{}",
        describe(key)
    )]
    BadValue {
        /// The key, as in [`KEYS`].
        key: &'static str,
        /// The value as TOML.
        value: String,
        /// What the key accepts.
        expected: &'static str,
    },
    /// An override `key=value` without `=` or with an empty key.
    #[error("`{arg}`: expected key=value")]
    MalformedSet {
        /// The argument as given.
        arg: String,
    },
    /// The parameter file could not be read.
    #[error("cannot read parameter file `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The parameter file is not valid TOML.
    #[error("parameter file `{}` is not valid TOML:\n{message}", path.display())]
    Toml {
        /// The file.
        path: PathBuf,
        /// The TOML parser's message, with line, column and a marked excerpt.
        message: String,
    },
}

/// Every parameter error is bad input: a file, key, value or override
/// the caller gave.
impl ErrorClass for ParamError {
    fn is_input(&self) -> bool {
        true
    }
}
