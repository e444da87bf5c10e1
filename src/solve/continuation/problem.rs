//! What a branch is continued on: `F(x, λ) = 0` with `x ∈ Rᴺ`, its
//! Jacobian, and what each solution reports ([`PointInfo`]).
//!
//! The Jacobian is behind [`Branch::jacobian`], central differences by
//! default ([`central_jacobian`]); a problem with exact derivatives
//! overrides it and nothing else changes.

use super::linalg::Matrix;
use crate::solve::orbit::OrbitWarning;
use crate::solve::s2s::{Complex, JacobianMethod};
use serde::Serialize;

/// `[∂F/∂x | ∂F/∂λ]` at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Jacobian {
    /// `∂F/∂x` (N×N).
    pub fx: Matrix,
    /// `∂F/∂λ` (N).
    pub fl: Vec<f64>,
}

/// The test functions an event is a sign change of (docs/model.md §13),
/// besides the fold's, which the continuation computes itself
/// (`det ∂F/∂x`, whose sign change is that of the tangent's λ component).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Test {
    /// `det(J − I)`: a real eigenvalue of `J` crosses +1.
    SaddleNode,
    /// `det(J + I)`: a real eigenvalue of `J` crosses −1.
    PeriodDoubling,
    /// `s_max − max_compression` (m): the leg reaches its stroke limit.
    StrokeLimit,
    /// `σ_descent − 0.99`: the thrust is at `F_max` over (at least 99 % of)
    /// the descent flight ([`SATURATED`](super::saturation::SATURATED)).
    SaturationDescent,
    /// `σ_ascent − 0.99`: the same over the ascent flight.
    SaturationAscent,
    /// `|A + B K₀| − 1`: the deadbeat gain `K₀` of the branch's first
    /// point, frozen, no longer stabilises the velocity.
    FrozenGain,
}

impl Test {
    /// Every test, in the order of [`PointInfo::tests`].
    pub const ALL: [Test; 6] = [
        Test::SaddleNode,
        Test::PeriodDoubling,
        Test::StrokeLimit,
        Test::SaturationDescent,
        Test::SaturationAscent,
        Test::FrozenGain,
    ];

    /// The index in [`PointInfo::tests`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// What one solution of the branch reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointInfo {
    /// Apex height of the orbit `z*` (m) (the canonical SLIP: `y*`).
    pub z_star: f64,
    /// Touchdown angle of the orbit `u*` (rad, from the vertical).
    pub u_star: f64,
    /// `A = ∂xd'/∂xd` (-); none for the canonical SLIP.
    #[serde(rename = "A")]
    pub a: Option<f64>,
    /// `B = ∂xd'/∂u` (m/s/rad); none for the canonical SLIP.
    #[serde(rename = "B")]
    pub b: Option<f64>,
    /// The deadbeat gain `K = −A/B` (rad/(m/s)); none for the canonical SLIP.
    #[serde(rename = "K")]
    pub k: Option<f64>,
    /// Eigenvalues of `J` (the larger modulus first); for the canonical
    /// SLIP the one multiplier `P'(y*)`.
    pub eigenvalues: Vec<Complex>,
    /// Every eigenvalue inside the unit circle.
    pub stable: bool,
    /// Peak leg compression (m); none for the canonical SLIP.
    pub max_compression: Option<f64>,
    /// Fractions of the descent and ascent flights with the thrust at
    /// `F_max` (-); none when the thrust has no range (`F_min = F_max`).
    pub saturated: Option<[f64; 2]>,
    /// `A + B K₀` with the first point's gain frozen (-).
    pub frozen_multiplier: Option<f64>,
    /// The checks `slipsearch orbit` makes of an orbit
    /// ([`orbit::check`](crate::solve::orbit::check)): a spurious or
    /// unreachable apex, the stroke exceeded, the energy imbalanced. A
    /// flagged point stays on the branch (a fold onto spurious orbits is
    /// the map's own), marked.
    pub warnings: Vec<OrbitWarning>,
    /// How this point's `J`, multipliers and tests were computed: the
    /// branch's method, or central differences where the exact step's
    /// integration failed and the map's did not.
    pub jacobian: JacobianMethod,
    /// The test functions, by [`Test::index`]; none where a test does not
    /// apply.
    #[serde(skip)]
    pub tests: [Option<f64>; 6],
}

