//! The exact derivative of one step of the map (docs/model.md §7): the
//! variational equations integrated with the state through every phase and
//! carried across every event by its saltation matrix.
//!
//! ```text
//! p = (z0, xd0, u),  Φ = ∂(x, z, xd, zd)/∂p (at fixed time),  Φ(0) = ∂y0/∂p
//! in each phase:  Φ' = f_y Φ + f_q q_p        (q: the phase's constants)
//! at an event with guard g(t, y; q):
//!   τ_p = −(g_y Φ + g_q q_p) / (g_t + g_y f⁻)   (how the event time moves)
//!   Φ⁺  = Φ⁻ + (f⁻ − f⁺) τ_p                    (saltation)
//! at the apex:  ∂(z', xd')/∂p = Φ_{z,xd} + f_{z,xd} τ_p
//! ```
//!
//! The constants and their sensitivities:
//!
//! ```text
//! descent: θ = θn + (u − θn) B(t/T_down),  T_down = c_down sqrt(2 (z0 − l0 cos u)/g_e)
//!          ∂T_down/∂z0 = c_down²/(g_e T_down),  ∂T_down/∂u = ∂T_down/∂z0 · l0 sin u
//! touchdown: g = z − l0 cos θ(t),  x_f = x_td + l0 sin θ_td
//!          ∂θ_td/∂p = θ_p + θ̇ τ_p,  ∂x_f/∂p = dx_td/dp + l0 cos θ_td ∂θ_td/∂p
//! liftoff: g = F_s = k (l0 − l) − d ld
//! ascent:  θ = θ_lo + (θn − θ_lo) B((t − t_lo)/T_up),  T_up = c_up zd_lo/g_e
//!          θ_lo = atan2(x_f − x, z),  ∂t_lo/∂p = τ_p,  ∂T_up/∂p = c_up/g_e · dzd_lo/dp
//! apex:    g = zd
//! ```
//!
//! Where the right-hand side is continuous but its slope is not — the end
//! of each swing, and every point where the QP thrust enters or leaves
//! `[F_min, F_max]` — the saltation is zero (`f⁻ = f⁺`), but the
//! integration stops there so that no step straddles the kink (breakpoints
//! for the swing end, terminal events for the thrust switches).

mod systems;

pub use systems::{phi, read_phi, FlightVar, Mat, Row, StanceVar, SwingSens, NP, NV};

use crate::controller::swing::Swing;
use crate::integrate::{Integrator, Options, Span, State, Stop};
use crate::model::map::{check_step, Apex, MapError, PoincareMap, FLIGHT_H_MAX, PHASE_TIMEOUT};
use crate::model::phases::{ix, Flight, LegSwing, Phase, Stance, GROUND};
use crate::model::switching::{integrate_flight, OnChatter};
use crate::params::Params;

/// How many leading components of the augmented state enter the error
/// norm: the mechanics and `Φ` (all of it). Measured at 1.1 m / 0.5 m/s,
/// with the mechanics alone the default tolerance and `rtol = 1e-12` give
/// `B` 3e-7 apart and `∂xd'/∂z` 1e-3 apart; with `Φ` in control (at
/// [`SEED`] 1) 1e-11 and 1e-10 (docs/model.md §7).
pub const ERROR_COMPONENTS: usize = NV;

/// The size the sensitivities are seeded with: `Φ(0) = SEED · ∂y0/∂p`
/// (and the inputs' direct effects on the phase constants likewise). The
/// variational equations and the saltations are linear in `Φ`, so the
/// result is the derivative times `SEED`, divided out at the end; what the
/// seed changes is the error control, whose test on `Φ` becomes
/// `atol/SEED + rtol |Φ|` per step. Measured over the grid of
/// tests/integration/jacobian.rs (default tolerance against
/// `rtol = 1e-12`, worst entry) and at 1.1 m / 0.5 m/s (evaluations):
///
/// ```text
/// SEED   evaluations   worst difference
/// 1      4232          2.4e-9
/// 0.1    3930          3.4e-9
/// 0.01   3284          8.5e-9   (too close to the 1e-8 asked)
/// 1e-3   2684          4.5e-8
/// ```
pub const SEED: f64 = 0.1;

