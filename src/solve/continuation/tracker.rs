//! Pseudo-arclength continuation (Keller 1977; Allgower & Georg,
//! *Introduction to Numerical Continuation Methods*, 1990, ch. 2–6) of a
//! [`Branch`]:
//!
//! ```text
//! y = (x, λ) ∈ Rᴺ⁺¹,   ⟨a, b⟩ = Σ aᵢ bᵢ / sᵢ²   (s: the unknowns' scales,
//!                                               s_λ = |to − from|)
//! tangent:   [F_x F_λ; tₖᵀ W] tₖ₊₁ = (0, 1),  ‖tₖ₊₁‖ = 1,  ⟨tₖ₊₁, tₖ⟩ > 0
//! predictor: ŷ = yₖ + Δs tₖ
//! corrector: Newton on  F(y) = 0,  ⟨tₖ, y − ŷ⟩ = 0   (the bordered system)
//! step:      Δs × 1.5 after ≤ 2 Newton steps, × 0.6 after ≥ 5, halved on a
//!            failure or a turn of the tangent by more than 25°
//! ```
//!
//! The branch stops when it reaches `to` (its last point solved at
//! `λ = to` exactly), when it turns back at a fold and returns past `from`,
//! at its first fold if asked to ([`Settings::stop_at_fold`]), at the most
//! points allowed, or when the step falls below its minimum
//! (the orbit lost: `F` cannot be evaluated there; or the step too small:
//! Newton does not converge). Events between consecutive points are
//! located by [`super::events`].

use super::events::{self, Event, EventKind};
use super::linalg;
use super::problem::{Branch, Jacobian, PointInfo};
use crate::ErrorClass;
use serde::Serialize;

/// How the branch is followed. Step lengths are in the scaled arclength
/// norm (1 is the whole range `|to − from|` in `λ`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// First step (> 0).
    pub ds: f64,
    /// Smallest step before the branch is given up (> 0).
    pub ds_min: f64,
    /// Largest step (≥ `ds`).
    pub ds_max: f64,
    /// Most points on the branch (≥ 2).
    pub max_points: usize,
    /// Newton stops at `‖F‖∞ ≤ tol`.
    pub tol: f64,
    /// Most Newton steps of one correction.
    pub max_iter: usize,
    /// Width in `λ` to which events are bracketed, relative to `|λ|` when
    /// that is above 1.
    pub event_tol: f64,
    /// End the branch at its first fold instead of turning round it.
    pub stop_at_fold: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            ds: 0.02,
            ds_min: 1e-6,
            ds_max: 0.05,
            max_points: 500,
            tol: 1e-10,
            max_iter: 12,
            event_tol: 1e-10,
            stop_at_fold: false,
        }
    }
}

/// Why the settings or the range were refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ContinuationError {
    /// A setting breaks its rule.
    #[error("invalid continuation setting {name} = {value}: {rule}")]
    InvalidSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
    /// The range is empty or not finite.
    #[error(
        "the range from {from} to {to} is empty or not finite: give two different finite values"
    )]
    EmptyRange {
        /// Start.
        from: f64,
        /// End.
        to: f64,
    },
    /// No solution at the start.
    #[error("no solution at the start λ = {lambda}: {cause}")]
    Start {
        /// The start value.
        lambda: f64,
        /// Why.
        cause: String,
    },
}

/// Settings and ranges are input; a start without a solution is not.
impl ErrorClass for ContinuationError {
    fn is_input(&self) -> bool {
        !matches!(self, ContinuationError::Start { .. })
    }
}

