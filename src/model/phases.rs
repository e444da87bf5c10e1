//! The planar energy-controlled damped SLIP (docs/model.md §1, §3): the
//! right-hand side and guards of each phase.
//!
//! The state carries three quadratures beside the mechanics, integrated
//! with the same steps, so every reported integral is as accurate as the
//! trajectory itself:
//!
//! ```text
//! y = [x, z, xd, zd, J, W_t, W_d]
//!   J   = ∫ F_t dt          thrust impulse              (N·s)
//!   W_t = ∫ F_t (e · v) dt  work done by the thrust     (J)
//!   W_d = ∫ d ld² dt        energy the damper dissipates (J)
//!
//! flight:  m xdd = −F_t sin θ(t),   m zdd = F_t cos θ(t) − m g
//! stance:  r = p − p_f,  l = |r|,  e = r/l,  ld = e · v
//!          F_s = k (l0 − l) − d ld,  m pdd = (F_s + F_min) e − m g ẑ
//! ```

use crate::controller::energy::EnergyShaping;
use crate::controller::swing::Swing;
use crate::integrate::{Direction, EventSpec, State, System, MAX_EVENTS};
use crate::model::held;
use crate::params::Params;

/// Size of the planar state, quadratures included.
pub const N: usize = 7;

/// The mechanical part of the state `[x, z, xd, zd]`; the quadratures after
/// it feed nothing back and are left out of step-size control.
pub const N_MECHANICS: usize = 4;

/// Indices into the planar state.
pub mod ix {
    /// Horizontal position `x` (m).
    pub const X: usize = 0;
    /// Height `z` (m).
    pub const Z: usize = 1;
    /// Horizontal velocity `xd` (m/s).
    pub const XD: usize = 2;
    /// Vertical velocity `zd` (m/s).
    pub const ZD: usize = 3;
    /// Thrust impulse `∫ F_t dt` (N·s).
    pub const IMPULSE: usize = 4;
    /// Thrust work `∫ F_t (e · v) dt` (J).
    pub const THRUST_WORK: usize = 5;
    /// Damper dissipation `∫ d ld² dt` (J).
    pub const DAMPER_WORK: usize = 6;
}

pub use crate::controller::swing::LegSwing;
pub use crate::controller::Phase;

impl serde::Serialize for Phase {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// The swings of the continuous model (docs/model.md §3).
impl LegSwing {
    /// The ascent swing from the liftoff angle `theta_lo` (rad) at `t_lo`
    /// (s) with vertical liftoff velocity `zd_lo` (m/s) (docs/model.md §3).
    pub fn ascent(params: &Params, theta_lo: f64, t_lo: f64, zd_lo: f64) -> LegSwing {
        match params.swing {
            Swing::Hold => LegSwing::hold(theta_lo),
            Swing::Bezier => LegSwing::new(
                theta_lo,
                params.theta_n,
                t_lo,
                params.c_up * zd_lo / params.g_e(),
                params.bezier,
            ),
        }
    }

