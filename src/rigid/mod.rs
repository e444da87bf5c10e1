//! The rigid-body PogoX of the paper's Section III (eqs. 1–5) as a plant for
//! the embedded controller: a floating base (the drone body, with its
//! inertia) and the lower leg (a point foot mass) joined by a prismatic
//! joint along the body axis with the spring-damper on it, four rotors in X
//! configuration, and the flight controller's PID attitude loop between the
//! controller's `[F_t, roll, pitch, yaw]` and the rotor thrusts.
//!
//! # Frames and coordinates
//!
//! ```text
//! world W   x forward, y left, z up (as the SLIP plant and the controller's estimate)
//! body  B   x forward, y left, z up (FLU); the leg points along −z_B (the body's down axis)
//! q = (p_b, R, s)        p_b: body CoM in W (m), R = R_WB as a unit quaternion, s: leg joint (m)
//! ν = (v_b, ω, ṡ)        v_b in W (m/s), ω in B (rad/s), ṡ (m/s)
//! foot      p_f = p_b − s u,   u = R e3 (the body's up axis in W)
//! CoM       c = (m_b p_b + m_f p_f)/m,  m = m_b + m_f
//! ```
//!
//! `s` is the distance from the body's CoM to the foot along the leg. The
//! spring acts on it, `F_s = k (s_0 − s) − d ṡ`, with rest length
//! `s_0 = l0 m/m_b`, so that at rest the whole robot's CoM lies `l0` above
//! the foot, as in the SLIP (the CoM is on the leg's axis, `m_b/m` of the
//! way from the foot to the body's CoM). The rotor plane passes through
//! the body's CoM (a choice: the paper gives no offset).
//!
//! **PX4 angles.** The controller's attitude is PX4's: FRD body, NED world,
//! ZYX Euler `(roll φ, pitch θ, yaw ψ)`, `R_NED,FRD = Rz(ψ) Ry(θ) Rx(φ)`.
//! FLU and NED differ from FRD and ENU-like W by `T = diag(1, −1, −1)`,
//! a half turn about x, and `T Rx(φ) T = Rx(φ)`, `T Ry(θ) T = Ry(−θ)`,
//! `T Rz(ψ) T = Rz(−ψ)`, so
//!
//! ```text
//! R_WB = Rz(−ψ) Ry(−θ) Rx(φ)       (roll about forward, pitch and yaw sign-flipped)
//! leg   n = −u = (sin θ cos φ, sin φ, −cos θ cos φ)   at ψ = 0
//! ```
//!
//! which is MODEL.md §8: `roll = θy`, `sin θx = sin θ cos θy`. The plant's
//! leg angles are read back from the body axis: `θx = asin n_x`,
//! `θy = asin n_y`.
//!
//! # Dynamics (paper eqs. 1–5, in Kane's form with the body rate as quasi-velocity)
//!
//! ```text
//! J_f = [ I₃   s R [e3]×   −u ]        foot velocity v_f = J_f ν           (3×7)
//! M   = diag(m_b I₃, I_b, 0) + m_f J_fᵀ J_f                                (7×7, SPD for m_f > 0)
//! H   = [0; ω × I_b ω; 0] + m_f J_fᵀ (J̇_f ν) + gravity,
//!       J̇_f ν = R (2 ṡ (e3 × ω) + s ω × (e3 × ω))
//! flight   M ν̇ + H = B F_s + Jᵀ F,   B F_s = [0; 0; F_s],   Jᵀ F = [F_t u + F_ext; τ_B; 0]
//! stance   ⎡M  −J_fᵀ⎤ ⎡ν̇⎤   ⎡B F_s + Jᵀ F − H                     ⎤
//!          ⎣J_f  0  ⎦ ⎣λ⎦ = ⎣−J̇_f ν − 2α J_f ν − α² (p_f − p_pin)⎦      (eq. 4, Baumgarte α)
//! impact   ⎡M  −J_fᵀ⎤ ⎡ν⁺⎤   ⎡M ν⁻⎤
//!          ⎣J_f  0  ⎦ ⎣Λ ⎦ = ⎣ 0  ⎦                                    (eq. 5, plastic)
//! ```
//!
//! Both KKT systems are solved by block elimination (the Schur complement):
//! a Cholesky factor of `M` (7×7, fixed size, on the stack), then the 3×3
//! `J_f M⁻¹ J_fᵀ λ = rhs`, also by Cholesky. The impact thus sets the foot
//! velocity to zero to rounding and removes the kinetic energy
//! `½ (J_f ν⁻)ᵀ (J_f M⁻¹ J_fᵀ)⁻¹ (J_f ν⁻) ≥ 0`.
//!
//! **Stance stabilisation.** The acceleration-level constraint alone lets
//! the foot drift with the integration error; the Baumgarte terms with
//! `α` = [`RigidParams::baumgarte`] (default 50 1/s, critically damped)
//! pull position and velocity errors back, so the foot stays within
//! 1e-9 m of its pin at the default tolerances (tested). Liftoff is where
//! the normal ground force `λ_z` falls through 0; friction is unlimited
//! (no slip, as the paper assumes).
//!
//! **Attitude.** The quaternion is integrated as `q̇ = ½ q ⊗ (0, ω)`; the
//! right-hand side reads `R` from `q/|q|`, and the plant renormalises `q`
//! after every integration call (at least once per attitude-loop period),
//! so its norm stays within the integration tolerance of 1.
//!
//! The leg has no hard stop: it extends past rest in flight and oscillates
//! with the foot mass until the damper settles it (`s_max` is reported,
//! not enforced, as in the SLIP plant).

pub mod airframe;
mod attitude;
pub mod model;
mod plant;

pub use attitude::{AttitudeGains, AttitudeLoop, RotorCommand};
pub use model::{Inputs, Kinematics, RigidModel};
pub use plant::{Drive, Impact, RigidPlant, RigidStart};

use crate::params::Params;
use crate::rigid::airframe::Airframe;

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