/// Why the branch ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Stop {
    /// The branch reached the end of the range.
    ReachedEnd {
        /// `to`.
        param: f64,
    },
    /// The branch turned back at a fold and returned past the start.
    TurnedBack {
        /// Where it turned (the last fold located).
        fold: Option<f64>,
        /// `from`, where it ended.
        param: f64,
    },
    /// The branch reached a fold and was asked to stop there
    /// ([`Settings::stop_at_fold`]).
    Fold {
        /// Where the fold is.
        param: f64,
    },
    /// The most points allowed were computed.
    MaxPoints {
        /// The last point's parameter.
        param: f64,
        /// The limit.
        points: usize,
    },
    /// Newton did not converge with the smallest step.
    StepTooSmall {
        /// The last point's parameter.
        param: f64,
        /// The step that failed.
        ds: f64,
        /// The last failure.
        cause: String,
    },
    /// `F` could not be evaluated beyond the last point even with the
    /// smallest step: the solution ceases to exist there (or leaves the
    /// model's domain).
    OrbitLost {
        /// The last point's parameter.
        param: f64,
        /// Why `F` failed.
        cause: String,
    },
}

impl Stop {
    /// Whether the branch ended for a reason of its own (the end, a return
    /// past the start, the point limit, or the orbit ceasing to exist), not
    /// because Newton failed with the smallest step.
    pub fn completed(&self) -> bool {
        !matches!(self, Stop::StepTooSmall { .. })
    }

    /// The parameter where the branch ended.
    pub fn param(&self) -> f64 {
        match *self {
            Stop::ReachedEnd { param }
            | Stop::TurnedBack { param, .. }
            | Stop::Fold { param }
            | Stop::MaxPoints { param, .. }
            | Stop::StepTooSmall { param, .. }
            | Stop::OrbitLost { param, .. } => param,
        }
    }
}

/// `x` to 10 significant digits, trailing zeros dropped (`2000`,
/// `66.30549523`): the parameters the stop and event sentences name.
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if !(1e-4..1e9).contains(&x.abs()) {
        let s = format!("{x:.9e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        return format!("{m}e{e}");
    }
    let decimals = (9 - x.abs().log10().floor() as i32).clamp(0, 17) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

impl core::fmt::Display for Stop {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Stop::ReachedEnd { param } => {
                write!(f, "reached the end of the range at {}", short(*param))
            }
            Stop::TurnedBack { fold, param } => match fold {
                Some(fold) => write!(
                    f,
                    "turned back at the fold at {} and returned to the start {}",
                    short(*fold),
                    short(*param)
                ),
                None => write!(f, "turned back and returned to the start {}", short(*param)),
            },
            Stop::Fold { param } => write!(
                f,
                "stopped at the fold at {} (the branch turns back there)",
                short(*param)
            ),
            Stop::MaxPoints { param, points } => write!(
                f,
                "stopped after {points} points (the most allowed) at {}",
                short(*param)
            ),
            Stop::StepTooSmall { param, ds, cause } => write!(
                f,
                "the step fell below its minimum ({ds:.1e}) after {}: Newton does not \
                 converge there ({cause})",
                short(*param)
            ),
            Stop::OrbitLost { param, cause } => {
                write!(f, "the orbit was lost after {}: {cause}", short(*param))
            }
        }
    }
}

/// One solution on the branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// `(x, λ)`.
    pub y: Vec<f64>,
    /// The unit tangent (scaled norm), oriented along the branch.
    pub tangent: Vec<f64>,
    /// `det ∂F/∂x`: its sign change is the fold's.
    pub fold_test: f64,
    /// What the solution reports.
    pub info: PointInfo,
    /// Newton steps its correction took.
    pub iterations: usize,
}

impl Point {
    /// `λ`.
    pub fn lambda(&self) -> f64 {
        self.y[self.y.len() - 1]
    }
}

/// A followed branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Continuation {
    /// The points, in order along the branch.
    pub points: Vec<Point>,
    /// The events located between them, in order, the last the `end`.
    pub events: Vec<Event>,
    /// Why it ended.
    pub stop: Stop,
}

/// The scaled geometry of one continuation: weights `1/sᵢ²`.
pub(super) struct Geometry {
    pub(super) scales: Vec<f64>,
}