    /// The descent swing from apex height `z_apex` (m) at `t_apex` (s) to
    /// the touchdown command `u` (rad) over ground at height `z_g` (m).
    pub fn descent(params: &Params, z_apex: f64, t_apex: f64, u: f64, z_g: f64) -> LegSwing {
        match params.swing {
            Swing::Hold => LegSwing::hold(u),
            Swing::Bezier => {
                let z_td = z_g + params.l0 * u.cos();
                LegSwing::new(
                    params.theta_n,
                    u,
                    t_apex,
                    params.c_down * (2.0 * (z_apex - z_td) / params.g_e()).sqrt(),
                    params.bezier,
                )
            }
        }
    }
}

/// A flight phase: ballistic motion with the CLF-QP thrust along the leg.
#[derive(Clone, Copy, Debug)]
pub struct Flight {
    /// The phase (descent arms touchdown, ascent arms the apex).
    pub phase: Phase,
    /// The leg angle over time.
    pub leg: LegSwing,
    /// The energy controller (with `F_ref = F_min`).
    pub energy: EnergyShaping,
    /// `1/m` (1/kg), gravity (m/s²), rest length (m).
    inv_m: f64,
    g: f64,
    l0: f64,
    /// Ground height (m).
    pub z_g: f64,
    /// The guards: apex (ascent) or touchdown (descent). The touchdown
    /// guard `z − l0 cos θ(t) − z_g` moves with the swing leg and can dip
    /// through zero and back inside one step; it carries the bound
    ///
    /// ```text
    /// |g''| ≤ g + F_max/m + l0 (θ̇max² + θ̈max)
    /// θ̇max = |Δθ| B'max / T,   θ̈max = |Δθ| B''max / T²
    /// ```
    ///
    /// so that steps where it could cross unseen are searched inside.
    /// Where `F_min < F_max` two more guards end the [`ThrustBranch`].
    events: [EventSpec; 3],
    /// Whether `F_min < F_max`.
    switching: bool,
    /// The bound once the leg holds its angle: `g + F_max/m` (m/s²).
    held_curvature: f64,
    /// The swing's bounds `(θ'max, θ''max)` (rad/s, rad/s²), for the held
    /// branches' curvature bound.
    leg_rates: (f64, f64),
    /// The smooth piece of the clamped thrust this system integrates.
    pub branch: ThrustBranch,
}

/// One smooth piece of the clamped QP thrust `clamp(F_free, F_min, F_max)`
/// (docs/model.md §3): a [`Flight`] integrates one of them, and its switch
/// guards stop the integration where the minimiser `F_free` leaves it, so
/// that no step straddles the kink of the clamp.
///
/// ```text
/// branch   integrates           stays while              guards (≥ 0 inside, fire below 0)
/// Free     F_free               F_min ≤ F_free ≤ F_max   F_free − F_min,  F_max − F_free
/// AtMin    F_min                F_free ≤ F_min           G_min (the sign of F_min − F_free)
/// AtMax    F_max                F_free ≥ F_max           G_max (the sign of F_free − F_max)
/// Clamped  clamp                always                   none (steps may straddle a kink)
/// ```
///
/// (The held branches integrate their constant; their guards are
/// `model::held`'s polynomials with a curvature bound, so that a dip of the
/// minimiser out of the bound between two step ends is not missed.)
///
/// The guards fire on leaving the branch's side *from* zero as well
/// ([`Direction::Leaving`]): a branch entered exactly at its bound (the event
/// time is the end of the bracket past the crossing, where the guard may be
/// exactly zero) still ends where the minimiser turns back. With
/// `F_min = F_max` the thrust is that constant and nothing switches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ThrustBranch {
    /// The QP's minimiser, inside the bounds.
    Free,
    /// Held at `F_min`.
    AtMin,
    /// Held at `F_max`.
    AtMax,
    /// The clamp itself, kinks included, and no switch guards: what
    /// [`Flight::new`] integrates until a branch is chosen with
    /// [`Flight::on_branch_at`].
    Clamped,
}

/// The guard index where the thrust leaves its branch through `F_min`.
pub const SWITCH_MIN: usize = 1;
/// The guard index where the thrust leaves its branch through `F_max`.
pub const SWITCH_MAX: usize = 2;

/// The thrust-switch guards: terminal, checked at step ends (the
/// minimiser's curvature has no cheap bound).
const SWITCH: EventSpec = EventSpec::terminal(Direction::Leaving);

/// The guard of ascent: apex, `zd` falling.
const ASCENT_EVENT: EventSpec = EventSpec::terminal(Direction::Falling);

/// The guard index of the phase's own transition (touchdown, apex, liftoff).
pub const TRANSITION: usize = 0;
/// The guard index of the mass reaching the ground.
pub const GROUND: usize = 1;
/// The guard index of peak compression in stance (non-terminal).
pub const PEAK_COMPRESSION: usize = 2;

impl Flight {
    /// A flight phase of the model with `params` towards the desired apex
    /// height `h_d` (m).
    pub fn new(params: &Params, phase: Phase, leg: LegSwing, h_d: f64, z_g: f64) -> Flight {
        // |zdd| ≤ g + F_max/m in flight; the swing adds l0 (θ̇² + |θ̈|).
        let held = params.g + params.f_max / params.m;
        let (rate, accel) = leg.rate_bounds();
        let swinging = held + params.l0 * (rate * rate + accel);
        let own = match phase {
            Phase::Ascent => ASCENT_EVENT,
            _ => EventSpec::terminal(Direction::Falling).sampled(swinging),
        };
        let energy = energy_shaping(params, h_d);
        Flight {
            phase,
            leg,
            events: [own, SWITCH, SWITCH],
            switching: energy.f_min < energy.f_max,
            held_curvature: held,
            leg_rates: (rate, accel),
            energy,
            inv_m: 1.0 / params.m,
            g: params.g,
            l0: params.l0,
            z_g,
            branch: ThrustBranch::Clamped,
        }
    }

