//! Periodic orbits (docs/model.md §6): the fixed points of the Poincaré map.
//!
//! For a request `(h_d, v_d)` find `(z*, u*)` with
//!
//! ```text
//! r(z, u) = ( z' − z ,  xd' − v_d ) = 0,   (z', xd') = P(z, v_d, u; h_d)
//! ```
//!
//! by Newton's method ([`newton`]: a central-difference
//! Jacobian of four map evaluations, reused with Broyden's update while the
//! residual contracts, and a backtracking line search on `‖r‖∞`), stopping
//! at `‖r‖∞ ≤ 1e-9` (metres and metres per second mixed, as docs/model.md states
//! it). The apex height is an unknown, so a request the thrust bounds cannot
//! sustain shows honestly as `z* < h_d`.
//!
//! First guess: `z = h_d` and the neutral-point angle
//! `u0 = asin(v_d T_s / (2 l0))`, `T_s = π sqrt(m/k)`. If Newton fails from
//! there, or lands more than 1 cm off `h_d` (the map has spurious fixed
//! points whose apex skims just above touchdown height), the solve is
//! repeated by continuation in `v_d` out of the in-place orbit `u* = 0`.
//!
//! An orbit more than 1 cm off `h_d` is flagged: *spurious* when its apex
//! skims less than 1 cm above the touchdown height after a given first
//! guess, *unreachable* when it lies below `h_d` with the thrust at `F_max`,
//! or collapses onto the touchdown height from the default guess and
//! continuation alike.

use super::fd::FdSteps;
use super::newton;
use super::newton::NewtonStop;
use super::s2s::JacobianMethod;
use crate::model::map::{Apex, ApexMap, MapError, StepReport};
use crate::ErrorClass;
use serde::Serialize;

/// Residual max-norm at which Newton stops (docs/model.md §6).
pub const RESIDUAL_TOL: f64 = 1e-9;

/// An orbit whose apex misses `h_d` by more than this is flagged (m).
pub const HEIGHT_WARN: f64 = 0.01;

/// Settings of the orbit solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Stop when `‖r‖∞` is at most this.
    pub tol: f64,
    /// Most Newton iterations.
    pub max_iter: usize,
    /// Finite-difference steps.
    pub fd: FdSteps,
    /// How the S2S linearisation after the solve is computed (Newton
    /// itself always uses central differences).
    pub jacobian: JacobianMethod,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            tol: RESIDUAL_TOL,
            max_iter: 40,
            fd: FdSteps::default(),
            jacobian: JacobianMethod::Fd,
        }
    }
}

/// A requested orbit: desired apex height and forward velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OrbitRequest {
    /// Desired apex height `h_d` (m).
    pub h_d: f64,
    /// Desired apex forward velocity `v_d` (m/s).
    pub v_d: f64,
}

/// Where Newton starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Guess {
    /// `z = h_d`, `u = asin(v_d T_s / (2 l0))`, then continuation if needed.
    NeutralPoint,
    /// A given starting point (e.g. a neighbour's solution) (m), (rad).
    At { z: f64, u: f64 },
    /// A neighbour's solution with the residual Jacobian `∂r/∂(z, u)` there
    /// (see [`S2s::residual_jacobian`](super::s2s::S2s::residual_jacobian)), reused as Newton's first Jacobian and
    /// recomputed if it stops serving.
    Near {
        z: f64,
        u: f64,
        jacobian: [[f64; 2]; 2],
    },
}

/// Something about a converged orbit the user should know.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum OrbitWarning {
    /// The apex is below `h_d` by more than 1 cm, well clear of the
    /// touchdown height with the thrust at `F_max`, or collapsed onto the
    /// touchdown height although the default guess and continuation were
    /// tried: the thrust bounds cannot sustain the request.
    Unreachable { height_error: f64 },
    /// The apex misses `h_d` by more than 1 cm and skims less than 1 cm
    /// above the touchdown height, or misses it without the thrust
    /// saturating: a spurious fixed point of the map.
    Spurious { height_error: f64, clearance: f64 },
    /// The leg compresses beyond the stroke limit.
    StrokeExceeded { max_compression: f64, s_max: f64 },
    /// The step's energy does not balance (thrust work against damper and
    /// spring losses) to [`ENERGY_TOL`] of the energy scale: the
    /// integration is too loose for this orbit, which is then not
    /// converged.
    EnergyImbalance { imbalance: f64, scale: f64 },
}