impl Geometry {
    pub(super) fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.scales)
            .map(|((a, b), s)| a * b / (s * s))
            .sum()
    }
}

/// A correction that failed.
pub(super) enum Failure {
    /// `F` or a report failed.
    Eval(String),
    /// Newton did not converge or met a singular matrix.
    Newton(String),
}

/// Follows the branch of `problem` through `(x0, from)` towards `to`;
/// `x0` is a guess, corrected at `λ = from` first.
pub fn continue_branch<P: Branch>(
    problem: &mut P,
    x0: &[f64],
    from: f64,
    to: f64,
    settings: &Settings,
    mut progress: impl FnMut(&Point),
) -> Result<Continuation, ContinuationError> {
    check(settings, from, to)?;
    let mut scales = problem.scales();
    scales.push((to - from).abs());
    let geo = Geometry { scales };
    let n = problem.dim();
    let mut y0 = x0.to_vec();
    y0.push(from);
    let start = solve_fixed(problem, &y0, n, from, settings).map_err(|e| {
        let (Failure::Eval(cause) | Failure::Newton(cause)) = e;
        ContinuationError::Start {
            lambda: from,
            cause,
        }
    })?;
    let mut seed = vec![0.0; n + 1];
    seed[n] = (to - from).signum();
    let first = finish(problem, &geo, start.0, &seed, start.1).map_err(|e| {
        let (Failure::Eval(cause) | Failure::Newton(cause)) = e;
        ContinuationError::Start {
            lambda: from,
            cause,
        }
    })?;
    problem.started(&first.info);
    progress(&first);
    let dir = (to - from).signum();
    let mut points = vec![first];
    let mut events: Vec<Event> = Vec::new();
    let mut ds = settings.ds;
    let stop = loop {
        let prev = &points[points.len() - 1];
        if points.len() >= settings.max_points {
            break Stop::MaxPoints {
                param: prev.lambda(),
                points: points.len(),
            };
        }
        // A step whose prediction leaves the range lands on its end
        // directly, so that no point is solved outside it.
        let predicted = prev.lambda() + ds * prev.tangent[n];
        let mut landed = None;
        let candidate = if (predicted - to) * dir > 0.0 || (predicted - from) * dir < 0.0 {
            let past_end = (predicted - to) * dir > 0.0;
            landed = Some(past_end);
            let at = if past_end { to } else { from };
            let pred = Point {
                y: prev
                    .y
                    .iter()
                    .zip(&prev.tangent)
                    .map(|(y, t)| y + ds * t)
                    .collect(),
                ..prev.clone()
            };
            land(problem, &geo, prev, &pred, at, settings)
        } else {
            step(problem, &geo, prev, ds, settings)
        };
        let (next, boundary) = match candidate {
            Ok(next) if landed.is_some() => (next, landed),
            Ok(next) => {
                let l = next.lambda();
                let past_end = (l - to) * dir > 0.0;
                let past_start = (l - from) * dir < 0.0;
                if past_end || past_start {
                    let at = if past_end { to } else { from };
                    match land(problem, &geo, prev, &next, at, settings) {
                        Ok(p) => (p, Some(past_end)),
                        Err(Failure::Eval(cause) | Failure::Newton(cause)) => {
                            break Stop::OrbitLost {
                                param: prev.lambda(),
                                cause: format!("no solution at the end of the range {at}: {cause}"),
                            };
                        }
                    }
                } else {
                    (next, None)
                }
            }
            Err(e) => {
                ds *= 0.5;
                if ds < settings.ds_min {
                    let param = prev.lambda();
                    break match e {
                        Failure::Eval(cause) => Stop::OrbitLost { param, cause },
                        Failure::Newton(cause) => Stop::StepTooSmall {
                            param,
                            ds: 2.0 * ds,
                            cause,
                        },
                    };
                }
                continue;
            }
        };
        if next.iterations <= 2 {
            ds = (ds * 1.5).min(settings.ds_max);
        } else if next.iterations >= 5 {
            ds = (ds * 0.6).max(settings.ds_min);
        }
        let prev = &points[points.len() - 1];
        let found = events::between(problem, &geo, prev, &next, settings);
        let fold = found
            .iter()
            .find(|e| e.kind == EventKind::Fold)
            .map(|e| e.param);
        events.extend(found);
        if let (true, Some(param)) = (settings.stop_at_fold, fold) {
            // The point past the fold is kept: the branch is drawn to it.
            progress(&next);
            points.push(next);
            break Stop::Fold { param };
        }
        progress(&next);
        let param = next.lambda();
        points.push(next);
        match boundary {
            Some(true) => break Stop::ReachedEnd { param: to },
            Some(false) => {
                let fold = events
                    .iter()
                    .rev()
                    .find(|e| e.kind == EventKind::Fold)
                    .map(|e| e.param);
                break Stop::TurnedBack { fold, param };
            }
            None => {}
        }
    };
    let last = &points[points.len() - 1];
    events.push(Event::end(last));
    Ok(Continuation {
        points,
        events,
        stop,
    })
}