fn unseed_row(r: Row) -> Row {
    r.map(|v| v / SEED)
}

fn unseed(m: Mat) -> Mat {
    m.map(unseed_row)
}

/// The exact derivative of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSensitivity {
    /// The next apex `(z', xd')` (m, m/s).
    pub next: Apex,
    /// `∂z'/∂(z0, xd0, u)` (-, s, m/rad).
    pub dz: Row,
    /// `∂xd'/∂(z0, xd0, u)` (1/s, -, m/s/rad).
    pub dxd: Row,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
}

/// The touchdown of one step with its sensitivities (for tests against a
/// case worked by hand).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchdownSensitivity {
    /// Touchdown time (s).
    pub t: f64,
    /// The state at touchdown `[x, z, xd, zd]`.
    pub y: [f64; 4],
    /// `∂t_td/∂p` (the event time's sensitivity `τ_p`).
    pub dt: Row,
    /// The total derivative of the touchdown state, `Φ⁻ + f⁻ τ_p`.
    pub dy: Mat,
    /// `Φ` just after touchdown, `Φ⁻ + (f⁻ − f⁺) τ_p`.
    pub phi_after: Mat,
    /// The foot `x_f` (m) and its sensitivity.
    pub foot: f64,
    /// `∂x_f/∂p` (m).
    pub foot_p: Row,
}

/// The state after one event, ready for the next phase.
struct Handover {
    t: f64,
    y: State<NV>,
    /// The event time's sensitivity `τ_p`.
    tau: Row,
    /// The total derivative of the state at the event.
    dy: Mat,
}

/// `τ_p = −(∂g/∂p at fixed t) / (dg/dt)` and the total derivative
/// `Φ⁻ + f⁻ τ_p` of the event state.
fn event_time(g_p: Row, g_dot: f64, phi: &Mat, f: &[f64; 4]) -> (Row, Mat) {
    let mut tau = [0.0; NP];
    for (t, gp) in tau.iter_mut().zip(g_p) {
        *t = -gp / g_dot;
    }
    let mut dy = *phi;
    for (row, fi) in dy.iter_mut().zip(f) {
        for (v, t) in row.iter_mut().zip(tau) {
            *v += fi * t;
        }
    }
    (tau, dy)
}

/// `Φ⁺ = Φ⁻ + (f⁻ − f⁺) τ_p` written into `y`.
fn saltation(y: &mut State<NV>, f_minus: &[f64; 4], f_plus: &[f64; 4], tau: &Row) {
    let mut m = read_phi(y);
    for (i, row) in m.iter_mut().enumerate() {
        for (v, t) in row.iter_mut().zip(tau) {
            *v += (f_minus[i] - f_plus[i]) * t;
        }
    }
    systems::write_phi(y, &m);
}

fn mech(y: &State<NV>) -> [f64; 4] {
    [y[ix::X], y[ix::Z], y[ix::XD], y[ix::ZD]]
}

/// The exact step: an integrator at the map's tolerances with `Φ` in error
/// control.
struct Exact {
    p: Params,
    integrator: Integrator,
}

impl Exact {
    fn new(p: Params) -> Exact {
        Exact {
            p,
            integrator: Integrator::new(Options {
                error_components: ERROR_COMPONENTS,
                ..p.integrator_options()
            }),
        }
    }

    /// One flight phase from `(t0, y0)` to its own event, stopping at every
    /// thrust switch (the map's own mechanism, `model::switching`) and at
    /// the swing's end.
    fn flight(
        &mut self,
        sys: &FlightVar,
        t0: f64,
        y0: State<NV>,
    ) -> Result<(f64, State<NV>), MapError> {
        let swing_end = match self.p.swing {
            Swing::Bezier => Some(sys.flight.leg.nominal_end()),
            Swing::Hold => None,
        };
        integrate_flight(
            &mut self.integrator,
            sys,
            t0,
            y0,
            swing_end,
            // The variational equations keep the cap: `Φ`'s accuracy was
            // measured with it (see SEED, ERROR_COMPONENTS).
            FLIGHT_H_MAX,
            OnChatter::Fail,
            &mut (),
        )
    }