    /// The thrust (N) at time `t` in state `y`: the clamped QP thrust,
    /// whatever the branch.
    #[inline]
    pub fn thrust<const M: usize>(&self, t: f64, y: &State<M>) -> f64 {
        let (_, c) = self.leg.sin_cos(t);
        self.energy
            .thrust(y[ix::Z], y[ix::ZD], c, self.energy.f_min)
    }

    /// The QP's minimiser before the clamp (N) at time `t` in state `y`.
    #[inline]
    pub fn free_thrust<const M: usize>(&self, t: f64, y: &State<M>) -> f64 {
        let (_, c) = self.leg.sin_cos(t);
        let e = &self.energy;
        e.unclamped_thrust(y[ix::Z], y[ix::ZD], c, e.f_min)
    }

    /// Gravity `g` (m/s²).
    pub fn gravity(&self) -> f64 {
        self.g
    }

    /// Whether the thrust can switch between branches (`F_min < F_max`).
    pub fn switches(&self) -> bool {
        self.switching
    }

    /// The same phase on the branch the thrust is on at `(t, y)`: `AtMin`
    /// below `F_min` (and always when `F_min = F_max`), `AtMax` above
    /// `F_max`, `Free` within the bounds.
    pub fn on_branch_at<const M: usize>(self, t: f64, y: &State<M>) -> Flight {
        let branch = if !self.switches() {
            ThrustBranch::AtMin
        } else {
            let f = self.free_thrust(t, y);
            if f < self.energy.f_min {
                ThrustBranch::AtMin
            } else if f > self.energy.f_max {
                ThrustBranch::AtMax
            } else {
                ThrustBranch::Free
            }
        };
        Flight { branch, ..self }
    }

    /// The branch entered when switch guard `index` ([`SWITCH_MIN`] or
    /// [`SWITCH_MAX`]) fires on this one. Decided by the event, not by the
    /// minimiser's value there, which may sit exactly on the bound.
    pub fn after_switch(self, index: usize) -> Flight {
        let branch = match (self.branch, index) {
            (ThrustBranch::Free, SWITCH_MIN) => ThrustBranch::AtMin,
            (ThrustBranch::Free, _) => ThrustBranch::AtMax,
            (ThrustBranch::AtMin | ThrustBranch::AtMax, _) => ThrustBranch::Free,
            (ThrustBranch::Clamped, _) => ThrustBranch::Clamped,
        };
        Flight { branch, ..self }
    }

    /// The thrust (N) a step on this branch integrates with leg cosine
    /// `c`: on `Free` the minimiser itself, smooth past the bounds, on a
    /// held branch the bound, smooth past its release, so that the step
    /// that carries a switch integrates one smooth function up to it.
    #[inline]
    fn branch_thrust(&self, z: f64, zd: f64, c: f64) -> f64 {
        let e = &self.energy;
        match self.branch {
            ThrustBranch::Free => e.unclamped_thrust(z, zd, c, e.f_min),
            ThrustBranch::AtMin => e.f_min,
            ThrustBranch::AtMax => e.f_max,
            ThrustBranch::Clamped => e.thrust(z, zd, c, e.f_min),
        }
    }

    /// The bound a held branch holds, `None` on `Free` and `Clamped`.
    #[inline]
    fn held(&self) -> Option<held::Bound> {
        match self.branch {
            ThrustBranch::AtMin => Some(held::Bound::Min),
            ThrustBranch::AtMax => Some(held::Bound::Max),
            ThrustBranch::Free | ThrustBranch::Clamped => None,
        }
    }

    /// How many guards are watched: the phase's own, and the two switches
    /// on a smooth branch of a thrust that can switch.
    #[inline]
    fn n_events(&self) -> usize {
        if self.switching && self.branch != ThrustBranch::Clamped {
            3
        } else {
            1
        }
    }
}