fn check(s: &Settings, from: f64, to: f64) -> Result<(), ContinuationError> {
    if !(from.is_finite() && to.is_finite() && from != to) {
        return Err(ContinuationError::EmptyRange { from, to });
    }
    let bad = |name, value, rule| Err(ContinuationError::InvalidSetting { name, value, rule });
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(s.ds) {
        return bad("ds", s.ds, "must be finite and > 0");
    }
    if !positive(s.ds_min) || s.ds_min > s.ds {
        return bad("ds_min", s.ds_min, "must be > 0 and at most ds");
    }
    if !positive(s.ds_max) || s.ds_max < s.ds {
        return bad("ds_max", s.ds_max, "must be finite and at least ds");
    }
    if s.max_points < 2 {
        return bad("max_points", s.max_points as f64, "must be at least 2");
    }
    if !positive(s.tol) || !positive(s.event_tol) {
        return bad("tol", s.tol.min(s.event_tol), "must be finite and > 0");
    }
    if s.max_iter == 0 {
        return bad("max_iter", 0.0, "must be at least 1");
    }
    Ok(())
}

/// The max-norm of `F` at `y`.
fn residual_norm<P: Branch>(p: &mut P, y: &[f64]) -> Result<(Vec<f64>, f64), Failure> {
    let n = p.dim();
    let r = p
        .residual(&y[..n], y[n])
        .map_err(|e| Failure::Eval(e.to_string()))?;
    let norm = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if norm.is_finite() {
        Ok((r, norm))
    } else {
        Err(Failure::Eval("the residual is not finite".into()))
    }
}

fn jacobian<P: Branch>(p: &mut P, y: &[f64]) -> Result<Jacobian, Failure> {
    let n = p.dim();
    p.jacobian(&y[..n], y[n])
        .map_err(|e| Failure::Eval(e.to_string()))
}

/// Newton on `F(y) = 0` with the unknown `c` of `y` held at `value`, from
/// `guess`; the solution and the steps taken.
pub(super) fn solve_fixed<P: Branch>(
    p: &mut P,
    guess: &[f64],
    c: usize,
    value: f64,
    s: &Settings,
) -> Result<(Vec<f64>, usize), Failure> {
    let n = p.dim();
    let mut y = guess.to_vec();
    y[c] = value;
    let (mut r, mut norm) = residual_norm(p, &y)?;
    let mut iterations = 0;
    while norm > s.tol {
        if iterations >= s.max_iter {
            return Err(Failure::Newton(format!(
                "the residual {norm:.1e} is still above {:.0e} after {} Newton steps",
                s.tol, s.max_iter
            )));
        }
        let j = jacobian(p, &y)?;
        let a: linalg::Matrix = (0..n)
            .map(|i| {
                (0..=n)
                    .filter(|&k| k != c)
                    .map(|k| if k < n { j.fx[i][k] } else { j.fl[i] })
                    .collect()
            })
            .collect();
        let d = linalg::solve(a, r.iter().map(|v| -v).collect())
            .ok_or_else(|| Failure::Newton("the Jacobian is singular".into()))?;
        let mut it = d.into_iter();
        for (k, yk) in y.iter_mut().enumerate() {
            if k != c {
                *yk += it.next().unwrap_or(0.0);
            }
        }
        iterations += 1;
        (r, norm) = residual_norm(p, &y)?;
    }
    Ok((y, iterations))
}