    /// Descent from the apex to touchdown, and the touchdown's saltation.
    fn descent(
        &mut self,
        apex: Apex,
        u: f64,
        h_d: f64,
    ) -> Result<(TouchdownSensitivity, Handover, StanceVar), MapError> {
        let p = self.p;
        check_step(&p, apex, u, h_d)?;
        let leg = LegSwing::descent(&p, apex.z, 0.0, u, 0.0);
        let sens = match p.swing {
            Swing::Hold => SwingSens {
                from: [0.0, 0.0, SEED],
                to: [0.0, 0.0, SEED],
                ..SwingSens::default()
            },
            Swing::Bezier => {
                let g_e = p.g_e();
                let t_down = p.c_down * (2.0 * (apex.z - p.l0 * u.cos()) / g_e).sqrt();
                let dt_dz = SEED * p.c_down * p.c_down / (g_e * t_down);
                SwingSens {
                    to: [0.0, 0.0, SEED],
                    duration: [dt_dz, 0.0, dt_dz * p.l0 * u.sin()],
                    ..SwingSens::default()
                }
            }
        };
        let descent = FlightVar::new(&p, Flight::new(&p, Phase::Descent, leg, h_d, 0.0), sens);
        let mut y = State::<NV>::zeros();
        y[ix::Z] = apex.z;
        y[ix::XD] = apex.xd;
        y[phi(ix::Z, 0)] = SEED;
        y[phi(ix::XD, 1)] = SEED;
        let (t_td, mut y) = self.flight(&descent, 0.0, y)?;

        // g = z − l0 cos θ(t): g_t + g_y f = zd + l0 sin θ θ̇.
        let f_minus = descent.slope(t_td, &y);
        let (s, _) = leg.sin_cos(t_td);
        let th_p = descent.sens.angle(&leg, t_td);
        let th_dot = leg.rate(t_td);
        let phi_minus = read_phi(&y);
        let mut g_p = [0.0; NP];
        for j in 0..NP {
            g_p[j] = phi_minus[ix::Z][j] + p.l0 * s * th_p[j];
        }
        let g_dot = f_minus[ix::Z] + p.l0 * s * th_dot;
        let (tau, dy) = event_time(g_p, g_dot, &phi_minus, &f_minus);
        let theta_td = leg.angle(t_td);
        let foot = [y[ix::X] + p.l0 * theta_td.sin(), 0.0];
        let mut foot_p = [0.0; NP];
        for j in 0..NP {
            let th = th_p[j] + th_dot * tau[j];
            foot_p[j] = dy[ix::X][j] + p.l0 * theta_td.cos() * th;
        }
        let stance = StanceVar::new(&p, Stance::new(&p, foot), foot_p);
        let f_plus = stance.slope(&y);
        saltation(&mut y, &f_minus, &f_plus, &tau);
        let td = TouchdownSensitivity {
            t: t_td,
            y: mech(&y),
            dt: unseed_row(tau),
            dy: unseed(dy),
            phi_after: unseed(read_phi(&y)),
            foot: foot[0],
            foot_p: unseed_row(foot_p),
        };
        Ok((
            td,
            Handover {
                t: t_td,
                y,
                tau,
                dy,
            },
            stance,
        ))
    }