/// Largest energy imbalance of a converged orbit, relative to the energy
/// scale `max(|thrust work|, m g l0)`: at the loosest tolerance accepted
/// (`rtol = 1e-6`) it is about 4e-6 at 1.1 m / 0.5 m/s.
pub const ENERGY_TOL: f64 = 1e-4;

impl OrbitWarning {
    /// The kind as JSON spells it (`"spurious"`, `"stroke_exceeded"`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            OrbitWarning::Unreachable { .. } => "unreachable",
            OrbitWarning::Spurious { .. } => "spurious",
            OrbitWarning::StrokeExceeded { .. } => "stroke_exceeded",
            OrbitWarning::EnergyImbalance { .. } => "energy_imbalance",
        }
    }
}

impl core::fmt::Display for OrbitWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            OrbitWarning::Unreachable { height_error } => write!(
                f,
                "apex {:.4} m below the requested height: the thrust bounds cannot sustain \
                 this height",
                -height_error
            ),
            OrbitWarning::Spurious {
                height_error,
                clearance,
            } => write!(
                f,
                "apex {height_error:+.4} m off the requested height, {clearance:.4} m above the \
                 touchdown height: a spurious fixed point of the map (try another first guess)"
            ),
            OrbitWarning::StrokeExceeded {
                max_compression,
                s_max,
            } => write!(
                f,
                "peak compression {max_compression:.4} m exceeds the stroke limit s_max = {s_max} m"
            ),
            OrbitWarning::EnergyImbalance { imbalance, scale } => write!(
                f,
                "the step's energy balance is off by {imbalance:.2e} J ({:.1e} of {scale:.3} J): \
                 the integration tolerance is too loose for this orbit (lower rtol)",
                (imbalance / scale).abs()
            ),
        }
    }
}

/// Why no orbit could be computed at all.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// The request itself is not finite or not above the ground.
    #[error("invalid orbit request: {what}")]
    InvalidRequest { what: &'static str },
    /// The conservative SLIP has dependent orbit equations.
    #[error(
        "the model is conservative (d = 0 and a constant thrust f_min = f_max that is zero or \
         along a held leg): energy is conserved, so the two orbit equations are dependent and the \
         Jacobian is singular"
    )]
    Conservative,
    /// The map fails at the first guess and at every continuation start.
    #[error("the Poincaré map fails at the first guess z = {z:?} m, u = {u:?} rad: {source}")]
    Map {
        z: f64,
        u: f64,
        #[source]
        source: MapError,
    },
    /// Continuation towards the request stopped at an intermediate velocity.
    #[error("continuation from the in-place orbit did not converge at v = {v:?} m/s")]
    ContinuationStopped { v: f64 },
    /// The Newton Jacobian is singular.
    #[error("the orbit Jacobian is singular at z = {z:?} m, u = {u:?} rad (det = {det:e})")]
    Singular { z: f64, u: f64, det: f64 },
}

/// An invalid or conservative request is input; a map that fails at
/// every start, a continuation that stops and a singular Jacobian are
/// failed solves (the map's own errors there are the solver's iterates,
/// not the caller's values).
impl ErrorClass for OrbitError {
    fn is_input(&self) -> bool {
        match self {
            OrbitError::InvalidRequest { .. } | OrbitError::Conservative => true,
            OrbitError::Map { .. }
            | OrbitError::ContinuationStopped { .. }
            | OrbitError::Singular { .. } => false,
        }
    }
}

/// A periodic orbit, or the best iterate when Newton did not converge.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// The request.
    pub request: OrbitRequest,
    /// Whether `‖r‖∞ ≤ tol`.
    pub converged: bool,
    /// Why Newton stopped.
    pub stop: NewtonStop,
    /// Apex height of the orbit `z*` (m).
    pub z_star: f64,
    /// Touchdown angle of the orbit `u*` (rad).
    pub u_star: f64,
    /// `z* − h_d` (m).
    pub height_error: f64,
    /// `‖r(z*, u*)‖∞`.
    pub residual: f64,
    /// Newton iterations taken (over all attempts).
    pub iterations: usize,
    /// The full report of one step at `(z*, v_d, u*)`.
    pub step: StepReport,
    /// What the user should know.
    pub warnings: Vec<OrbitWarning>,
}

