//! The phases with their variational equations: the state `[x, z, xd, zd]`
//! and its sensitivity `Φ = ∂(x, z, xd, zd)/∂(z0, xd0, u)` integrated
//! together (docs/model.md §7).
//!
//! ```text
//! y' = f(t, y; q),   Φ' = f_y Φ + f_q q_p
//! ```
//!
//! `q` are the phase's constants that the inputs fix (the swing's end
//! angles, start time and duration in flight, the foot in stance), `q_p`
//! their sensitivities, carried from the event that fixed them.

use crate::controller::energy::ThrustPartials;
use crate::controller::swing::LegSwing;
use crate::integrate::{EventSpec, State, System, MAX_EVENTS};
use crate::model::phases::{ix, Flight, LegState, Stance, ThrustBranch};
use crate::model::switching::Branched;
use crate::params::Params;

/// Inputs the sensitivities are taken to: `(z0, xd0, u)`.
pub const NP: usize = 3;

/// Mechanics and sensitivities: `4 + 4 · 3`.
pub const NV: usize = 16;

/// One row of sensitivities, `∂q/∂(z0, xd0, u)`.
pub type Row = [f64; NP];

/// Sensitivities of the mechanical state, `Φ[i][j] = ∂y_i/∂p_j`.
pub type Mat = [[f64; NP]; 4];

/// Where `Φ[i][j]` sits in the augmented state.
#[inline]
pub const fn phi(i: usize, j: usize) -> usize {
    4 + NP * i + j
}

/// `Φ` read out of an augmented state.
pub fn read_phi(y: &State<NV>) -> Mat {
    let mut m = [[0.0; NP]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = y[phi(i, j)];
        }
    }
    m
}

/// `Φ` written into an augmented state.
pub fn write_phi(y: &mut State<NV>, m: &Mat) {
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            y[phi(i, j)] = *v;
        }
    }
}

/// The sensitivities of a swing's constants `(from, to, t0, duration)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SwingSens {
    /// `∂from/∂p` (rad).
    pub from: Row,
    /// `∂to/∂p` (rad).
    pub to: Row,
    /// `∂t0/∂p` (s).
    pub t0: Row,
    /// `∂duration/∂p` (s).
    pub duration: Row,
}

impl SwingSens {
    /// `∂θ(t)/∂p` at fixed `t` through the constants.
    #[inline]
    pub fn angle(&self, leg: &LegSwing, t: f64) -> Row {
        let d = leg.angle_partials(t);
        let mut r = [0.0; NP];
        for (j, v) in r.iter_mut().enumerate() {
            *v = d[0] * self.from[j]
                + d[1] * self.to[j]
                + d[2] * self.t0[j]
                + d[3] * self.duration[j];
        }
        r
    }
}

/// A flight phase with its variational equations, on one branch of the
/// thrust ([`ThrustBranch`](crate::model::phases::ThrustBranch)): the
/// phase's own guards and switch guards, so that it stops where the QP
/// thrust enters or leaves a bound, where the right-hand side's slope jumps.
#[derive(Clone, Copy, Debug)]
pub struct FlightVar {
    /// The phase.
    pub flight: Flight,
    /// Its swing's sensitivities.
    pub sens: SwingSens,
    inv_m: f64,
    g: f64,
}

impl FlightVar {
    /// `flight` of the model `p`, its swing's constants with sensitivities
    /// `sens`.
    pub fn new(p: &Params, flight: Flight, sens: SwingSens) -> FlightVar {
        FlightVar {
            flight,
            sens,
            inv_m: 1.0 / p.m,
            g: p.g,
        }
    }

    /// The thrust of the branch and its gradient at `(t, y)` with the
    /// leg's `(sin, cos)`.
    #[inline]
    fn thrust(&self, t: f64, y: &State<NV>) -> (f64, f64, ThrustPartials) {
        let (s, c) = self.flight.leg.sin_cos(t);
        let e = &self.flight.energy;
        // As `Flight`'s right-hand side: the minimiser itself on `Free`, the
        // clamp on the held branches.
        let (z, zd) = (y[ix::Z], y[ix::ZD]);
        // A held branch integrates its constant: no gradient.
        let held = |f| ThrustPartials {
            f,
            dz: 0.0,
            dzd: 0.0,
            dcos: 0.0,
        };
        let tp = match self.flight.branch {
            ThrustBranch::Free => e.free_partials(z, zd, c, e.f_min),
            ThrustBranch::AtMin => held(e.f_min),
            ThrustBranch::AtMax => held(e.f_max),
            ThrustBranch::Clamped => e.thrust_partials(z, zd, c, e.f_min),
        };
        (s, c, tp)
    }

    /// The mechanical slope `f(t, y)`.
    pub fn slope(&self, t: f64, y: &State<NV>) -> [f64; 4] {
        let (s, c, tp) = self.thrust(t, y);
        let a = tp.f * self.inv_m;
        [y[ix::XD], y[ix::ZD], -a * s, a * c - self.g]
    }
}

