//! Events along a branch (docs/model.md §13): sign changes of test
//! functions between consecutive points, located on the branch by Brent's
//! method ([`brent_with_value`]).
//!
//! ```text
//! fold              the tangent's λ component changes sign;
//!                   located as the zero of det ∂F/∂x (the same zeros)
//! saddle_node       det(J − I)      a real eigenvalue of J crosses +1
//! period_doubling   det(J + I)      a real eigenvalue of J crosses −1
//! stroke_limit      s_max − max_compression
//! saturation        σ_phase − 0.99  (σ: fraction of the flight phase at F_max)
//! frozen_gain       |A + B K₀| − 1
//! ```
//!
//! Between two points the branch is parametrised by the coordinate `c` of
//! `(x, λ)` that changes most in the scaled norm (at a fold that is not
//! `λ`); for each trial `c` the other unknowns are solved by Newton with
//! `c` held, and the test function is evaluated there. The bracket is
//! closed to `event_tol · max(1, |λ|)` in `λ` (1e-10 by default; at a
//! fold, in `c` scaled as `λ`, where `λ` itself varies quadratically
//! less). That is the bracket's width: how well the test function is
//! known limits the event's true position more (finite differences of a
//! map accurate to ~1e-11 give test functions to ~1e-7).

use super::problem::{Branch, PointInfo, Test};
use super::tracker::{finish, solve_fixed, Failure, Geometry, Point, Settings};
use crate::solve::brent::{brent_with_value, RootError};
use serde::Serialize;

/// The flight phase of a saturation event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightPhase {
    /// Apex to touchdown.
    Descent,
    /// Liftoff to apex.
    Ascent,
}

/// What happens at an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EventKind {
    /// A turning point: the branch's `λ` reaches an extremum.
    Fold,
    /// A real eigenvalue of `J` crosses +1.
    SaddleNode,
    /// A real eigenvalue of `J` crosses −1.
    PeriodDoubling,
    /// The peak compression reaches the stroke limit `s_max`.
    StrokeLimit,
    /// The thrust saturates at `F_max` over a whole flight phase (or stops
    /// doing so).
    Saturation {
        /// Which phase.
        phase: FlightPhase,
    },
    /// The multiplier `A + B K₀` of the first point's frozen deadbeat
    /// gain crosses the unit circle.
    FrozenGain,
    /// The end of the branch.
    End,
}

impl EventKind {
    /// The name in JSON and tables.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Fold => "fold",
            EventKind::SaddleNode => "saddle_node",
            EventKind::PeriodDoubling => "period_doubling",
            EventKind::StrokeLimit => "stroke_limit",
            EventKind::Saturation { phase } => match phase {
                FlightPhase::Descent => "saturation (descent)",
                FlightPhase::Ascent => "saturation (ascent)",
            },
            EventKind::FrozenGain => "frozen_gain",
            EventKind::End => "end",
        }
    }

    fn of(test: Test) -> EventKind {
        match test {
            Test::SaddleNode => EventKind::SaddleNode,
            Test::PeriodDoubling => EventKind::PeriodDoubling,
            Test::StrokeLimit => EventKind::StrokeLimit,
            Test::SaturationDescent => EventKind::Saturation {
                phase: FlightPhase::Descent,
            },
            Test::SaturationAscent => EventKind::Saturation {
                phase: FlightPhase::Ascent,
            },
            Test::FrozenGain => EventKind::FrozenGain,
        }
    }
}

/// One located event.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Event {
    /// What happens.
    #[serde(flatten)]
    pub kind: EventKind,
    /// The parameter `λ` there.
    pub param: f64,
    /// Width in `λ` of the final bracket (0 for the end).
    pub bracket: f64,
    /// The test function at the located point (~0; 0 for the end).
    pub test: f64,
    /// Whether the bracket closed to the tolerance.
    pub located: bool,
    /// The solution there.
    #[serde(flatten)]
    pub point: PointInfo,
}

impl Event {
    /// The end of the branch at its last point.
    pub fn end(last: &Point) -> Event {
        Event {
            kind: EventKind::End,
            param: last.lambda(),
            bracket: 0.0,
            test: 0.0,
            located: true,
            point: last.info.clone(),
        }
    }
}