impl Orbit {
    /// The apex of the orbit.
    pub fn apex(&self) -> Apex {
        Apex {
            z: self.z_star,
            xd: self.request.v_d,
        }
    }
}

/// Whether an apex at height `h` (m) is above the touchdown height: the
/// foot, a leg length `l0` below the body at a vertical leg, starts in the
/// air. A periodic orbit needs `h_d > l0`; [`solve`] refuses any other
/// request.
pub fn apex_above_touchdown(p: &crate::params::Params, h: f64) -> bool {
    h > p.l0
}

/// Finds the periodic orbit for `request`.
pub fn solve<M: ApexMap + ?Sized>(
    map: &mut M,
    request: OrbitRequest,
    guess: Guess,
    settings: &SolverSettings,
) -> Result<Orbit, OrbitError> {
    let p = *map.params();
    if !(request.h_d.is_finite() && request.v_d.is_finite()) {
        return Err(OrbitError::InvalidRequest {
            what: "height and velocity must be finite",
        });
    }
    if !apex_above_touchdown(&p, request.h_d) {
        return Err(OrbitError::InvalidRequest {
            what: "the apex height must be above the leg length l0 (the touchdown height)",
        });
    }
    if p.is_conservative() {
        return Err(OrbitError::Conservative);
    }
    let (z0, u0, jac0) = match guess {
        Guess::At { z, u } => (z, u, None),
        Guess::Near { z, u, jacobian } => (z, u, Some(jacobian)),
        Guess::NeutralPoint => (request.h_d, neutral_angle(&p, request.v_d), None),
    };
    let first = newton(map, request, z0, u0, jac0, settings);
    let good = |o: &Orbit| o.converged && o.height_error.abs() <= HEIGHT_WARN;
    if matches!(&first, Ok(o) if good(o)) || guess != Guess::NeutralPoint {
        return first;
    }
    // Continuation in v_d out of the in-place orbit.
    let iterations_before = first.as_ref().map_or(0, |o| o.iterations);
    let cont = if request.v_d != 0.0 {
        continuation(map, request, settings)
    } else {
        Err(OrbitError::ContinuationStopped { v: 0.0 })
    };
    // The better of the two: a good orbit, else a converged one, else the
    // first attempt.
    let result = match (first, cont) {
        (first, Ok(mut c))
            if good(&c) || !matches!(&first, Ok(f) if f.converged) && c.converged =>
        {
            c.iterations += iterations_before;
            Ok(c)
        }
        (Err(_), Ok(mut c)) => {
            c.iterations += iterations_before;
            Ok(c)
        }
        (first, _) => first,
    };
    // Neither the default guess nor continuation found an orbit near h_d:
    // an iterate that collapsed onto the touchdown height says the thrust
    // bounds cannot sustain the request, not that the guess was poor.
    result.map(|mut o| {
        for w in &mut o.warnings {
            if let OrbitWarning::Spurious { height_error, .. } = *w {
                if height_error < 0.0 {
                    *w = OrbitWarning::Unreachable { height_error };
                }
            }
        }
        o
    })
}

/// The neutral-point touchdown angle `asin(v T_s / (2 l0))` (rad), clamped
/// to a realistic leg angle.
pub fn neutral_angle(p: &crate::params::Params, v: f64) -> f64 {
    (v * p.stance_time() / (2.0 * p.l0)).clamp(-0.9, 0.9).asin()
}

/// Continuation from `v = 0` to `request.v_d` in steps of at most 0.1 m/s,
/// each solve starting from the previous solution. An intermediate solve
/// that does not converge ends it with an error naming the velocity
/// reached, never with an orbit for another velocity.
fn continuation<M: ApexMap + ?Sized>(
    map: &mut M,
    request: OrbitRequest,
    settings: &SolverSettings,
) -> Result<Orbit, OrbitError> {
    const DV: f64 = 0.1;
    let n = (request.v_d.abs() / DV).ceil().max(1.0) as usize;
    let mut at = OrbitRequest {
        h_d: request.h_d,
        v_d: 0.0,
    };
    let mut orbit = newton(map, at, request.h_d, 0.0, None, settings)?;
    let mut iterations = orbit.iterations;
    for i in 1..=n {
        if !orbit.converged {
            return Err(OrbitError::ContinuationStopped { v: at.v_d });
        }
        at.v_d = request.v_d * i as f64 / n as f64;
        orbit = newton(map, at, orbit.z_star, orbit.u_star, None, settings)?;
        iterations += orbit.iterations;
    }
    orbit.iterations = iterations;
    Ok(orbit)
}