impl Branched<NV> for FlightVar {
    fn flight(&self) -> &Flight {
        &self.flight
    }
    fn with_flight(&self, flight: Flight) -> FlightVar {
        FlightVar { flight, ..*self }
    }
}

impl FlightVar {
    /// The right-hand side with the leg's `(sin, cos)` and the branch's
    /// thrust with its gradient `tp` at `(t, y)`.
    #[inline]
    fn rhs_with(
        &self,
        (s, c, tp): (f64, f64, ThrustPartials),
        t: f64,
        y: &State<NV>,
        dy: &mut State<NV>,
    ) {
        let a = tp.f * self.inv_m;
        dy[ix::X] = y[ix::XD];
        dy[ix::Z] = y[ix::ZD];
        dy[ix::XD] = -a * s;
        dy[ix::ZD] = a * c - self.g;
        // f_y: the thrust depends on z and zd; f_θ through sin θ, cos θ and
        // the thrust's own cos θ.
        let (fz, fzd) = (tp.dz * self.inv_m, tp.dzd * self.inv_m);
        let f_theta = -tp.dcos * s * self.inv_m;
        let dxd_dth = -(f_theta * s + a * c);
        let dzd_dth = f_theta * c - a * s;
        let th_p = self.sens.angle(&self.flight.leg, t);
        for (j, &thp) in th_p.iter().enumerate() {
            let dfm = fz * y[phi(1, j)] + fzd * y[phi(3, j)];
            dy[phi(0, j)] = y[phi(2, j)];
            dy[phi(1, j)] = y[phi(3, j)];
            dy[phi(2, j)] = -s * dfm + dxd_dth * thp;
            dy[phi(3, j)] = c * dfm + dzd_dth * thp;
        }
    }
}

impl System<NV> for FlightVar {
    #[inline]
    fn rhs(&self, t: f64, y: &State<NV>, dy: &mut State<NV>) {
        self.rhs_with(self.thrust(t, y), t, y, dy);
    }

    /// As `Flight`'s: one `sin_cos`, and on `Free` the thrust is the
    /// minimiser the switch guards compare.
    #[inline]
    fn rhs_and_guards(&self, t: f64, y: &State<NV>, dy: &mut State<NV>, g: &mut [f64; MAX_EVENTS]) {
        let (s, c, tp) = self.thrust(t, y);
        self.rhs_with((s, c, tp), t, y, dy);
        let free = (self.flight.branch == ThrustBranch::Free).then_some(tp.f);
        self.flight.guards_with(c, free, y, g);
    }

    fn events(&self) -> &[EventSpec] {
        <Flight as System<NV>>::events(&self.flight)
    }

    fn curvature(&self, index: usize, ta: f64, tb: f64) -> f64 {
        <Flight as System<NV>>::curvature(&self.flight, index, ta, tb)
    }

    fn curvature_over(
        &self,
        index: usize,
        t0: f64,
        y0: &State<NV>,
        t1: f64,
        y1: &State<NV>,
    ) -> f64 {
        <Flight as System<NV>>::curvature_over(&self.flight, index, t0, y0, t1, y1)
    }

    #[inline]
    fn guards(&self, t: f64, y: &State<NV>, g: &mut [f64; MAX_EVENTS]) {
        <Flight as System<NV>>::guards(&self.flight, t, y, g);
    }
}

/// Stance with its variational equations; the foot `x_f` carries the
/// sensitivity it got at touchdown.
#[derive(Clone, Copy, Debug)]
pub struct StanceVar {
    /// The phase.
    pub stance: Stance,
    /// `∂x_f/∂p` (m).
    pub foot_p: Row,
    inv_m: f64,
    g: f64,
    k: f64,
    d: f64,
    l0: f64,
}

/// The stance force's derivatives at one state.
#[derive(Clone, Copy, Debug)]
struct StanceLocal {
    /// The leg (for the guards).
    leg: LegState,
    /// Unit vector from the foot `e`, leg length `l`.
    e: [f64; 2],
    l: f64,
    /// `(F_s + F_min)/m` (m/s²).
    a: f64,
    /// `∂F_s/∂r` (N/m) and `∂F_s/∂v` (N·s/m).
    fs_r: [f64; 2],
    fs_v: [f64; 2],
}

impl StanceVar {
    /// `stance` of the model `p`, its foot's sensitivity `foot_p`.
    pub fn new(p: &Params, stance: Stance, foot_p: Row) -> StanceVar {
        StanceVar {
            stance,
            foot_p,
            inv_m: 1.0 / p.m,
            g: p.g,
            k: p.k,
            d: p.d,
            l0: p.l0,
        }
    }

