//! The branch of the SLIP's periodic orbit (docs/model.md §6) in one
//! parameter `λ`:
//!
//! ```text
//! F(z, u; λ) = ( z' − z ,  xd' − v_d ),   (z', xd') = P(z, v_d, u; h_d)
//! ```
//!
//! with `λ` a parameter key (the map rebuilt on the parameters at each
//! `λ`), `h_d` or `v_d`. Each point reports the S2S linearisation (A, B,
//! K, J and its eigenvalues), the peak compression, the fractions of the
//! flights at `F_max` ([`saturation`](super::saturation)), the multiplier
//! `A + B K₀` of the first point's gain and the checks of
//! [`orbit::check`].
//!
//! By [`JacobianMethod::Fd`] the linearisation is [`s2s::linearize`] and
//! `[∂F/∂x | ∂F/∂λ]` central differences (six map steps). By
//! [`JacobianMethod::Exact`] both come from one step with its variational
//! equations ([`PoincareMap::step_sensitivity`]), shared by the
//! corrector's Jacobian and the point's report:
//!
//! ```text
//! ∂F/∂(z, u) = [[∂z'/∂z − 1, ∂z'/∂u], [∂xd'/∂z, ∂xd'/∂u]]
//! ∂F/∂v_d    = (∂z'/∂xd, ∂xd'/∂xd − 1)     (v_d is the apex speed; E_d = m g_e h_d)
//! ∂F/∂λ      central differences for h_d and the keys (two map steps)
//! ```

use super::param::{ContinuationParam, ParamKeyError};
use super::problem::{central_jacobian, central_lambda, Branch, Jacobian, PointInfo, Test};
use super::saturation::{saturated_step, SATURATED};
use crate::model::map::{Apex, ApexMap, MapError, PoincareMap};
use crate::model::sensitivity::StepSensitivity;
use crate::params::Params;
use crate::solve::fd::FdSteps;
use crate::solve::newton::NewtonStop;
use crate::solve::orbit::{self, Orbit, OrbitRequest};
use crate::solve::s2s::{self, JacobianMethod, S2s};

