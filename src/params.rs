//! Model parameters (MODEL.md §2): one validated struct, the `pogox` preset,
//! TOML files and single `key=value` overrides.

use crate::swing::{Bezier, Swing};

/// Every parameter of the energy-controlled damped SLIP, in SI units.
///
/// Build one with [`Params::pogox`] and change fields, then call
/// [`Params::validate`]; everything downstream assumes a validated struct.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Mass `m` [kg]. Must be > 0.
    pub m: f64,
    /// Gravity `g` [m/s²]. Must be > 0.
    pub g: f64,
    /// Leg stiffness `k` [N/m]. Must be > 0.
    pub k: f64,
    /// Leg damping `d` [N·s/m]. Must be ≥ 0.
    pub d: f64,
    /// Leg rest length `l0`, CoM to foot [m]. Must be > 0.
    pub l0: f64,
    /// Leg stroke limit `s_max` [m]: the largest compression the hollow
    /// support allows. Must be in (0, l0].
    pub s_max: f64,
    /// Minimum total thrust `F_min` [N]. Must be ≥ 0 and < m g (so the
    /// equivalent gravity `g_e = g − F_min/m` is positive).
    pub f_min: f64,
    /// Maximum total thrust `F_max` [N]. Must be ≥ `F_min`.
    pub f_max: f64,
    /// CLF convergence rate `γ` [1/s]. Must be > 0.
    pub gamma: f64,
    /// CLF-QP smoothing weight `p` [J²·s⁻²·N⁻²]. Must be ≥ 0.
    pub p: f64,
    /// Neutral leg angle at apex `θn` [rad], from the vertical, positive with
    /// the foot ahead. Must be in (−π/2, π/2).
    pub theta_n: f64,
    /// Ascent swing fraction `c_up` [-]. Must be in (0, 1].
    pub c_up: f64,
    /// Descent swing fraction `c_down` [-]. Must be in (0, 1].
    pub c_down: f64,
    /// Swing Bézier coefficients `β` [-]. Must start at 0 and end at 1.
    pub bezier: Bezier,
    /// Swing mode.
    pub swing: Swing,
    /// Relative integration tolerance [-]. Must be in (0, 1).
    pub rtol: f64,
    /// Absolute integration tolerance [state units]. Must be > 0.
    pub atol: f64,
}

impl Params {
    /// The `pogox` preset of MODEL.md §2.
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
            rtol: 1e-10,
            atol: 1e-12,
        }
    }

    /// Equivalent gravity `g_e = g − F_min/m` [m/s²] (paper, Remark 1).
    pub fn g_e(&self) -> f64 {
        self.g - self.f_min / self.m
    }

    /// Thrust-to-weight ratio `F_max/(m g)` [-].
    pub fn twr(&self) -> f64 {
        self.f_max / (self.m * self.g)
    }

    /// Stance half-period of the undamped spring `T_s = π sqrt(m/k)` [s].
    pub fn stance_time(&self) -> f64 {
        core::f64::consts::PI * (self.m / self.k).sqrt()
    }

    /// True for the conservative canonical SLIP (`d = 0`, `F_min = F_max = 0`),
    /// whose orbit equations are dependent (energy is conserved).
    pub fn is_conservative(&self) -> bool {
        self.d == 0.0 && self.f_min == 0.0 && self.f_max == 0.0
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::pogox()
    }
}
