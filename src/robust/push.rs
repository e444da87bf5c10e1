//! The largest recoverable push: for a push of a given duration and
//! direction placed at the fraction `phase ∈ [0, 1)` of the steady hop's
//! period after an apex of the steady hop (docs/model.md §14), the largest
//! force after which the run recovers, by the criterion of
//! [`assess`] counted from the first apex after the push, found by
//! bracketing and bisection:
//!
//! ```text
//! steady hop   an undisturbed run from the target apex; the anchor is its
//!              ANCHOR-th apex after the start, the period the time to the next
//! push start   t = t_anchor + phase · period
//! bracket      F = 0 must recover; F = 10, 20, 40, … N until one does not (≤ MAX_FORCE)
//! bisection    halve [F_ok, F_fail] until F_fail − F_ok ≤ RESOLUTION; max_force = F_ok
//! ```
//!
//! Each run lasts from the start to [`DURATION`] after the push ends. The
//! reason of a point is the verdict on `F_fail`, the smallest failing
//! force found: what fails just above the limit. The set of forces that
//! recover need not be an interval; the bisection finds one edge of it, the
//! first above the bracket's last recovering force.

use super::closed_loop::ClosedLoop;
use super::criterion::{assess, Limits, Reason, Recovery, DURATION};
use crate::controller::Target;
use crate::sim::{FallCause, Push, Scenario, ScenarioError, SimResult};
use rayon::prelude::*;
use serde::Serialize;

/// The apex of the steady hop pushes are placed after (counted after the
/// start): late enough that the start has settled.
pub const ANCHOR: usize = 3;
/// The first force tried above zero (N).
pub const FIRST_BRACKET: f64 = 10.0;
/// The largest force tried (N).
pub const MAX_FORCE: f64 = 1e4;
/// Width of the final bracket (N).
pub const RESOLUTION: f64 = 0.1;

/// Which way a push acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Along +x, with the hop's motion.
    Forward,
    /// Along −x.
    Backward,
    /// Along +y (the 3-D model).
    Sideways,
}

impl Direction {
    /// The unit force `(x, y)`.
    pub fn unit(self) -> [f64; 2] {
        match self {
            Direction::Forward => [1.0, 0.0],
            Direction::Backward => [-1.0, 0.0],
            Direction::Sideways => [0.0, 1.0],
        }
    }

    /// The direction as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::Sideways => "sideways",
        }
    }

    /// Whether the push needs the 3-D model.
    pub fn lateral(self) -> bool {
        self == Direction::Sideways
    }
}

/// What pushes a push-limit search tries.
#[derive(Clone, Debug, PartialEq)]
pub struct PushRequest {
    /// How long each push lasts (s).
    pub duration: f64,
    /// Where each starts, as fractions of the period after the anchor
    /// apex, each in `[0, 1)`.
    pub phases: Vec<f64>,
    /// Which way.
    pub direction: Direction,
}

/// The steady hop pushes are placed on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SteadyHop {
    /// Time of the anchor apex (s).
    pub t_apex: f64,
    /// Period of the hop (s): from the anchor apex to the next.
    pub period: f64,
}

/// The limit at one phase.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PushPoint {
    /// The phase (-).
    pub phase: f64,
    /// When the push starts (s from the start of the run).
    pub t: f64,
    /// The largest force found to recover (N); `None` when the undisturbed
    /// run does not (`reason` says why).
    pub max_force: Option<f64>,
    /// The smallest force found not to recover (N); `None` when every force
    /// up to [`MAX_FORCE`] recovered.
    pub min_failing: Option<f64>,
    /// Why the run pushed with `min_failing` did not recover.
    pub reason: Option<Reason>,
}

/// Why a push-limit search could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PushError {
    /// A run cannot be started as asked.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The undisturbed run has too few apexes to place a push.
    #[error(
        "the undisturbed run reached {apexes} apexes in {seconds} s, fewer than the {needed} a \
         push is placed with{}",
        fell.map_or(String::new(), |c| format!(" (it fell: {})", c.name()))
    )]
    NoSteadyHop {
        /// Apexes reached.
        apexes: usize,
        /// Length of the run (s).
        seconds: f64,
        /// Apexes needed.
        needed: usize,
        /// How it fell, if it did.
        fell: Option<FallCause>,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// Why not.
        message: String,
    },
}

/// A scenario refused is input; a run without a steady hop or threads that
/// cannot start are not.
impl crate::ErrorClass for PushError {
    fn is_input(&self) -> bool {
        match self {
            PushError::Scenario(e) => e.is_input(),
            PushError::NoSteadyHop { .. } | PushError::Threads { .. } => false,
        }
    }
}