/// Why a point of the orbit branch could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum OrbitBranchError {
    /// The map failed.
    #[error(transparent)]
    Map(#[from] MapError),
    /// The parameter left its valid range.
    #[error(transparent)]
    Param(#[from] ParamKeyError),
}

/// The SLIP's periodic orbit as a branch in `param`.
#[derive(Debug)]
pub struct OrbitBranch {
    base: Params,
    param: ContinuationParam,
    request: OrbitRequest,
    fd: FdSteps,
    frozen_gain: Option<f64>,
    map: PoincareMap,
    map_at: Option<f64>,
    method: JacobianMethod,
    /// The last exact step, at `(z, u, λ)` (none where its integration
    /// failed).
    exact: Option<([f64; 3], Option<StepSensitivity>)>,
}

impl OrbitBranch {
    /// The branch of the orbit requested by `request` on the validated
    /// `base` parameters, `param` replacing a key, `h_d` or `v_d`.
    pub fn new(base: Params, param: ContinuationParam, request: OrbitRequest) -> OrbitBranch {
        OrbitBranch {
            base,
            param,
            request,
            fd: FdSteps::default(),
            frozen_gain: None,
            map: PoincareMap::new(base),
            map_at: None,
            method: JacobianMethod::Fd,
            exact: None,
        }
    }

    /// The same branch with its Jacobians by `method`.
    pub fn with_jacobian(mut self, method: JacobianMethod) -> OrbitBranch {
        self.method = method;
        self
    }

    /// How its Jacobians are computed.
    pub fn jacobian_method(&self) -> JacobianMethod {
        self.method
    }

    /// The exact step at `(z, u)` and `lambda`, reused while the point is
    /// the same (the corrector's last Jacobian is the report's); none
    /// where its integration fails (its step size can collapse where the
    /// ascent's thrust leaves `F_max` just before the apex, on orbits the
    /// map itself still integrates), and the point falls back to central
    /// differences, which then fail where the map fails.
    fn sensitivity(
        &mut self,
        x: &[f64],
        lambda: f64,
    ) -> Result<Option<StepSensitivity>, OrbitBranchError> {
        let key = [x[0], x[1], lambda];
        if let Some((at, s)) = self.exact {
            if at == key {
                return Ok(s);
            }
        }
        let (map, r) = self.map(lambda)?;
        let s = map
            .step_sensitivity(Apex { z: x[0], xd: r.v_d }, x[1], r.h_d)
            .ok();
        self.exact = Some((key, s));
        Ok(s)
    }

    /// Checks both ends of a branch from `from` to `to` (every value
    /// between them is then valid: the rules are intervals) and solves the
    /// orbit at `from`: the `(z*, u*)` to follow from. The checks of
    /// `slipsearch continue` and the Python package's `continue_branch`.
    pub fn start_between(&self, from: f64, to: f64) -> Result<[f64; 2], StartError> {
        for (end, value) in [(BranchEnd::From, from), (BranchEnd::To, to)] {
            let (params, req) = self.at(value).map_err(|error| StartError::Param {
                end,
                param: self.param.name(),
                error,
            })?;
            if !orbit::apex_above_touchdown(&params, req.h_d) {
                return Err(StartError::BelowTouchdown {
                    end,
                    h_d: req.h_d,
                    l0: params.l0,
                });
            }
        }
        let (p0, r0) = self.at(from).map_err(|error| StartError::Param {
            end: BranchEnd::From,
            param: self.param.name(),
            error,
        })?;
        let mut map = PoincareMap::new(p0);
        let start = orbit::solve(
            &mut map,
            r0,
            orbit::Guess::NeutralPoint,
            &orbit::SolverSettings::default(),
        )?;
        if !start.converged || !start.warnings.is_empty() {
            let why = start
                .warnings
                .iter()
                .map(|w| w.to_string())
                .collect::<Vec<_>>()
                .join("; ");
            return Err(StartError::NoGoodOrbit {
                param: self.param.name(),
                from,
                residual: start.residual,
                why,
            });
        }
        Ok([start.z_star, start.u_star])
    }

    /// The parameters and the request at `lambda`.
    pub fn at(&self, lambda: f64) -> Result<(Params, OrbitRequest), ParamKeyError> {
        let mut request = self.request;
        match self.param {
            ContinuationParam::HeightD => request.h_d = lambda,
            ContinuationParam::VelD => request.v_d = lambda,
            _ => {}
        }
        Ok((self.param.apply(&self.base, lambda)?, request))
    }

    fn map(&mut self, lambda: f64) -> Result<(&mut PoincareMap, OrbitRequest), OrbitBranchError> {
        let (params, request) = self.at(lambda)?;
        if matches!(self.param, ContinuationParam::Key(_)) && self.map_at != Some(lambda) {
            self.map = PoincareMap::new(params);
            self.map_at = Some(lambda);
        }
        Ok((&mut self.map, request))
    }
}

impl Branch for OrbitBranch {
    type Error = OrbitBranchError;

    fn dim(&self) -> usize {
        2
    }

    fn residual(&mut self, x: &[f64], lambda: f64) -> Result<Vec<f64>, Self::Error> {
        let (map, r) = self.map(lambda)?;
        let s = map.next_apex(Apex { z: x[0], xd: r.v_d }, x[1], r.h_d)?;
        Ok(vec![s.z_next - x[0], s.v_next - r.v_d])
    }

    /// 0.1 m in `z`, 0.1 rad in `u`.
    fn scales(&self) -> Vec<f64> {
        vec![0.1, 0.1]
    }

    /// The orbit solver's steps in `z`, `u`; `2e-4 · max(|λ|, 1)` in `λ`.
    fn fd_steps(&self, _x: &[f64], lambda: f64) -> (Vec<f64>, f64) {
        (vec![self.fd.z, self.fd.u], 2e-4 * lambda.abs().max(1.0))
    }

    fn jacobian(&mut self, x: &[f64], lambda: f64) -> Result<Jacobian, Self::Error> {
        if self.method == JacobianMethod::Fd {
            return central_jacobian(self, x, lambda);
        }
        let Some(s) = self.sensitivity(x, lambda)? else {
            return central_jacobian(self, x, lambda);
        };
        let (dz, dxd) = (s.dz, s.dxd);
        let fl = match self.param {
            ContinuationParam::VelD => vec![dz[1], dxd[1] - 1.0],
            _ => central_lambda(self, x, lambda)?,
        };
        Ok(Jacobian {
            fx: vec![vec![dz[0] - 1.0, dz[2]], vec![dxd[0], dxd[2]]],
            fl,
        })
    }

    fn inspect(&mut self, x: &[f64], lambda: f64) -> Result<PointInfo, Self::Error> {
        let fd = self.fd;
        let frozen = self.frozen_gain;
        let exact = match self.method {
            JacobianMethod::Exact => self.sensitivity(x, lambda)?,
            JacobianMethod::Fd => None,
        };
        let (map, request) = self.map(lambda)?;
        let p = *ApexMap::params(map);
        let (z, u) = (x[0], x[1]);
        let (step, sigma) = saturated_step(map, Apex { z, xd: request.v_d }, u, request.h_d)?;
        let orbit = Orbit {
            request,
            converged: true,
            stop: NewtonStop::Converged,
            z_star: z,
            u_star: u,
            height_error: z - request.h_d,
            residual: 0.0,
            iterations: 0,
            step,
            warnings: Vec::new(),
        };
        let lin = match exact {
            Some(s) => S2s::from_rows(s.dz, s.dxd, JacobianMethod::Exact),
            None => s2s::linearize(map, &orbit, fd)?,
        };
        let warnings = orbit::check(&*map, request, z, u, &step, true);
        let j = lin.j;
        let stable = lin.eigenvalues.iter().all(|e| e.re.hypot(e.im) < 1.0);
        let has_range = p.f_max > p.f_min;
        let frozen_multiplier = frozen.map(|k0| lin.a + lin.b * k0);
        let mut tests = [None; 6];
        tests[Test::SaddleNode.index()] =
            Some((j[0][0] - 1.0) * (j[1][1] - 1.0) - j[0][1] * j[1][0]);
        tests[Test::PeriodDoubling.index()] =
            Some((j[0][0] + 1.0) * (j[1][1] + 1.0) - j[0][1] * j[1][0]);
        tests[Test::StrokeLimit.index()] = Some(p.s_max - step.max_compression);
        if has_range {
            tests[Test::SaturationDescent.index()] = Some(sigma[0] - SATURATED);
            tests[Test::SaturationAscent.index()] = Some(sigma[1] - SATURATED);
        }
        tests[Test::FrozenGain.index()] = frozen_multiplier.map(|m| m.abs() - 1.0);
        Ok(PointInfo {
            z_star: z,
            u_star: u,
            a: Some(lin.a),
            b: Some(lin.b),
            k: Some(lin.k),
            eigenvalues: lin.eigenvalues.to_vec(),
            stable,
            max_compression: Some(step.max_compression),
            saturated: has_range.then_some(sigma),
            frozen_multiplier,
            warnings,
            jacobian: lin.method,
            tests,
        })
    }

    fn started(&mut self, first: &PointInfo) {
        self.frozen_gain = first.k;
    }
}

/// Which end of a branch's range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BranchEnd {
    /// Where it starts.
    From,
    /// Where it is to end.
    To,
}