/// The point at the solution `y`: its tangent (oriented along `prev_t`),
/// fold test and report.
pub(super) fn finish<P: Branch>(
    p: &mut P,
    geo: &Geometry,
    y: Vec<f64>,
    prev_t: &[f64],
    iterations: usize,
) -> Result<Point, Failure> {
    let n = p.dim();
    let j = jacobian(p, &y)?;
    let a = bordered(&j, geo, prev_t);
    let mut rhs = vec![0.0; n + 1];
    rhs[n] = 1.0;
    let mut t = linalg::solve(a, rhs)
        .ok_or_else(|| Failure::Newton("the bordered system is singular".into()))?;
    let norm = geo.dot(&t, &t).sqrt();
    for v in &mut t {
        *v /= norm;
    }
    if geo.dot(&t, prev_t) < 0.0 {
        for v in &mut t {
            *v = -*v;
        }
    }
    let fold_test = linalg::det(j.fx.clone());
    let info = p
        .inspect(&y[..n], y[n])
        .map_err(|e| Failure::Eval(e.to_string()))?;
    Ok(Point {
        y,
        tangent: t,
        fold_test,
        info,
        iterations,
    })
}

/// `[F_x F_λ; (W t)ᵀ]`.
fn bordered(j: &Jacobian, geo: &Geometry, t: &[f64]) -> linalg::Matrix {
    let n = j.fl.len();
    let mut a: linalg::Matrix = (0..n)
        .map(|i| {
            let mut row = j.fx[i].clone();
            row.push(j.fl[i]);
            row
        })
        .collect();
    a.push(
        t.iter()
            .zip(&geo.scales)
            .map(|(t, s)| t / (s * s))
            .collect(),
    );
    a
}

/// Predictor and corrector from `prev` with step `ds`.
fn step<P: Branch>(
    p: &mut P,
    geo: &Geometry,
    prev: &Point,
    ds: f64,
    s: &Settings,
) -> Result<Point, Failure> {
    let pred: Vec<f64> = prev
        .y
        .iter()
        .zip(&prev.tangent)
        .map(|(y, t)| y + ds * t)
        .collect();
    let mut y = pred.clone();
    let (mut r, mut norm) = residual_norm(p, &y)?;
    let mut iterations = 0;
    while norm > s.tol {
        if iterations >= s.max_iter {
            return Err(Failure::Newton(format!(
                "the residual {norm:.1e} is still above {:.0e} after {} Newton steps",
                s.tol, s.max_iter
            )));
        }
        let j = jacobian(p, &y)?;
        let a = bordered(&j, geo, &prev.tangent);
        let diff: Vec<f64> = y.iter().zip(&pred).map(|(a, b)| a - b).collect();
        let mut rhs: Vec<f64> = r.iter().map(|v| -v).collect();
        rhs.push(-geo.dot(&prev.tangent, &diff));
        let d = linalg::solve(a, rhs)
            .ok_or_else(|| Failure::Newton("the bordered system is singular".into()))?;
        for (yk, dk) in y.iter_mut().zip(d) {
            *yk += dk;
        }
        iterations += 1;
        (r, norm) = residual_norm(p, &y)?;
    }
    let point = finish(p, geo, y, &prev.tangent, iterations)?;
    // A tangent that turns by more than 25° in one step: too long a step.
    if geo.dot(&point.tangent, &prev.tangent) < 25f64.to_radians().cos() && ds > s.ds_min {
        return Err(Failure::Newton(
            "the tangent turned by more than 25° in one step".into(),
        ));
    }
    Ok(point)
}