/// The events between the consecutive points `a` and `b`.
pub(super) fn between<P: Branch>(
    p: &mut P,
    geo: &Geometry,
    a: &Point,
    b: &Point,
    s: &Settings,
) -> Vec<Event> {
    let n = p.dim();
    let mut out = Vec::new();
    if a.tangent[n] * b.tangent[n] < 0.0 {
        out.push(locate(p, geo, a, b, s, EventKind::Fold, &|q: &Point| {
            Some(q.fold_test)
        }));
    }
    for test in Test::ALL {
        let g = move |q: &Point| q.info.tests[test.index()];
        if let (Some(ga), Some(gb)) = (g(a), g(b)) {
            if ga * gb < 0.0 {
                out.push(locate(p, geo, a, b, s, EventKind::of(test), &g));
            }
        }
    }
    out.sort_by(|x, y| {
        let t = |e: &Event| (e.param - a.lambda()).abs();
        t(x).total_cmp(&t(y))
    });
    out
}

/// The width in `λ` an event near `lambda` is bracketed to:
/// `event_tol · max(1, |λ|)`.
pub fn event_tol(s: &Settings, lambda: f64) -> f64 {
    s.event_tol * lambda.abs().max(1.0)
}

/// Why a trial point of the location failed.
enum Trial {
    Failed,
    Root,
}

impl From<RootError> for Trial {
    fn from(_: RootError) -> Trial {
        Trial::Root
    }
}

/// Locates the zero of `g` between `a` and `b` (opposite signs).
fn locate<P: Branch>(
    p: &mut P,
    geo: &Geometry,
    a: &Point,
    b: &Point,
    s: &Settings,
    kind: EventKind,
    g: &dyn Fn(&Point) -> Option<f64>,
) -> Event {
    let n = p.dim();
    let weight = |i: usize| (b.y[i] - a.y[i]).abs() / geo.scales[i];
    let c = (0..=n)
        .max_by(|&i, &j| weight(i).total_cmp(&weight(j)))
        .unwrap_or(n);
    // The tolerance in λ, expressed in c's units through the scales.
    let tol = event_tol(s, a.lambda());
    // Half of it: Brent closes its bracket to xtol + 4ε|c|.
    let xtol = 0.5 * tol * geo.scales[c] / geo.scales[n];
    let (c0, c1) = (a.y[c], b.y[c]);
    let (g0, g1) = (g(a).unwrap_or(f64::NAN), g(b).unwrap_or(f64::NAN));
    let mut trials: Vec<(f64, f64, Point)> = Vec::new();
    let mut f = |cv: f64| -> Result<f64, Trial> {
        let frac = if c1 != c0 { (cv - c0) / (c1 - c0) } else { 0.5 };
        let guess: Vec<f64> =
            a.y.iter()
                .zip(&b.y)
                .map(|(u, v)| u + frac * (v - u))
                .collect();
        let fail = |e: Failure| match e {
            Failure::Eval(_) | Failure::Newton(_) => Trial::Failed,
        };
        let (y, it) = solve_fixed(p, &guess, c, cv, s).map_err(fail)?;
        let q = finish(p, geo, y, &a.tangent, it).map_err(fail)?;
        let v = g(&q).ok_or(Trial::Failed)?;
        trials.push((cv, v, q));
        Ok(v)
    };
    let found = brent_with_value(&mut f, c0, c1, g0, g1, xtol);
    // The bracket: the nearest trial (or end) of the other sign.
    let mut ends: Vec<(f64, f64, f64)> = vec![(c0, g0, a.lambda()), (c1, g1, b.lambda())];
    ends.extend(trials.iter().map(|(cv, v, q)| (*cv, *v, q.lambda())));
    match found {
        Ok((root, value)) => {
            let here = trials
                .iter()
                .rev()
                .find(|t| t.0 == root)
                .map(|t| t.2.clone());
            let (point, lambda) = match here {
                Some(q) => (q.info.clone(), q.lambda()),
                // The root is an end point itself.
                None if root == c0 => (a.info.clone(), a.lambda()),
                None => (b.info.clone(), b.lambda()),
            };
            // An exact zero is its own bracket.
            let other = ends
                .iter()
                .filter(|e| e.1 * value < 0.0)
                .min_by(|x, y| (x.0 - root).abs().total_cmp(&(y.0 - root).abs()));
            let bracket = other.map_or(0.0, |o| (o.2 - lambda).abs());
            Event {
                kind,
                param: lambda,
                bracket,
                test: value,
                located: bracket <= tol,
                point,
            }
        }
        Err(_) => {
            // The trial solves failed: the best estimate is the secant.
            let (q, v) = if g0.abs() <= g1.abs() {
                (a, g0)
            } else {
                (b, g1)
            };
            let span = (b.lambda() - a.lambda()).abs();
            Event {
                kind,
                param: q.lambda(),
                bracket: span,
                test: v,
                located: false,
                point: q.info.clone(),
            }
        }
    }
}