/// Why a branch cannot start ([`OrbitBranch::start_between`]).
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The parameter's value at an end is refused.
    #[error("parameter `{param}` {error}")]
    Param {
        end: BranchEnd,
        param: &'static str,
        error: ParamKeyError,
    },
    /// The apex height at an end is not above the touchdown height.
    #[error(
        "the apex height h_d = {h_d} m is not above the leg length l0 = {l0} m (the touchdown \
         height)"
    )]
    BelowTouchdown { end: BranchEnd, h_d: f64, l0: f64 },
    /// The start orbit's solve failed.
    #[error(transparent)]
    Orbit(#[from] orbit::OrbitError),
    /// The start orbit did not converge or carries warnings.
    #[error(
        "no good orbit at the start {param} = {from} to continue from (residual {residual:.1e}{}{why})",
        if why.is_empty() { "" } else { "; " }
    )]
    NoGoodOrbit {
        param: &'static str,
        from: f64,
        residual: f64,
        why: String,
    },
}

impl StartError {
    /// The end of the range a refused value is at; `None` for the start
    /// orbit's failures.
    pub fn end(&self) -> Option<BranchEnd> {
        match self {
            StartError::Param { end, .. } | StartError::BelowTouchdown { end, .. } => Some(*end),
            _ => None,
        }
    }
}