/// The energy controller of the continuous model for apex height `h_d`
/// (m): `E_d = m g_e h_d`.
pub fn energy_shaping(params: &Params, h_d: f64) -> EnergyShaping {
    let g_e = params.g_e();
    EnergyShaping {
        m: params.m,
        g_e,
        e_d: params.m * g_e * h_d,
        f_min: params.f_min,
        f_max: params.f_max,
        gamma: params.gamma,
        p: params.p,
    }
}

/// Writes the quadratures when the state carries them (`M = N`); a state of
/// `N_MECHANICS` components integrates the mechanics alone.
#[inline]
fn quadratures<const M: usize>(
    dy: &mut State<M>,
    thrust: f64,
    thrust_power: f64,
    damper_power: f64,
) {
    if M > N_MECHANICS {
        dy[ix::IMPULSE] = thrust;
        dy[ix::THRUST_WORK] = thrust_power;
        dy[ix::DAMPER_WORK] = damper_power;
    }
}

impl Flight {
    /// The right-hand side with the leg's sine and cosine `(s, c)` at the
    /// point; returns the thrust it integrated (N).
    #[inline]
    fn rhs_with<const M: usize>(&self, (s, c): (f64, f64), y: &State<M>, dy: &mut State<M>) -> f64 {
        let (xd, zd) = (y[ix::XD], y[ix::ZD]);
        let f = self.branch_thrust(y[ix::Z], zd, c);
        dy[ix::X] = xd;
        dy[ix::Z] = zd;
        let a = f * self.inv_m;
        dy[ix::XD] = -a * s;
        dy[ix::ZD] = a * c - self.g;
        quadratures(dy, f, f * (c * zd - s * xd), 0.0);
        f
    }

    /// The guards with the leg's cosine `c` at the point and, on `Free`,
    /// the minimiser there if it is known (`free`).
    #[inline]
    pub(crate) fn guards_with<const M: usize>(
        &self,
        c: f64,
        free: Option<f64>,
        y: &State<M>,
        g: &mut [f64; MAX_EVENTS],
    ) {
        g[TRANSITION] = match self.phase {
            Phase::Ascent => y[ix::ZD],
            _ => y[ix::Z] - self.l0 * c - self.z_g,
        };
        if self.n_events() > 1 {
            let e = &self.energy;
            let (z, zd) = (y[ix::Z], y[ix::ZD]);
            (g[SWITCH_MIN], g[SWITCH_MAX]) = match self.branch {
                ThrustBranch::Free => {
                    let free = free.unwrap_or_else(|| e.unclamped_thrust(z, zd, c, e.f_min));
                    (free - e.f_min, e.f_max - free)
                }
                ThrustBranch::AtMin => (held::guard(e, held::Bound::Min, e.eta(z, zd), zd, c), 1.0),
                ThrustBranch::AtMax => (1.0, held::guard(e, held::Bound::Max, e.eta(z, zd), zd, c)),
                ThrustBranch::Clamped => (1.0, 1.0),
            };
        }
    }
}

impl<const M: usize> System<M> for Flight {
    #[inline]
    fn rhs(&self, t: f64, y: &State<M>, dy: &mut State<M>) {
        self.rhs_with(self.leg.sin_cos(t), y, dy);
    }

    /// One `sin_cos` of the leg for both, and on `Free` the thrust the
    /// slope integrated is the minimiser the switch guards compare.
    #[inline]
    fn rhs_and_guards(&self, t: f64, y: &State<M>, dy: &mut State<M>, g: &mut [f64; MAX_EVENTS]) {
        let (s, c) = self.leg.sin_cos(t);
        let f = self.rhs_with((s, c), y, dy);
        let free = (self.branch == ThrustBranch::Free).then_some(f);
        self.guards_with(c, free, y, g);
    }

    fn events(&self) -> &[EventSpec] {
        &self.events[..self.n_events()]
    }

    fn curvature(&self, index: usize, ta: f64, _tb: f64) -> f64 {
        if index != TRANSITION {
            // A held branch's switch guard is bounded step by step
            // (`curvature_over`); the free branch's is checked at step ends.
            return if self.held().is_some() && self.n_events() > 1 {
                f64::INFINITY
            } else {
                0.0
            };
        }
        let swinging = self.events[index].curvature;
        match self.leg.end() {
            // Once the leg holds, only the body's own acceleration bends the
            // touchdown guard (the apex guard has no bound: it is monotone).
            Some(end) if ta >= end && swinging > 0.0 => self.held_curvature,
            _ => swinging,
        }
    }

