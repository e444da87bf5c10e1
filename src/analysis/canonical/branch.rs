//! The canonical SLIP's fixed point as a branch in the angle of attack
//! (docs/model.md §13), for [`continue_branch`](crate::solve::continuation::continue_branch):
//!
//! ```text
//! F(y; α) = P(y; α) − y        y: apex height (m), α: attack angle (deg from the ground)
//! multiplier  P'(y*)           stable when |P'| < 1
//! saddle_node P' − 1 = 0       (= ∂F/∂y: the fold of this 1-D branch is a saddle-node)
//! period_doubling P' + 1 = 0
//! ```
//!
//! By [`JacobianMethod::Exact`] both derivatives come from the variational
//! equations of one step of the full state ([`CanonicalSlip::return_slopes`]:
//! `dP/dy = ∂y'/∂y − ∂y'/∂vx · g/vx` at fixed energy, `dP/dα = −∂y'/∂u ·
//! π/180`), exact up to the integration tolerance. By [`JacobianMethod::Fd`]
//! they are central differences extrapolated once
//! (Richardson), as for the slope of the fixed-point scan
//! ([`ScanOptions::slope_step`](super::ScanOptions::slope_step)): `h = ∛rtol · l0` in `y`, which the sharp
//! bend of `P` just above the touchdown height needs, and `h = 0.01°` in `α`.
//!
//! Each point is checked as `slipsearch orbit` checks an orbit, where the
//! checks apply: the energy `E' − E` of one step within
//! [`ENERGY_TOL`] of `m g l0`
//! ([`OrbitWarning::EnergyImbalance`]), and the stroke (`s_max = l0`).
//! There is no requested height, so no fixed point is *spurious* (missing
//! it): every one is a fixed point of the conservative map, and the branch
//! ends where one reaches the touchdown height.

use super::error::CanonicalError;
use super::fixed_points::ScanOptions;
use super::slip::CanonicalSlip;
use crate::solve::continuation::{Branch, Jacobian, PointInfo, Test};
use crate::solve::orbit::{OrbitWarning, ENERGY_TOL};
use crate::solve::s2s::{Complex, JacobianMethod};

/// The fixed point of the return map continued in the attack angle.
#[derive(Clone, Debug)]
pub struct CanonicalBranch {
    slip: CanonicalSlip,
    /// Step in `y` (m).
    hy: f64,
    /// Step in the attack angle (deg).
    ha: f64,
    method: JacobianMethod,
    /// The last exact slopes `[dP/dy, dP/dα (per deg)]`, at `(y, α)`
    /// (none where the exact step failed).
    exact: Option<([f64; 2], Option<[f64; 2]>)>,
}

/// Step in the attack angle (deg).
const H_ALPHA_DEG: f64 = 0.01;

impl CanonicalBranch {
    /// The branch of `slip`'s fixed point.
    pub fn new(slip: CanonicalSlip) -> CanonicalBranch {
        let c = *slip.constants();
        let hy = slip.params().rtol.cbrt() * c.l0;
        CanonicalBranch {
            slip,
            hy,
            ha: H_ALPHA_DEG,
            method: JacobianMethod::Fd,
            exact: None,
        }
    }

    /// The same branch with its derivatives by `method`.
    pub fn with_jacobian(mut self, method: JacobianMethod) -> CanonicalBranch {
        self.method = method;
        self
    }

    /// How its derivatives are computed.
    pub fn jacobian_method(&self) -> JacobianMethod {
        self.method
    }

    /// `[dP/dy, dP/dα]` (-, m/deg) exactly, reused while the point is the
    /// same; none where the exact step fails (the point then falls back to
    /// the differences, which fail where the map does).
    fn exact_slopes(&mut self, y: f64, alpha_deg: f64) -> Option<[f64; 2]> {
        if let Some((at, d)) = self.exact {
            if at == [y, alpha_deg] {
                return d;
            }
        }
        let d = self
            .slip
            .return_slopes(y, alpha_deg.to_radians())
            .ok()
            .map(|[dy, da]| [dy, da.to_radians()]);
        self.exact = Some(([y, alpha_deg], d));
        d
    }

    /// The method the point `(y, α)` gets: the branch's, or the
    /// differences where the exact step fails.
    fn method_at(&mut self, y: f64, alpha_deg: f64) -> JacobianMethod {
        let method = self.method;
        if method == JacobianMethod::Exact && self.exact_slopes(y, alpha_deg).is_some() {
            JacobianMethod::Exact
        } else {
            JacobianMethod::Fd
        }
    }

