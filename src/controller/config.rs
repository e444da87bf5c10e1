//! The controller's constants and their rules.

use super::swing::{Bezier, Swing};

/// The controller's constants: the model's (docs/model.md §2) and its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Mass `m` (kg).
    pub m: f64,
    /// Gravity `g` (m/s²).
    pub g: f64,
    /// Leg rest length `l0` (m).
    pub l0: f64,
    /// Leg stiffness `k` (N/m), for the liftoff-time estimate.
    pub k: f64,
    /// Leg damping `d` (N·s/m), for the liftoff-time estimate.
    pub d: f64,
    /// Minimum total thrust `F_min` (N).
    pub f_min: f64,
    /// Maximum total thrust `F_max` (N).
    pub f_max: f64,
    /// CLF convergence rate `γ` (1/s).
    pub gamma: f64,
    /// CLF-QP smoothing weight `p` (J²·s⁻²·N⁻²); `0` is the paper's
    /// hardware closed form.
    pub p: f64,
    /// Neutral leg angle at apex `θn` (rad), sagittal plane.
    pub theta_n: f64,
    /// Ascent swing fraction `c_up` (-).
    pub c_up: f64,
    /// Descent swing fraction `c_down` (-).
    pub c_down: f64,
    /// Swing polynomial.
    pub bezier: Bezier,
    /// Swing mode.
    pub swing: Swing,
    /// Touchdown-angle saturation `u_max` (rad), per plane.
    pub u_max: f64,
    /// Tick rate (Hz).
    pub rate_hz: f64,
    /// Yaw held (rad), passed through to the attitude command.
    pub yaw: f64,
    /// Whether the lateral plane is controlled (3-D); planar otherwise
    /// (`θy = 0`, no lateral look-up).
    pub lateral: bool,
    /// Whether the constant part of the S2S prediction error is corrected
    /// (off in the paper's controller; see [`Controller`](super::Controller)'s bias
    /// correction).
    pub bias_correction: bool,
}

impl Config {
    /// Default touchdown-angle saturation (rad).
    pub const U_MAX: f64 = 0.35;
    /// Default tick rate (Hz).
    pub const RATE_HZ: f64 = 200.0;

    /// Checks the values a tick relies on.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let rules: [(&'static str, f64, bool, &'static str); 16] = [
            ("m", self.m, self.m > 0.0, "> 0"),
            ("g", self.g, self.g > 0.0, "> 0"),
            ("l0", self.l0, self.l0 > 0.0, "> 0"),
            ("k", self.k, self.k > 0.0, "> 0"),
            ("d", self.d, self.d >= 0.0, ">= 0"),
            ("f_min", self.f_min, self.f_min >= 0.0, ">= 0"),
            (
                "f_min",
                self.f_min,
                self.f_min < self.m * self.g,
                "< m g (equivalent gravity > 0)",
            ),
            ("f_max", self.f_max, self.f_max >= self.f_min, ">= f_min"),
            ("gamma", self.gamma, self.gamma > 0.0, "> 0"),
            ("p", self.p, self.p >= 0.0, ">= 0"),
            (
                "theta_n",
                self.theta_n,
                self.theta_n.abs() < core::f64::consts::FRAC_PI_4,
                "in (-pi/4, pi/4)",
            ),
            (
                "c_up",
                self.c_up,
                self.c_up > 0.0 && self.c_up <= 1.0,
                "in (0, 1]",
            ),
            (
                "c_down",
                self.c_down,
                self.c_down > 0.0 && self.c_down <= 1.0,
                "in (0, 1]",
            ),
            (
                "u_max",
                self.u_max,
                self.u_max > 0.0 && self.u_max < core::f64::consts::FRAC_PI_4,
                "in (0, pi/4) (so that both planes together keep the foot below the mass)",
            ),
            ("rate_hz", self.rate_hz, self.rate_hz > 0.0, "> 0"),
            ("yaw", self.yaw, true, "finite"),
        ];
        for (field, value, ok, rule) in rules {
            // A NaN fails every comparison; infinities are refused too.
            if !(ok && value.is_finite()) {
                return Err(ConfigError { field, value, rule });
            }
        }
        Ok(())
    }

    /// Equivalent gravity `g_e = g − F_min/m` (m/s²).
    pub fn g_e(&self) -> f64 {
        self.g - self.f_min / self.m
    }

    /// Tick period `1/rate_hz` (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// A controller constant that breaks its rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigError {
    /// The constant (as the parameter key).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: &'static str,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "controller: {} = {:?} is invalid: must be {}",
            self.field, self.value, self.rule
        )
    }
}

impl core::error::Error for ConfigError {}