/// The steady hop of `closed_loop` at `target`, started at the target apex.
pub fn steady_hop(closed_loop: &ClosedLoop<'_>, target: Target) -> Result<SteadyHop, PushError> {
    let seconds = 8.0;
    let r = closed_loop.run(&Scenario::new(seconds, target))?;
    match (r.apexes.get(ANCHOR - 1), r.apexes.get(ANCHOR)) {
        (Some(a), Some(b)) if !r.fell => Ok(SteadyHop {
            t_apex: a.t,
            period: b.t - a.t,
        }),
        _ => Err(PushError::NoSteadyHop {
            apexes: r.apexes.len(),
            seconds,
            needed: ANCHOR + 1,
            fell: r.failure.map(|e| e.cause()),
        }),
    }
}

/// The verdict on a run pushed with `force` (N) along `direction` from
/// `start` (s) for `duration` (s), judged from the first apex after the
/// push.
pub fn pushed(
    closed_loop: &ClosedLoop<'_>,
    target: Target,
    push: Push,
) -> Result<Recovery, ScenarioError> {
    let end = push.start + push.duration;
    let mut s = Scenario::new(end + DURATION, target);
    s.pushes.push(push);
    s.record = true;
    let r = closed_loop.run(&s)?;
    Ok(judge(&r, end, &target, &Limits::of(closed_loop.params)))
}

/// [`assess`] from the first apex after `end`.
fn judge(r: &SimResult, end: f64, target: &Target, limits: &Limits) -> Recovery {
    match r.apexes.iter().find(|a| a.t > end) {
        Some(&first) => assess(r, first, first.t, target, limits),
        // No apex after the push: it fell, or the run ended in that hop.
        None => Recovery {
            recovered: false,
            hops: None,
            reason: Some(
                r.failure
                    .map_or(Reason::Timeout, |e| Reason::Fall(e.cause())),
            ),
            apexes: 0,
            last: super::criterion::start_apex(target.h_d, target.v_x),
        },
    }
}

/// The push of `force` (N) along `direction` at `t` for `duration`.
fn push_of(direction: Direction, force: f64, t: f64, duration: f64) -> Push {
    let u = direction.unit();
    Push {
        force: [force * u[0], force * u[1]],
        start: t,
        duration,
    }
}

/// The limit at `phase` on `steady`.
pub fn limit_at(
    closed_loop: &ClosedLoop<'_>,
    target: Target,
    steady: SteadyHop,
    request: &PushRequest,
    phase: f64,
) -> Result<PushPoint, ScenarioError> {
    let t = steady.t_apex + phase * steady.period;
    let at = |f: f64| {
        pushed(
            closed_loop,
            target,
            push_of(request.direction, f, t, request.duration),
        )
    };
    let point = |max_force, min_failing, reason| PushPoint {
        phase,
        t,
        max_force,
        min_failing,
        reason,
    };
    let none = at(0.0)?;
    if !none.recovered {
        return Ok(point(None, Some(0.0), none.reason));
    }
    let (mut ok, mut fail) = (0.0, FIRST_BRACKET);
    let mut verdict = at(fail)?;
    while verdict.recovered {
        ok = fail;
        if fail >= MAX_FORCE {
            return Ok(point(Some(ok), None, None));
        }
        fail = (2.0 * fail).min(MAX_FORCE);
        verdict = at(fail)?;
    }
    while fail - ok > RESOLUTION {
        let mid = 0.5 * (ok + fail);
        let v = at(mid)?;
        if v.recovered {
            ok = mid;
        } else {
            fail = mid;
            verdict = v;
        }
    }
    Ok(point(Some(ok), Some(fail), verdict.reason))
}

/// The limits at every phase of `request`, in order, on `threads` workers
/// (each phase independent: the result does not depend on their number).
pub fn push_limits(
    closed_loop: &ClosedLoop<'_>,
    target: Target,
    request: &PushRequest,
    threads: usize,
) -> Result<(SteadyHop, Vec<PushPoint>), PushError> {
    let steady = steady_hop(closed_loop, target)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PushError::Threads {
            threads,
            message: e.to_string(),
        })?;
    let points: Result<Vec<PushPoint>, ScenarioError> = pool.install(|| {
        request
            .phases
            .par_iter()
            .map(|&phase| limit_at(closed_loop, target, steady, request, phase))
            .collect()
    });
    Ok((steady, points?))
}
