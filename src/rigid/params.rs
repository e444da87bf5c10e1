//! The rigid-body model's parameters ([`RigidParams`]), the `pogox-rigid`
//! preset built on a SLIP parameter set, and their validation.

use super::airframe::Airframe;
use super::attitude::AttitudeGains;
use crate::params::Params;
use crate::ErrorClass;

/// The rigid-body model's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidParams {
    /// Body mass `m_b` (kg): the drone, batteries, electronics and the
    /// upper (fixed) part of the leg. Must be > 0.
    pub body_mass: f64,
    /// Foot mass `m_f` (kg): the lower, sliding part of the leg, as a point
    /// at the leg's end. Must be > 0.
    pub foot_mass: f64,
    /// Principal moments of inertia of the body about its CoM, body axes
    /// `(I_xx, I_yy, I_zz)` (kg·m²). Each must be > 0.
    pub inertia: [f64; 3],
    /// CoM-to-foot distance of the whole robot at rest `l0` (m); the joint's
    /// rest length is `s_0 = l0 m/m_b`. Must be > 0.
    pub l0: f64,
    /// Leg stiffness `k` (N/m). Must be > 0.
    pub k: f64,
    /// Leg damping `d` (N·s/m). Must be ≥ 0.
    pub d: f64,
    /// Gravity `g` (m/s²). Must be ≥ 0 (0 for the momentum checks).
    pub g: f64,
    /// The quadrotor: arm, per-rotor thrust range, yaw coefficient.
    pub airframe: Airframe,
    /// The attitude loop's gains and rate.
    pub attitude: AttitudeGains,
    /// Baumgarte rate `α` of the stance constraint (1/s). Must be ≥ 0.
    pub baumgarte: f64,
    /// Relative integration tolerance (-). Must be > 0.
    pub rtol: f64,
    /// Absolute integration tolerance (state units). Must be > 0.
    pub atol: f64,
}

/// A rigid-model parameter that breaks its rule.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("rigid model: `{field}` = {value:?} is invalid: must be {rule}")]
pub struct RigidParamError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: &'static str,
}

/// A rigid-model parameter that breaks its rule is input.
impl ErrorClass for RigidParamError {
    fn is_input(&self) -> bool {
        true
    }
}

impl RigidParams {
    /// The `pogox-rigid` preset: the `pogox` SLIP ([`Params::pogox`])
    /// with a body and a foot. See [`RigidParams::from_slip`] for the
    /// chosen values.
    pub fn pogox_rigid() -> RigidParams {
        RigidParams::from_slip(&Params::pogox())
    }

    /// The rigid model of a SLIP parameter set: the total mass `m`, `k`,
    /// `d`, `l0`, `g` and tolerances are the SLIP's; the rest is chosen:
    ///
    /// * foot mass 0.1 kg (4 % of 2.5 kg): the aluminium tube below the
    ///   linear bearings, the clamping hub, the spring's moving half and the
    ///   foot with its force sensor; body mass `m − 0.1` kg;
    /// * body inertia `(0.030, 0.030, 0.045)` kg·m²: a 330 mm X frame with
    ///   its batteries and computer near the centre (about 0.02 kg·m² in
    ///   roll and pitch for such a frame), plus the fixed upper leg and the
    ///   hollow support below it (≈ 0.01 kg·m²); yaw the frame's two axes
    ///   together, less the slender leg;
    /// * the airframe [`Airframe::pogox`] (arm 0.165 m, 0–10 N per rotor,
    ///   `c_τ` = 0.016 m) and [`AttitudeGains::pogox`] (1 kHz);
    /// * Baumgarte rate 50 1/s.
    pub fn from_slip(p: &Params) -> RigidParams {
        let foot_mass = 0.1;
        RigidParams {
            body_mass: p.m - foot_mass,
            foot_mass,
            inertia: [0.030, 0.030, 0.045],
            l0: p.l0,
            k: p.k,
            d: p.d,
            g: p.g,
            airframe: Airframe::pogox(),
            attitude: AttitudeGains::pogox(),
            baumgarte: 50.0,
            rtol: p.rtol,
            atol: p.atol,
        }
    }

    /// Total mass `m = m_b + m_f` (kg).
    pub fn mass(&self) -> f64 {
        self.body_mass + self.foot_mass
    }

    /// The joint's rest length `s_0 = l0 m/m_b` (m): the body-CoM-to-foot
    /// distance at which the robot's CoM is `l0` above the foot.
    pub fn rest_length(&self) -> f64 {
        self.l0 * self.mass() / self.body_mass
    }

    /// Checks every field against its rule.
    pub fn validate(&self) -> Result<(), RigidParamError> {
        let a = &self.attitude;
        let rules: [(&'static str, f64, bool, &'static str); 16] = [
            ("body_mass", self.body_mass, self.body_mass > 0.0, "> 0"),
            ("foot_mass", self.foot_mass, self.foot_mass > 0.0, "> 0"),
            ("inertia[0]", self.inertia[0], self.inertia[0] > 0.0, "> 0"),
            ("inertia[1]", self.inertia[1], self.inertia[1] > 0.0, "> 0"),
            ("inertia[2]", self.inertia[2], self.inertia[2] > 0.0, "> 0"),
            ("l0", self.l0, self.l0 > 0.0, "> 0"),
            ("k", self.k, self.k > 0.0, "> 0"),
            ("d", self.d, self.d >= 0.0, ">= 0"),
            ("g", self.g, self.g >= 0.0, ">= 0"),
            ("baumgarte", self.baumgarte, self.baumgarte >= 0.0, ">= 0"),
            ("rtol", self.rtol, self.rtol > 0.0, "> 0"),
            ("atol", self.atol, self.atol > 0.0, "> 0"),
            ("attitude.rate_hz", a.rate_hz, a.rate_hz > 0.0, "> 0"),
            ("attitude.kp", a.kp, a.kp >= 0.0, ">= 0"),
            ("attitude.kd", a.kd, a.kd >= 0.0, ">= 0"),
            ("attitude.ki", a.ki, a.ki >= 0.0, ">= 0"),
        ];
        for (field, value, ok, rule) in rules {
            if !(ok && value.is_finite()) {
                return Err(RigidParamError { field, value, rule });
            }
        }
        self.airframe.validate().map_err(|_| RigidParamError {
            field: "airframe",
            value: f64::NAN,
            rule: "a valid airframe (arm > 0, 0 <= rotor_min < rotor_max, c_tau > 0)",
        })
    }
}