    /// ```text
    /// F_s = k (l0 − l) − d ld,  ld = e · v
    /// ∂F_s/∂r = −k e − d (v − e ld)/l,   ∂F_s/∂v = −d e
    /// ```
    #[inline]
    fn local(&self, y: &State<NV>) -> StanceLocal {
        let leg = self.stance.leg(y);
        let (e, l) = (leg.e, leg.length);
        let v = [y[ix::XD], y[ix::ZD]];
        let fs = self.k * (self.l0 - l) - self.d * leg.rate;
        let a = (fs + self.stance.f_min()) * self.inv_m;
        let fs_r = [
            -self.k * e[0] - self.d * (v[0] - e[0] * leg.rate) / l,
            -self.k * e[1] - self.d * (v[1] - e[1] * leg.rate) / l,
        ];
        StanceLocal {
            leg,
            e,
            l,
            a,
            fs_r,
            fs_v: [-self.d * e[0], -self.d * e[1]],
        }
    }

    /// The mechanical slope `f(y)`.
    pub fn slope(&self, y: &State<NV>) -> [f64; 4] {
        let s = self.local(y);
        [y[ix::XD], y[ix::ZD], s.a * s.e[0], s.a * s.e[1] - self.g]
    }

    /// The change of `F_s` along a change `(dx, dz, dxd, dzd)` of the state
    /// and `dxf` of the foot (N).
    pub fn force_change(&self, y: &State<NV>, dy: [f64; 4], dxf: f64) -> f64 {
        let s = self.local(y);
        s.fs_r[0] * (dy[0] - dxf) + s.fs_r[1] * dy[1] + s.fs_v[0] * dy[2] + s.fs_v[1] * dy[3]
    }
}

impl StanceVar {
    /// The right-hand side with the local derivatives `s` at `y`.
    #[inline]
    fn rhs_with(&self, s: &StanceLocal, y: &State<NV>, dy: &mut State<NV>) {
        dy[ix::X] = y[ix::XD];
        dy[ix::Z] = y[ix::ZD];
        dy[ix::XD] = s.a * s.e[0];
        dy[ix::ZD] = s.a * s.e[1] - self.g;
        // acc = a e − g ẑ:  d acc = e dF_s/m + a (dr − e (e · dr))/l.
        for j in 0..NP {
            let dr = [y[phi(0, j)] - self.foot_p[j], y[phi(1, j)]];
            let dv = [y[phi(2, j)], y[phi(3, j)]];
            let dfs = s.fs_r[0] * dr[0] + s.fs_r[1] * dr[1] + s.fs_v[0] * dv[0] + s.fs_v[1] * dv[1];
            let along = s.e[0] * dr[0] + s.e[1] * dr[1];
            let w = dfs * self.inv_m;
            dy[phi(0, j)] = dv[0];
            dy[phi(1, j)] = dv[1];
            dy[phi(2, j)] = s.e[0] * w + s.a * (dr[0] - s.e[0] * along) / s.l;
            dy[phi(3, j)] = s.e[1] * w + s.a * (dr[1] - s.e[1] * along) / s.l;
        }
    }
}

impl System<NV> for StanceVar {
    #[inline]
    fn rhs(&self, _t: f64, y: &State<NV>, dy: &mut State<NV>) {
        self.rhs_with(&self.local(y), y, dy);
    }

    /// One leg for the slope and the guards, as `Stance`'s.
    #[inline]
    fn rhs_and_guards(
        &self,
        _t: f64,
        y: &State<NV>,
        dy: &mut State<NV>,
        g: &mut [f64; MAX_EVENTS],
    ) {
        let s = self.local(y);
        self.rhs_with(&s, y, dy);
        self.stance.guards_with(&s.leg, y, g);
    }

    fn events(&self) -> &[EventSpec] {
        <Stance as System<NV>>::events(&self.stance)
    }

    #[inline]
    fn guards(&self, t: f64, y: &State<NV>, g: &mut [f64; MAX_EVENTS]) {
        <Stance as System<NV>>::guards(&self.stance, t, y, g);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::assert_rhs_and_guards_are_the_two_calls;
    use crate::model::phases::{sample_flights, SAMPLE_STATES};

    /// As `Flight`'s and `Stance`'s: the shared evaluation gives exactly the
    /// two calls' values, variational components included.
    #[test]
    fn rhs_and_guards_are_the_two_calls_bit_for_bit() {
        let p = Params::pogox();
        let sens = SwingSens {
            to: [0.0, 0.0, 1.0],
            duration: [0.3, 0.0, 0.02],
            ..SwingSens::default()
        };
        let mut y = State::<NV>::zeros();
        for (i, v) in y.iter_mut().enumerate().skip(4) {
            *v = 0.1 * i as f64 - 0.7;
        }
        for (z, zd) in SAMPLE_STATES {
            (y[ix::X], y[ix::Z], y[ix::XD], y[ix::ZD]) = (0.2, z, 0.7, zd);
            for on in sample_flights(&p) {
                let var = FlightVar::new(&p, on, sens);
                for t in [0.05, 0.2, 0.6] {
                    assert_rhs_and_guards_are_the_two_calls(&var, t, &y);
                }
            }
            (y[ix::Z], y[ix::ZD]) = (0.3, zd);
            let stance = StanceVar::new(&p, Stance::new(&p, [0.25, 0.0]), [0.1, -0.2, 0.3]);
            assert_rhs_and_guards_are_the_two_calls(&stance, 0.0, &y);
        }
    }
}