    /// The same branch with both difference steps scaled by `factor`
    /// (> 0), to check that they do not move the results.
    pub fn with_steps_scaled(mut self, factor: f64) -> CanonicalBranch {
        self.hy *= factor;
        self.ha *= factor;
        self
    }

    /// The fixed point to start from at `alpha_deg` (deg from the
    /// ground): the stable one if there is one, else the lowest.
    pub fn start(&mut self, alpha_deg: f64) -> Result<Option<f64>, CanonicalError> {
        let scan = self
            .slip
            .fixed_points(alpha_deg.to_radians(), &ScanOptions::default())?;
        Ok(scan.stable().or(scan.points.first()).map(|p| p.y))
    }

    fn map(&mut self, y: f64, alpha_deg: f64) -> Result<f64, CanonicalError> {
        self.slip.return_map(y, alpha_deg.to_radians())
    }

    /// `(4 D(h/2) − D(h)) / 3` of `f` at 0.
    fn richardson(
        mut f: impl FnMut(f64) -> Result<f64, CanonicalError>,
        h: f64,
    ) -> Result<f64, CanonicalError> {
        let d = |p: f64, m: f64, h: f64| (p - m) / (2.0 * h);
        let d1 = d(f(h)?, f(-h)?, h);
        let d2 = d(f(0.5 * h)?, f(-0.5 * h)?, 0.5 * h);
        Ok((4.0 * d2 - d1) / 3.0)
    }

    /// `P'(y)` at `alpha_deg`.
    pub fn slope(&mut self, y: f64, alpha_deg: f64) -> Result<f64, CanonicalError> {
        if self.method == JacobianMethod::Exact {
            if let Some([dy, _]) = self.exact_slopes(y, alpha_deg) {
                return Ok(dy);
            }
        }
        let h = self.hy;
        Self::richardson(|dy| self.map(y + dy, alpha_deg), h)
    }
}

impl Branch for CanonicalBranch {
    type Error = CanonicalError;

    fn dim(&self) -> usize {
        1
    }

    fn residual(&mut self, x: &[f64], lambda: f64) -> Result<Vec<f64>, Self::Error> {
        Ok(vec![self.map(x[0], lambda)? - x[0]])
    }

    /// 0.1 m in `y`.
    fn scales(&self) -> Vec<f64> {
        vec![0.1]
    }

    fn fd_steps(&self, _x: &[f64], _lambda: f64) -> (Vec<f64>, f64) {
        (vec![self.hy], self.ha)
    }

    fn jacobian(&mut self, x: &[f64], lambda: f64) -> Result<Jacobian, Self::Error> {
        let y = x[0];
        if self.method == JacobianMethod::Exact {
            if let Some([dy, da]) = self.exact_slopes(y, lambda) {
                return Ok(Jacobian {
                    fx: vec![vec![dy - 1.0]],
                    fl: vec![da],
                });
            }
        }
        let fy = self.slope(y, lambda)? - 1.0;
        let h = self.ha;
        let fl = Self::richardson(|da| self.map(y, lambda + da), h)?;
        Ok(Jacobian {
            fx: vec![vec![fy]],
            fl: vec![fl],
        })
    }

    fn inspect(&mut self, x: &[f64], lambda: f64) -> Result<PointInfo, Self::Error> {
        let slope = self.slope(x[0], lambda)?;
        let (change, step) = self.slip.energy_change(x[0], lambda.to_radians())?;
        let c = self.slip.constants();
        let scale = c.m * c.g * c.l0;
        let mut warnings = Vec::new();
        if change.abs() > ENERGY_TOL * scale {
            warnings.push(OrbitWarning::EnergyImbalance {
                imbalance: change,
                scale,
            });
        }
        if !step.stroke_ok {
            warnings.push(OrbitWarning::StrokeExceeded {
                max_compression: step.max_compression,
                s_max: self.slip.params().s_max,
            });
        }
        let mut tests = [None; 6];
        tests[Test::SaddleNode.index()] = Some(slope - 1.0);
        tests[Test::PeriodDoubling.index()] = Some(slope + 1.0);
        Ok(PointInfo {
            z_star: x[0],
            u_star: core::f64::consts::FRAC_PI_2 - lambda.to_radians(),
            a: None,
            b: None,
            k: None,
            eigenvalues: vec![Complex { re: slope, im: 0.0 }],
            stable: slope.abs() < 1.0,
            max_compression: None,
            saturated: None,
            frozen_multiplier: None,
            warnings,
            jacobian: self.method_at(x[0], lambda),
            tests,
        })
    }
}