    /// The whole step.
    fn step(&mut self, apex: Apex, u: f64, h_d: f64) -> Result<StepSensitivity, MapError> {
        let p = self.p;
        let (_, td, stance) = self.descent(apex, u, h_d)?;

        // Stance to liftoff.
        let span = Span {
            t_end: td.t + PHASE_TIMEOUT,
            breakpoints: &[],
            h_max: f64::INFINITY,
        };
        let out = self
            .integrator
            .solve(&stance, td.t, td.y, span, &mut ())
            .map_err(|source| MapError::Integrate {
                phase: Phase::Stance,
                source,
            })?;
        let (t_lo, mut y) = match out.stop {
            Stop::Event(GROUND) => {
                return Err(MapError::MassHitGround {
                    phase: Phase::Stance,
                    t: out.t,
                })
            }
            Stop::Event(_) => (out.t, out.y),
            Stop::End => {
                return Err(MapError::PhaseTimeout {
                    phase: Phase::Stance,
                })
            }
        };
        let zd_lo = y[ix::ZD];
        if zd_lo <= 0.0 {
            return Err(MapError::NoAscent { zd_lo });
        }

        // Liftoff: g = F_s (no explicit time), g_p through Φ and the foot.
        let f_minus = stance.slope(&y);
        let phi_minus = read_phi(&y);
        let mut g_p = [0.0; NP];
        for (j, gp) in g_p.iter_mut().enumerate() {
            let col = [
                phi_minus[0][j],
                phi_minus[1][j],
                phi_minus[2][j],
                phi_minus[3][j],
            ];
            *gp = stance.force_change(&y, col, stance.foot_p[j]);
        }
        let g_dot = stance.force_change(&y, f_minus, 0.0);
        let (tau, dy) = event_time(g_p, g_dot, &phi_minus, &f_minus);
        let lo = Handover {
            t: t_lo,
            y,
            tau,
            dy,
        };
        // θ_lo = atan2(X, Z), X = x_f − x, Z = z − z_f.
        let (bx, bz) = (
            stance.stance.foot[0] - y[ix::X],
            y[ix::Z] - stance.stance.foot[1],
        );
        let r2 = bx * bx + bz * bz;
        let mut th_lo_p = [0.0; NP];
        for (j, th) in th_lo_p.iter_mut().enumerate() {
            let dx = stance.foot_p[j] - lo.dy[ix::X][j];
            *th = (bz * dx - bx * lo.dy[ix::Z][j]) / r2;
        }
        let theta_lo = stance.stance.angle(&y);
        let leg = LegSwing::ascent(&p, theta_lo, t_lo, zd_lo);
        let sens = match p.swing {
            Swing::Hold => SwingSens {
                from: th_lo_p,
                to: th_lo_p,
                ..SwingSens::default()
            },
            Swing::Bezier => {
                let k = p.c_up / p.g_e();
                SwingSens {
                    from: th_lo_p,
                    to: [0.0; NP],
                    t0: lo.tau,
                    duration: lo.dy[ix::ZD].map(|v| k * v),
                }
            }
        };
        let ascent = FlightVar::new(&p, Flight::new(&p, Phase::Ascent, leg, h_d, 0.0), sens);
        let f_plus = ascent.slope(t_lo, &y);
        saltation(&mut y, &f_minus, &f_plus, &lo.tau);

        // Ascent to the apex: g = zd.
        let (t_ap, y) = self.flight(&ascent, t_lo, y)?;
        let f = ascent.slope(t_ap, &y);
        let phi_ap = read_phi(&y);
        let (_, dy) = event_time(phi_ap[ix::ZD], f[ix::ZD], &phi_ap, &f);
        Ok(StepSensitivity {
            next: Apex {
                z: y[ix::Z],
                xd: y[ix::XD],
            },
            dz: unseed_row(dy[ix::Z]),
            dxd: unseed_row(dy[ix::XD]),
            rhs_evals: self.integrator.stats().rhs_evals,
        })
    }
}

impl PoincareMap {
    /// One step with its exact derivative `∂(z', xd')/∂(z, xd, u)`
    /// (docs/model.md §7), at the map's tolerances with the sensitivities
    /// in step-size control. Fails where [`PoincareMap::step`] fails.
    pub fn step_sensitivity(
        &mut self,
        apex: Apex,
        u: f64,
        h_d: f64,
    ) -> Result<StepSensitivity, MapError> {
        let mut exact = Exact::new(*self.params());
        let out = exact.step(apex, u, h_d);
        self.add_work(exact.integrator.stats().rhs_evals);
        out
    }

    /// Descent alone with the touchdown's sensitivities and saltation.
    pub fn touchdown_sensitivity(
        &mut self,
        apex: Apex,
        u: f64,
        h_d: f64,
    ) -> Result<TouchdownSensitivity, MapError> {
        let mut exact = Exact::new(*self.params());
        let out = exact.descent(apex, u, h_d).map(|(td, _, _)| td);
        self.add_work(exact.integrator.stats().rhs_evals);
        out
    }
}
