//! The flying point mass of the cost of transport: a planar quadrotor
//! whose thrust vector is bounded by `|F| ≤ F_max`, without drag, under a
//! PD altitude loop and a proportional velocity loop
//! ([`FlightController`]). The command is held over each control tick and
//! the point mass integrated exactly over it (constant acceleration).

use super::cot::{invalid, CotError, CotField};
use serde::Serialize;

/// The flight controller (planar point mass, world frame, `z` up):
///
/// ```text
/// F_z* = m (g + ω² (h_d − z) − 2 ζ ω zd)      PD on altitude, weight fed forward
/// F_x* = m k_v (v_d − xd)                     P on forward velocity
/// F_z  = clamp(F_z*, 0, F_max)                vertical first
/// F_x  = clamp(F_x*, ±sqrt(F_max² − F_z²))    what the ball |F| ≤ F_max leaves
/// ```
///
/// Without drag neither loop needs an integrator: the weight is fed forward
/// exactly, and holding a speed takes no force. The thrust points up
/// (`F_z ≥ 0`): a quadrotor does not fly inverted.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlightController {
    /// Natural frequency of the altitude loop `ω` (rad/s), typical 2–8.
    pub omega: f64,
    /// Damping ratio of the altitude loop `ζ` (-), typical 0.7–1.
    pub zeta: f64,
    /// Velocity gain `k_v` (1/s): the inverse time constant of the speed
    /// loop, typical 1–4.
    pub k_v: f64,
    /// Control rate (Hz), the hopping controller's by default.
    pub rate_hz: f64,
}

impl Default for FlightController {
    fn default() -> Self {
        FlightController {
            omega: 4.0,
            zeta: 1.0,
            k_v: 2.0,
            rate_hz: crate::controller::Config::RATE_HZ,
        }
    }
}

/// The state of the flying point mass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FlightState {
    /// Time (s).
    pub t: f64,
    /// Forward position (m).
    pub x: f64,
    /// Altitude (m).
    pub z: f64,
    /// Forward velocity (m/s).
    pub xd: f64,
    /// Vertical velocity (m/s).
    pub zd: f64,
    /// Thrust impulse so far `∫|F| dt` (N·s).
    pub impulse: f64,
}

/// The flying point mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PointMass {
    /// Mass `m` (kg).
    pub m: f64,
    /// Gravity `g` (m/s²).
    pub g: f64,
    /// Bound on the thrust vector `|F| ≤ F_max` (N).
    pub f_max: f64,
}

/// A finished flight.
#[derive(Clone, Debug, PartialEq)]
pub struct PointMassFlight {
    /// The state at the end.
    pub end: FlightState,
    /// The largest altitude error `z − h_d` in magnitude (m), with its sign,
    /// and when (s).
    pub worst_altitude: (f64, f64),
    /// When and how far (`z − h_d`, m) the altitude first left
    /// `h_d ± band`; the flight ends there.
    pub left_band: Option<(f64, f64)>,
    /// Ticks whose vertical demand exceeded `F_max`.
    pub vertical_saturated: usize,
    /// Ticks.
    pub ticks: usize,
    /// The thrust vector `(F_x, F_z)` (N) of each tick.
    pub thrust: Vec<[f64; 2]>,
}

impl FlightController {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), CotError> {
        for (what, v) in [
            ("omega", self.omega),
            ("zeta", self.zeta),
            ("k_v", self.k_v),
            ("rate_hz", self.rate_hz),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return invalid(
                    CotField::FlightController,
                    format!("{what} = {v:?} must be > 0"),
                );
            }
        }
        Ok(())
    }

    /// The thrust vector `(F_x, F_z)` (N) for state `s`, saturated to
    /// `|F| ≤ f_max` vertical first; and whether the vertical demand
    /// exceeded `f_max`.
    pub fn thrust(
        &self,
        s: &FlightState,
        target: (f64, f64),
        body: &PointMass,
    ) -> ([f64; 2], bool) {
        let (h_d, v_d) = target;
        let PointMass { m, g, f_max } = *body;
        let w = self.omega;
        let fz_star = m * (g + w * w * (h_d - s.z) - 2.0 * self.zeta * w * s.zd);
        let fx_star = m * self.k_v * (v_d - s.xd);
        let fz = fz_star.clamp(0.0, f_max);
        let room = (f_max * f_max - fz * fz).max(0.0).sqrt();
        ([fx_star.clamp(-room, room), fz], fz_star > f_max)
    }

    /// Flies the point mass `body` for `duration` (s) from `start` towards altitude
    /// `h_d` (m) and forward speed `v_d` (m/s). Exact for piecewise-constant
    /// thrust; the altitude error is checked at its extremum inside each
    /// tick too. The flight ends early when the altitude leaves
    /// `h_d ± band` (m) (it would crash), at the tick where it did.
    pub fn fly(
        &self,
        body: &PointMass,
        start: FlightState,
        target: (f64, f64),
        duration: f64,
        band: f64,
    ) -> PointMassFlight {
        let dt = 1.0 / self.rate_hz;
        let n = (duration / dt - 1e-9).ceil().max(1.0) as usize;
        let mut s = start;
        let mut out = PointMassFlight {
            end: s,
            worst_altitude: (s.z - target.0, s.t),
            left_band: None,
            vertical_saturated: 0,
            ticks: n,
            thrust: Vec::with_capacity(n),
        };
        let t0 = s.t;
        for k in 0..n {
            let h = ((k + 1) as f64 * dt).min(duration) - k as f64 * dt;
            let (f, saturated) = self.thrust(&s, target, body);
            out.vertical_saturated += saturated as usize;
            out.thrust.push(f);
            let (ax, az) = (f[0] / body.m, f[1] / body.m - body.g);
            // Extremum of z inside the tick, where zd + az τ = 0.
            if az != 0.0 {
                let tau = -s.zd / az;
                if tau > 0.0 && tau < h {
                    let z = s.z + s.zd * tau + 0.5 * az * tau * tau;
                    if (z - target.0).abs() > out.worst_altitude.0.abs() {
                        out.worst_altitude = (z - target.0, s.t + tau);
                    }
                }
            }
            s.impulse += f[0].hypot(f[1]) * h;
            s.x += s.xd * h + 0.5 * ax * h * h;
            s.z += s.zd * h + 0.5 * az * h * h;
            s.xd += ax * h;
            s.zd += az * h;
            s.t = t0 + ((k + 1) as f64 * dt).min(duration);
            if (s.z - target.0).abs() > out.worst_altitude.0.abs() {
                out.worst_altitude = (s.z - target.0, s.t);
            }
            if out.worst_altitude.0.abs() > band {
                out.left_band = Some(out.worst_altitude);
                out.ticks = k + 1;
                break;
            }
        }
        out.end = s;
        out
    }
}
