//! The rigid-body model's parameters ([`RigidParams`]), built from a
//! [`Params`] (the SLIP's keys and the rigid plant's own: foot mass,
//! inertia, rotors, attitude loop, stance attitude), the `pogox-rigid`
//! preset, the inertia estimate behind it, and their validation.

use super::airframe::Airframe;
use super::attitude::AttitudeGains;
use crate::params::{Params, StanceAttitude};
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
    /// `(I_xx, I_yy, I_zz)` (kg·m²). Each must be > 0 and at most the sum
    /// of the other two (the triangle inequality).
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
    /// What the rotors do in stance: no torque (the body pivots freely
    /// about the foot) or attitude tracking.
    pub stance_attitude: StanceAttitude,
    /// Baumgarte rate `α` of the stance constraint (1/s). Must be ≥ 0.
    pub baumgarte: f64,
    /// The integrator's embedded pair.
    pub method: crate::integrate::Method,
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

    /// The rigid model of a parameter set: the total mass `m`, `k`, `d`,
    /// `l0`, `g` and tolerances are the SLIP's, the rest comes from the
    /// rigid-plant keys of [`Params`] (docs/model.md §2, §12): `foot_mass`
    /// (body mass `m − foot_mass`), `inertia_xx`, `inertia_yy`,
    /// `inertia_zz`, the `rotor_*` keys ([`Airframe::of`]), the
    /// `attitude_*` keys ([`AttitudeGains::of`]) and `stance_attitude`;
    /// the Baumgarte rate is 50 1/s. The `pogox` values:
    ///
    /// * foot mass 0.1 kg (4 % of 2.5 kg): the aluminium tube below the
    ///   linear bearings, the clamping hub, the spring's moving half and the
    ///   foot with its force sensor; body mass 2.4 kg;
    /// * body inertia `(0.013, 0.013, 0.010)` kg·m², the bottom-up estimate
    ///   below;
    /// * the airframe [`Airframe::pogox`] (arm 0.165 m, 0–10 N per rotor,
    ///   `c_τ` = 0.016 m) and [`AttitudeGains::pogox`] (1 kHz);
    /// * stance attitude [`StanceAttitude::Free`].
    ///
    /// **Inertia estimate** (body axes FLU, heights `z` from the rotor
    /// plane; each part's moment about the body's CoM, its own moment plus
    /// `m d²` for its height `d` from the CoM, which the parts put 0.6 mm
    /// below the rotor plane — the model's "rotor plane through the CoM"):
    ///
    /// ```text
    /// part                                   mass (kg)   where, shape                                  I_xx     I_yy     I_zz  (kg·m²)
    /// motors with propellers and mounts     4 × 0.050   points at the arm ends, 0.165 m out (±0.117,   0.0027   0.0027   0.0054
    ///                                                    ±0.117 m), z = 0
    /// carbon arms                           4 × 0.020   rods from the centre to 0.165 m, at 45°        0.0004   0.0004   0.0007
    /// centre plates and standoffs               0.150   0.13 m square plate, z = 0                     0.0002   0.0002   0.0004
    /// battery (4S, 5000 mAh)                    0.520   0.15 × 0.048 × 0.035 m along x, z = +0.035     0.0008   0.0017   0.0011
    /// onboard computer, carrier, cooler         0.250   0.10 × 0.08 × 0.03 m, z = +0.070               0.0014   0.0015   0.0003
    /// flight controller, ESCs, radio, wiring    0.150   0.06 m cube at the centre                      0.0001   0.0001   0.0001
    /// leg clamp and top cap                     0.100   point, z = −0.02                               0.0000   0.0000   0.0000
    /// spring, fixed half                        0.040   point, z = −0.06                               0.0001   0.0001   0.0000
    /// hollow support (aluminium tube)           0.100   rod from z = −0.02 to −0.24 m                  0.0021   0.0021   0.0000
    /// linear bearings with housings         2 × 0.060   points, z = −0.10 and −0.23                    0.0038   0.0038   0.0000
    /// the rest of the 2.4 kg: fasteners,        0.690   0.12 × 0.12 × 0.04 m block at the centre       0.0009   0.0009   0.0017
    ///   cables, mounts, what is not listed
    /// total                                     2.400                                                  0.0125   0.0135   0.0098
    /// ```
    ///
    /// rounded to `I_xx = I_yy = 0.013` (their mean: the X frame is
    /// symmetric but for the battery's length) and `I_zz = 0.010`. The
    /// fixed leg below the CoM carries 45 % of `I_yy`, the motors 20 %. The
    /// estimate's largest uncertainty is where the unlisted 0.69 kg sits:
    /// 5 cm above or below the CoM it would add 0.0017 kg·m² to `I_xx`
    /// and `I_yy`.
    pub fn from_slip(p: &Params) -> RigidParams {
        RigidParams {
            body_mass: p.m - p.foot_mass,
            foot_mass: p.foot_mass,
            inertia: p.inertia(),
            l0: p.l0,
            k: p.k,
            d: p.d,
            g: p.g,
            airframe: Airframe::of(p),
            attitude: AttitudeGains::of(p),
            stance_attitude: p.stance_attitude,
            baumgarte: 50.0,
            method: p.method,
            rtol: p.rtol,
            atol: p.atol,
        }
    }

    /// The same robot with its foot mass and body inertia scaled by `eps`
    /// (the total mass kept) and the attitude loop's poles by
    /// `1/sqrt(eps)`, so that the body follows its setpoint ever more
    /// closely: as `eps → 0` the rigid model tends to the SLIP
    /// (docs/model.md §12).
    pub fn towards_slip(&self, eps: f64) -> RigidParams {
        let mut r = *self;
        let m = self.mass();
        r.foot_mass = self.foot_mass * eps;
        r.body_mass = m - r.foot_mass;
        r.inertia = self.inertia.map(|i| i * eps);
        let w = 1.0 / eps.sqrt();
        r.attitude.kp *= w * w;
        r.attitude.kd *= w;
        r.attitude.ki *= w * w * w;
        r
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
            (
                "body_mass",
                self.body_mass,
                self.body_mass > 0.0,
                "> 0 (it is m − foot_mass: lower foot_mass or raise m)",
            ),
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
        // The triangle inequality, with the rounding room of
        // `Params::validate`.
        let i = self.inertia;
        for (n, field) in ["inertia[0]", "inertia[1]", "inertia[2]"]
            .into_iter()
            .enumerate()
        {
            let others = i[(n + 1) % 3] + i[(n + 2) % 3];
            if i[n] > others * (1.0 + 4.0 * f64::EPSILON) {
                return Err(RigidParamError {
                    field,
                    value: i[n],
                    rule: "<= the sum of the other two principal moments (triangle inequality)",
                });
            }
        }
        self.airframe.validate().map_err(|_| RigidParamError {
            field: "airframe",
            value: f64::NAN,
            rule: "a valid airframe (arm > 0, 0 <= rotor_min < rotor_max, c_tau > 0)",
        })
    }
}
