//! One flight phase integrated branch by branch of the clamped thrust
//! (docs/model.md §3): the one mechanism the map, the trajectory sampler
//! and the exact derivative share.
//!
//! The QP thrust `clamp(F_free, F_min, F_max)` is continuous, but its slope
//! jumps where the minimiser `F_free` meets a bound. A step across such a
//! kink costs the error control rejections and small steps; so each call of
//! the integrator integrates one [`ThrustBranch`], its switch guards stop it
//! where the minimiser leaves the branch, and the next call goes on on the
//! next branch with the step the control had reached (the state and the
//! slope are continuous there, so nothing else changes).
//!
//! On `Free` the right-hand side is the minimiser itself, smooth past the
//! bounds, and on a held branch the constant bound, smooth past its
//! release: so the step that carries a switch integrates one smooth
//! function up to it, and no step straddles a kink. The minimiser can dip
//! out of a bound and back between two step ends (at `k ≈ 1049.2 N/m` on
//! the PogoX orbit at 1.1 m / 0.5 m/s a held `F_max` over such a dip put
//! the next apex 0.33 m high): the held branches' guards are polynomials
//! of the state with the minimiser's sign and a curvature bound over each
//! step (`model::held`), and the integrator searches every step where
//! they could cross unseen.
//!
//! Step caps: in descent none — the touchdown guard's curvature bound
//! (`Flight`'s `g + F_max/m + l0 (θ̇² + |θ̈|)`) makes the integrator search
//! every step where a crossing could hide. In ascent the apex guard `zd`
//! carries no bound; while `F_max < m g` it is strictly decreasing
//! (`zdd = F_t cos θ/m − g ≤ F_max/m − g < 0`), so its one crossing shows at
//! the end of the first step past it and no cap is needed; otherwise the
//! thrust can lift the body again and steps keep the cap
//! [`FLIGHT_H_MAX`].

use crate::integrate::{Integrator, Observer, Span, State, Stop, System, MAX_EVENTS};
use crate::model::map::{MapError, FLIGHT_H_MAX, PHASE_TIMEOUT};
use crate::model::phases::{Flight, Phase, ThrustBranch, TRANSITION};

/// Most thrust-saturation switches one flight phase may stop at; beyond
/// them the map falls back to the clamp and the exact derivative reports
/// [`MapError::SwitchChatter`].
pub const MAX_SWITCHES: usize = 64;

/// A flight system that can be put on another thrust branch (the phase
/// itself, or the phase with its variational equations).
pub(crate) trait Branched<const M: usize>: System<M> + Sized {
    /// The flight phase.
    fn flight(&self) -> &Flight;
    /// The same system integrating `flight` (another branch of it).
    fn with_flight(&self, flight: Flight) -> Self;
}

impl<const M: usize> Branched<M> for Flight {
    fn flight(&self) -> &Flight {
        self
    }
    fn with_flight(&self, flight: Flight) -> Flight {
        flight
    }
}

/// What to do when the thrust switches more than [`MAX_SWITCHES`] times in
/// one phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum OnChatter {
    /// Integrate the rest of the phase on the clamp itself, kinks included
    /// (the map: correct, only slower).
    Clamp,
    /// Fail with [`MapError::SwitchChatter`] (the exact derivative, which
    /// must stop at every switch).
    Fail,
}

/// The largest step of a flight phase (s): see the module doc.
pub(crate) fn flight_h_max(flight: &Flight) -> f64 {
    let e = &flight.energy;
    let weight = e.m * flight.gravity();
    match flight.phase {
        Phase::Ascent if e.f_max >= weight => FLIGHT_H_MAX,
        _ => f64::INFINITY,
    }
}

/// Integrates the flight `sys` from `(t0, y0)` to its own event, branch by
/// branch of the thrust, stepping exactly onto `swing_end`, in steps of at
/// most `h_max` (s); accepted steps go to `observer`. Returns the event's
/// time and state.
#[allow(clippy::too_many_arguments, reason = "one phase's whole set-up")]
pub(crate) fn integrate_flight<const M: usize, S, O>(
    integrator: &mut Integrator,
    sys: &S,
    t0: f64,
    y0: State<M>,
    swing_end: Option<f64>,
    h_max: f64,
    on_chatter: OnChatter,
    observer: &mut O,
) -> Result<(f64, State<M>), MapError>
where
    S: Branched<M>,
    O: Observer<M>,
{
    let phase = sys.flight().phase;
    let mut flight = sys.flight().on_branch_at(t0, &y0);
    let (mut t, mut y, mut h0) = (t0, y0, None);
    let mut switches = 0;
    loop {
        if switches > MAX_SWITCHES {
            match on_chatter {
                OnChatter::Fail => return Err(MapError::SwitchChatter { phase, t }),
                OnChatter::Clamp => flight.branch = ThrustBranch::Clamped,
            }
        }
        let on = sys.with_flight(flight);
        let bp = swing_end.filter(|&b| b > t).map(|b| [b]);
        let span = Span {
            t_end: t0 + PHASE_TIMEOUT,
            breakpoints: bp.as_ref().map_or(&[], |b| &b[..]),
            h_max,
        };
        let out = integrator
            .solve_from(&on, t, y, span, h0, observer)
            .map_err(|source| MapError::Integrate { phase, source })?;
        match out.stop {
            Stop::Event(TRANSITION) => return Ok((out.t, out.y)),
            Stop::Event(index) => {
                (t, y, h0) = (out.t, out.y, Some(out.h_next));
                // A switch located on the far side of the phase's own event
                // (they coincide at the apex, where zd = 0 puts the
                // minimiser exactly on F_min) ends the phase here.
                let mut g = [0.0; MAX_EVENTS];
                on.guards(t, &y, &mut g);
                if g[TRANSITION] <= 0.0 {
                    return Ok((t, y));
                }
                flight = flight.after_switch(index);
                switches += 1;
            }
            Stop::End => return Err(MapError::PhaseTimeout { phase }),
        }
    }
}