    fn curvature_over(&self, index: usize, t0: f64, y0: &State<M>, t1: f64, y1: &State<M>) -> f64 {
        let Some(bound) = self.held().filter(|_| index != TRANSITION) else {
            return f64::INFINITY;
        };
        let active = match bound {
            held::Bound::Min => SWITCH_MIN,
            held::Bound::Max => SWITCH_MAX,
        };
        if index != active {
            // The other switch guard is the constant 1 on a held branch.
            return 0.0;
        }
        let e = &self.energy;
        let rates = match self.leg.end() {
            Some(end) if t0 < end => self.leg_rates,
            _ => (0.0, 0.0),
        };
        let ends = [(t0, y0), (t1, y1)].map(|(t, y)| {
            let (s, c) = self.leg.sin_cos(t);
            held::Sample {
                zd: y[ix::ZD],
                eta: e.eta(y[ix::Z], y[ix::ZD]),
                c,
                s,
                rate: self.leg.rate(t),
            }
        });
        held::curvature(e, bound, self.g, rates, ends, t1 - t0)
    }

    #[inline]
    fn guards(&self, t: f64, y: &State<M>, g: &mut [f64; MAX_EVENTS]) {
        let (_, c) = self.leg.sin_cos(t);
        self.guards_with(c, None, y, g);
    }
}

/// The stance phase: the foot pinned at `foot`, spring-damper along the leg,
/// thrust held at `F_min`.
#[derive(Clone, Copy, Debug)]
pub struct Stance {
    /// Foot position `(x_f, z_f)` (m).
    pub foot: [f64; 2],
    inv_m: f64,
    g: f64,
    k: f64,
    d: f64,
    l0: f64,
    f_min: f64,
}

/// Guards of stance: liftoff (`F_s` falls through 0), the mass reaching the
/// ground, and peak compression (`ld` rises through 0, recorded).
const STANCE_EVENTS: [EventSpec; 3] = [
    EventSpec::terminal(Direction::Falling),
    EventSpec::terminal(Direction::Falling),
    EventSpec::recorded(Direction::Rising),
];

/// The leg geometry in stance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegState {
    /// Leg length `l` (m).
    pub length: f64,
    /// Unit vector from foot to mass `e`.
    pub e: [f64; 2],
    /// Leg length rate `ld` (m/s).
    pub rate: f64,
    /// Spring-damper force `F_s = k (l0 − l) − d ld` (N).
    pub force: f64,
}

impl Stance {
    /// Stance of the model with `params` on a foot at `foot`.
    pub fn new(params: &Params, foot: [f64; 2]) -> Stance {
        Stance {
            foot,
            inv_m: 1.0 / params.m,
            g: params.g,
            k: params.k,
            d: params.d,
            l0: params.l0,
            f_min: params.f_min,
        }
    }

    /// Leg length, direction, rate and force in state `y`.
    #[inline]
    pub fn leg<const M: usize>(&self, y: &State<M>) -> LegState {
        let rx = y[ix::X] - self.foot[0];
        let rz = y[ix::Z] - self.foot[1];
        let l = (rx * rx + rz * rz).sqrt();
        let inv_l = 1.0 / l;
        let e = [rx * inv_l, rz * inv_l];
        let rate = e[0] * y[ix::XD] + e[1] * y[ix::ZD];
        LegState {
            length: l,
            e,
            rate,
            force: self.k * (self.l0 - l) - self.d * rate,
        }
    }

    /// The thrust held in stance, `F_min` (N).
    pub fn f_min(&self) -> f64 {
        self.f_min
    }

    /// The leg angle from the vertical (rad), positive with the foot ahead.
    pub fn angle<const M: usize>(&self, y: &State<M>) -> f64 {
        (self.foot[0] - y[ix::X]).atan2(y[ix::Z] - self.foot[1])
    }
}