/// The point at `λ = at` between `prev` and `next` (which lies beyond it).
fn land<P: Branch>(
    p: &mut P,
    geo: &Geometry,
    prev: &Point,
    next: &Point,
    at: f64,
    s: &Settings,
) -> Result<Point, Failure> {
    let n = p.dim();
    let (l0, l1) = (prev.lambda(), next.lambda());
    let f = if l1 != l0 { (at - l0) / (l1 - l0) } else { 1.0 };
    let guess: Vec<f64> = prev
        .y
        .iter()
        .zip(&next.y)
        .map(|(a, b)| a + f * (b - a))
        .collect();
    let (y, iterations) = solve_fixed(p, &guess, n, at, s)?;
    finish(p, geo, y, &prev.tangent, iterations)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::continuation::problem::Test;

    /// The unit circle `x² + λ² − 1 = 0`, with `x − 0.5` as a test
    /// function: folds at `λ = ±1` (x = 0), the test's zero at
    /// `λ = √0.75`.
    struct Circle;

    impl Branch for Circle {
        type Error = String;
        fn dim(&self) -> usize {
            1
        }
        fn residual(&mut self, x: &[f64], l: f64) -> Result<Vec<f64>, String> {
            Ok(vec![x[0] * x[0] + l * l - 1.0])
        }
        fn scales(&self) -> Vec<f64> {
            vec![1.0]
        }
        fn fd_steps(&self, _x: &[f64], _l: f64) -> (Vec<f64>, f64) {
            (vec![1e-5], 1e-5)
        }
        fn inspect(&mut self, x: &[f64], _l: f64) -> Result<PointInfo, String> {
            let mut tests = [None; 6];
            tests[Test::SaddleNode.index()] = Some(x[0] - 0.5);
            Ok(PointInfo {
                z_star: x[0],
                u_star: 0.0,
                a: None,
                b: None,
                k: None,
                eigenvalues: Vec::new(),
                stable: true,
                max_compression: None,
                saturated: None,
                frozen_multiplier: None,
                warnings: Vec::new(),
                jacobian: crate::solve::s2s::JacobianMethod::Fd,
                tests,
            })
        }
    }

    /// From (x, λ) = (1, 0) towards λ = 2 the branch turns at the fold
    /// λ = 1 and returns to λ = 0 at x = −1; the fold and the test's zero
    /// are where the circle puts them. (Central differences of a quadratic
    /// are exact, so the only errors are Newton's and the bracket's.)
    #[test]
    fn the_unit_circle_folds_where_it_must() {
        let c = continue_branch(&mut Circle, &[0.9], 0.0, 2.0, &Settings::default(), |_| {})
            .expect("branch");
        let fold: Vec<&Event> = c
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Fold)
            .collect();
        assert_eq!(fold.len(), 1);
        assert!((fold[0].param - 1.0).abs() < 1e-10, "{}", fold[0].param);
        assert!(fold[0].point.z_star.abs() < 1e-5);
        let sn: Vec<&Event> = c
            .events
            .iter()
            .filter(|e| e.kind == EventKind::SaddleNode)
            .collect();
        // x falls from 1 through 0.5 once, at λ = √0.75.
        assert_eq!(sn.len(), 1, "{:?}", c.events);
        assert!(
            (sn[0].param - 0.75f64.sqrt()).abs() < 1e-10,
            "{}",
            sn[0].param
        );
        assert!(sn[0].located && sn[0].test.abs() < 1e-9, "{:?}", sn[0]);
        assert!(matches!(c.stop, Stop::TurnedBack { param, .. } if param == 0.0));
        let last = &c.points[c.points.len() - 1];
        assert!((last.y[0] + 1.0).abs() < 1e-10 && last.y[1] == 0.0);
    }
}