/// The checks of an orbit `(z, u)` for `request` whose full step is
/// `step`: [`OrbitWarning::Spurious`] or [`OrbitWarning::Unreachable`]
/// more than 1 cm off `h_d` (as after a given first guess),
/// [`OrbitWarning::StrokeExceeded`], and, when `periodic` (the residual
/// converged), [`OrbitWarning::EnergyImbalance`] beyond [`ENERGY_TOL`].
/// The orbit solver and the continuation's points share them.
pub fn check<M: ApexMap + ?Sized>(
    map: &M,
    request: OrbitRequest,
    z: f64,
    u: f64,
    step: &StepReport,
    periodic: bool,
) -> Vec<OrbitWarning> {
    let height_error = z - request.h_d;
    let p = map.params();
    let mut warnings = Vec::new();
    if height_error.abs() > HEIGHT_WARN {
        // The spurious fixed points skim just above the touchdown height;
        // otherwise an apex below h_d with the thrust at F_max is what the
        // bounds can sustain.
        let clearance = z - p.l0 * u.cos();
        if clearance > HEIGHT_WARN && height_error < 0.0 && step.peak_thrust >= p.f_max {
            warnings.push(OrbitWarning::Unreachable { height_error });
        } else {
            warnings.push(OrbitWarning::Spurious {
                height_error,
                clearance,
            });
        }
    }
    if !step.stroke_ok {
        warnings.push(OrbitWarning::StrokeExceeded {
            max_compression: step.max_compression,
            s_max: p.s_max,
        });
    }
    // Only a periodic step balances its energy: an iterate Newton did not
    // converge is off by its residual, which is not the tolerance's fault.
    if let Some(imbalance) = map.energy_imbalance(step).filter(|_| periodic) {
        let scale = step.thrust_work.abs().max(p.m * p.g * p.l0);
        if imbalance.abs() > ENERGY_TOL * scale {
            warnings.push(OrbitWarning::EnergyImbalance { imbalance, scale });
        }
    }
    warnings
}

/// Newton's method from `(z0, u0)` on the orbit residual
/// `r(z, u) = (z' − z, xd' − v_d)`, then the orbit's step report and
/// warnings at the last iterate.
fn newton<M: ApexMap + ?Sized>(
    map: &mut M,
    request: OrbitRequest,
    z0: f64,
    u0: f64,
    jac0: Option<[[f64; 2]; 2]>,
    settings: &SolverSettings,
) -> Result<Orbit, OrbitError> {
    let residual = |map: &mut M, [z, u]: [f64; 2]| -> Result<[f64; 2], MapError> {
        let r = map.next_apex(Apex { z, xd: request.v_d }, u, request.h_d)?;
        Ok([r.z_next - z, r.v_next - request.v_d])
    };
    let options = newton::NewtonOptions {
        tol: settings.tol,
        max_iter: settings.max_iter,
        steps: [settings.fd.z, settings.fd.u],
    };
    let end =
        newton::solve(|x| residual(map, x), [z0, u0], jac0, &options).map_err(|e| match e {
            newton::NewtonError::Residual { x: [z, u], source } => OrbitError::Map { z, u, source },
            newton::NewtonError::Singular { x: [z, u], det } => OrbitError::Singular { z, u, det },
        })?;
    let ([z, u], norm, iterations, stop) = (end.x, end.norm, end.iterations, end.stop);
    let step = map
        .step(Apex { z, xd: request.v_d }, u, request.h_d)
        .map_err(|source| OrbitError::Map { z, u, source })?;
    let height_error = z - request.h_d;
    let warnings = check(&*map, request, z, u, &step, stop == NewtonStop::Converged);
    // An energy imbalance says the integration is too loose: not converged.
    let converged = stop == NewtonStop::Converged
        && !warnings
            .iter()
            .any(|w| matches!(w, OrbitWarning::EnergyImbalance { .. }));
    Ok(Orbit {
        request,
        converged,
        stop,
        z_star: z,
        u_star: u,
        height_error,
        residual: norm,
        iterations,
        step,
        warnings,
    })
}