impl Stance {
    /// The right-hand side with the leg `leg` of the state `y`.
    #[inline]
    fn rhs_with<const M: usize>(&self, leg: &LegState, y: &State<M>, dy: &mut State<M>) {
        let a = (leg.force + self.f_min) * self.inv_m;
        dy[ix::X] = y[ix::XD];
        dy[ix::Z] = y[ix::ZD];
        dy[ix::XD] = a * leg.e[0];
        dy[ix::ZD] = a * leg.e[1] - self.g;
        quadratures(
            dy,
            self.f_min,
            self.f_min * leg.rate,
            self.d * leg.rate * leg.rate,
        );
    }

    /// The guards with the leg `leg` of the state `y`.
    #[inline]
    pub(crate) fn guards_with<const M: usize>(
        &self,
        leg: &LegState,
        y: &State<M>,
        g: &mut [f64; MAX_EVENTS],
    ) {
        g[TRANSITION] = leg.force;
        g[GROUND] = y[ix::Z] - self.foot[1];
        g[PEAK_COMPRESSION] = leg.rate;
    }
}

impl<const M: usize> System<M> for Stance {
    #[inline]
    fn rhs(&self, _t: f64, y: &State<M>, dy: &mut State<M>) {
        self.rhs_with(&self.leg(y), y, dy);
    }

    fn events(&self) -> &[EventSpec] {
        &STANCE_EVENTS
    }

    #[inline]
    fn guards(&self, _t: f64, y: &State<M>, g: &mut [f64; MAX_EVENTS]) {
        self.guards_with(&self.leg(y), y, g);
    }

    /// One leg length, direction and rate (a square root and a division)
    /// for both.
    #[inline]
    fn rhs_and_guards(&self, _t: f64, y: &State<M>, dy: &mut State<M>, g: &mut [f64; MAX_EVENTS]) {
        let leg = self.leg(y);
        self.rhs_with(&leg, y, dy);
        self.guards_with(&leg, y, g);
    }
}

/// Heights and vertical velocities (m, m/s) below, at and above the energy
/// of `h_d = 1.1 m`, rising and falling, for tests of the right-hand sides.
#[cfg(test)]
pub(crate) const SAMPLE_STATES: [(f64, f64); 4] =
    [(0.9, -2.0), (1.05, 1.5), (1.3, -0.4), (0.6, 3.1)];

/// Both flights of the `pogox` model towards 1.1 m, mid-swing until 0.54 s,
/// on every thrust branch, for tests of the right-hand sides.
#[cfg(test)]
pub(crate) fn sample_flights(p: &Params) -> Vec<Flight> {
    let leg = LegSwing::descent(p, 1.2, 0.0, 0.15, 0.0);
    let mut out = Vec::new();
    for phase in [Phase::Descent, Phase::Ascent] {
        for branch in [
            ThrustBranch::Free,
            ThrustBranch::AtMin,
            ThrustBranch::AtMax,
            ThrustBranch::Clamped,
        ] {
            out.push(Flight {
                branch,
                ..Flight::new(p, phase, leg, 1.1, 0.0)
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::assert_rhs_and_guards_are_the_two_calls;

    /// `rhs_and_guards` shares the leg's `sin_cos`, the thrust and the
    /// stance leg between the slope and the guards: it must give exactly
    /// the two calls' values, on every thrust branch of both flights and in
    /// stance, with and without the quadratures.
    #[test]
    fn rhs_and_guards_are_the_two_calls_bit_for_bit() {
        let p = Params::pogox();
        let mut y = State::<N>::zeros();
        for (z, zd) in SAMPLE_STATES {
            (y[ix::X], y[ix::Z], y[ix::XD], y[ix::ZD]) = (0.2, z, 0.7, zd);
            for on in sample_flights(&p) {
                for t in [0.05, 0.2, 0.6] {
                    assert_rhs_and_guards_are_the_two_calls(&on, t, &y);
                    let mechanics = y.fixed_rows::<N_MECHANICS>(0).into_owned();
                    assert_rhs_and_guards_are_the_two_calls(&on, t, &mechanics);
                }
            }
            let stance = Stance::new(&p, [0.25, 0.0]);
            (y[ix::Z], y[ix::ZD]) = (0.3, zd);
            assert_rhs_and_guards_are_the_two_calls(&stance, 0.0, &y);
            assert_rhs_and_guards_are_the_two_calls(
                &stance,
                0.0,
                &y.fixed_rows::<N_MECHANICS>(0).into_owned(),
            );
        }
    }
}
