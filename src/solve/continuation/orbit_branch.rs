//! The branch of the SLIP's periodic orbit (docs/model.md §6) in one
//! parameter `λ`:
//!
//! ```text
//! F(z, u; λ) = ( z' − z ,  xd' − v_d ),   (z', xd') = P(z, v_d, u; h_d)
//! ```
//!
//! with `λ` a parameter key (the map rebuilt on the parameters at each
//! `λ`), `h_d` or `v_d`. Each point reports the S2S linearisation of
//! [`s2s::linearize`] (A, B, K, J and its eigenvalues), the peak
//! compression, the fractions of the flights at `F_max`
//! ([`saturation`](super::saturation)) and the multiplier `A + B K₀` of
//! the first point's gain.

use super::param::{ContinuationParam, ParamKeyError};
use super::problem::{Branch, PointInfo, Test};
use super::saturation::{saturated_step, SATURATED};
use crate::model::map::{Apex, ApexMap, MapError, PoincareMap};
use crate::params::Params;
use crate::solve::fd::FdSteps;
use crate::solve::newton::NewtonStop;
use crate::solve::orbit::{Orbit, OrbitRequest};
use crate::solve::s2s;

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
        }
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

    fn inspect(&mut self, x: &[f64], lambda: f64) -> Result<PointInfo, Self::Error> {
        let fd = self.fd;
        let frozen = self.frozen_gain;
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
        let lin = s2s::linearize(map, &orbit, fd)?;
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
            tests,
        })
    }

    fn started(&mut self, first: &PointInfo) {
        self.frozen_gain = first.k;
    }
}