/// A curve `F(x, λ) = 0` to continue.
pub trait Branch {
    /// Why `F` or a report could not be evaluated.
    type Error: std::fmt::Display;
    /// `N`, the number of unknowns besides `λ` (and of equations).
    fn dim(&self) -> usize;
    /// `F(x, λ)`.
    fn residual(&mut self, x: &[f64], lambda: f64) -> Result<Vec<f64>, Self::Error>;
    /// Typical sizes of the unknowns' variations along a branch, which
    /// weigh them in the arclength norm.
    fn scales(&self) -> Vec<f64>;
    /// Central-difference steps of `x` and of `λ`.
    fn fd_steps(&self, x: &[f64], lambda: f64) -> (Vec<f64>, f64);
    /// `[∂F/∂x | ∂F/∂λ]`: central differences unless the problem knows
    /// better.
    fn jacobian(&mut self, x: &[f64], lambda: f64) -> Result<Jacobian, Self::Error> {
        central_jacobian(self, x, lambda)
    }
    /// What the solution `(x, λ)` reports.
    fn inspect(&mut self, x: &[f64], lambda: f64) -> Result<PointInfo, Self::Error>;
    /// Told the branch's first point, e.g. to freeze its gain.
    fn started(&mut self, _first: &PointInfo) {}
}

/// `[∂F/∂x | ∂F/∂λ]` by central differences with the steps of
/// [`Branch::fd_steps`] (`2 (N + 1)` evaluations of `F`); in `λ` by
/// [`central_lambda`].
pub fn central_jacobian<P: Branch + ?Sized>(
    p: &mut P,
    x: &[f64],
    lambda: f64,
) -> Result<Jacobian, P::Error> {
    let n = p.dim();
    let (hx, _) = p.fd_steps(x, lambda);
    let mut fx = vec![vec![0.0; n]; n];
    for j in 0..n {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += hx[j];
        xm[j] -= hx[j];
        let (rp, rm) = (p.residual(&xp, lambda)?, p.residual(&xm, lambda)?);
        for i in 0..n {
            fx[i][j] = (rp[i] - rm[i]) / (2.0 * hx[j]);
        }
    }
    let fl = central_lambda(p, x, lambda)?;
    Ok(Jacobian { fx, fl })
}

/// `∂F/∂λ` by a central difference with the step of [`Branch::fd_steps`];
/// where `F` fails on one side (a parameter bound within a step, e.g.
/// `d = 0`), the second-order one-sided difference on the other.
pub fn central_lambda<P: Branch + ?Sized>(
    p: &mut P,
    x: &[f64],
    lambda: f64,
) -> Result<Vec<f64>, P::Error> {
    let n = p.dim();
    let (_, hl) = p.fd_steps(x, lambda);
    Ok(
        match (p.residual(x, lambda + hl), p.residual(x, lambda - hl)) {
            (Ok(rp), Ok(rm)) => (0..n).map(|i| (rp[i] - rm[i]) / (2.0 * hl)).collect(),
            (plus, minus) => {
                let side = if plus.is_ok() { 1.0 } else { -1.0 };
                let r1 = match (plus, minus) {
                    (Ok(r), _) | (_, Ok(r)) => r,
                    (Err(e), Err(_)) => return Err(e),
                };
                let r0 = p.residual(x, lambda)?;
                let r2 = p.residual(x, lambda + 2.0 * side * hl)?;
                (0..n)
                    .map(|i| side * (-3.0 * r0[i] + 4.0 * r1[i] - r2[i]) / (2.0 * hl))
                    .collect()
            }
        },
    )
}
