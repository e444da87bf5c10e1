//! Step-to-step (S2S) dynamics and the deadbeat gain (docs/model.md §7, paper
//! eq. 18).
//!
//! ```text
//! xd_{k+1} − v_d = A (xd_k − v_d) + B (u_k − u*) + δ
//! A = ∂xd'/∂xd,  B = ∂xd'/∂u,  Bz = ∂z'/∂u,  J = ∂(z', xd')/∂(z, xd)
//! deadbeat: u_k = u* + K (xd_k − v_d),  K = −A/B  (A + B K = 0)
//! ```
//!
//! By default ([`JacobianMethod::Fd`]) all derivatives are central
//! differences at `(z*, v_d, u*)` with the steps of [`FdSteps`]; six map
//! evaluations. [`JacobianMethod::Exact`] integrates the variational
//! equations with the step instead and carries them across every event
//! ([`crate::model::sensitivity`]): one integration, exact up to the
//! integration tolerance, for the SLIP's map.

use super::fd::FdSteps;
use super::orbit::Orbit;
use super::plant::{PlantKind, PlantMap};
use crate::model::map::{Apex, ApexMap, MapError, PoincareMap};
use crate::ErrorClass;
use serde::{Deserialize, Serialize};

/// How the S2S Jacobians are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianMethod {
    /// Central differences of the map (six evaluations), the method of the
    /// paper.
    #[default]
    Fd,
    /// The variational equations with saltation at every event (the SLIP
    /// only).
    Exact,
}

impl JacobianMethod {
    /// The name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            JacobianMethod::Fd => "fd",
            JacobianMethod::Exact => "exact",
        }
    }
}

impl core::fmt::Display for JacobianMethod {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// A complex number, for the eigenvalues of `J`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// The linearised apex-to-apex dynamics at an orbit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct S2s {
    /// `A = ∂xd'/∂xd` (-).
    #[serde(rename = "A")]
    pub a: f64,
    /// `B = ∂xd'/∂u` (m/s/rad).
    #[serde(rename = "B")]
    pub b: f64,
    /// Deadbeat gain `K = −A/B` (rad/(m/s)).
    #[serde(rename = "K")]
    pub k: f64,
    /// `Bz = ∂z'/∂u` (m/rad).
    #[serde(rename = "Bz")]
    pub bz: f64,
    /// `J = ∂(z', xd')/∂(z, xd)`, row-major.
    #[serde(rename = "J")]
    pub j: [[f64; 2]; 2],
    /// Eigenvalues of `J`, the larger modulus first.
    pub eigenvalues: [Complex; 2],
    /// How the derivatives were computed.
    #[serde(rename = "jacobian")]
    pub method: JacobianMethod,
}

impl S2s {
    /// The orbit residual's Jacobian `∂r/∂(z, u) = [[∂z'/∂z − 1, Bz],
    /// [∂xd'/∂z, B]]` from this linearisation, for a neighbouring solve's
    /// first Newton step ([`Guess::Near`](super::orbit::Guess::Near)).
    pub fn residual_jacobian(&self) -> [[f64; 2]; 2] {
        [[self.j[0][0] - 1.0, self.bz], [self.j[1][0], self.b]]
    }
}

/// Linearises the map at `orbit` with central differences of steps `fd`.
pub fn linearize<M: ApexMap + ?Sized>(
    map: &mut M,
    orbit: &Orbit,
    fd: FdSteps,
) -> Result<S2s, MapError> {
    let (z, v, u, h_d) = (
        orbit.z_star,
        orbit.request.v_d,
        orbit.u_star,
        orbit.request.h_d,
    );
    let mut next = |z: f64, xd: f64, u: f64| -> Result<[f64; 2], MapError> {
        let r = map.next_apex(Apex { z, xd }, u, h_d)?;
        Ok([r.z_next, r.v_next])
    };
    let central =
        |p: [f64; 2], m: [f64; 2], h: f64| [(p[0] - m[0]) / (2.0 * h), (p[1] - m[1]) / (2.0 * h)];
    let dz = central(next(z + fd.z, v, u)?, next(z - fd.z, v, u)?, fd.z);
    let dv = central(next(z, v + fd.v, u)?, next(z, v - fd.v, u)?, fd.v);
    let du = central(next(z, v, u + fd.u)?, next(z, v, u - fd.u)?, fd.u);
    Ok(S2s::from_rows(
        [dz[0], dv[0], du[0]],
        [dz[1], dv[1], du[1]],
        JacobianMethod::Fd,
    ))
}

/// Linearises the SLIP's map at `orbit` exactly: the variational equations
/// of one step ([`PoincareMap::step_sensitivity`]).
pub fn linearize_exact(map: &mut PoincareMap, orbit: &Orbit) -> Result<S2s, MapError> {
    let sens = map.step_sensitivity(orbit.apex(), orbit.u_star, orbit.request.h_d)?;
    Ok(S2s::from_rows(sens.dz, sens.dxd, JacobianMethod::Exact))
}

/// Why a linearisation by the chosen method failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    /// The exact Jacobian needs the SLIP's phases and events.
    #[error(
        "the exact Jacobian integrates the SLIP's variational equations; the {plant} plant has \
         none: use --jacobian fd"
    )]
    NoExact { plant: PlantKind },
    /// The map failed at the orbit or a neighbouring point.
    #[error(transparent)]
    Map(#[from] MapError),
}

/// Asking for the exact Jacobian of a plant without one is input; a map
/// that fails is classed by its own error.
impl ErrorClass for LinearizeError {
    fn is_input(&self) -> bool {
        match self {
            LinearizeError::NoExact { .. } => true,
            LinearizeError::Map(e) => e.is_input(),
        }
    }
}

/// Whether the exact Jacobian exists for `plant` (the SLIP only).
pub fn has_exact(plant: PlantKind) -> bool {
    plant == PlantKind::Slip
}

/// Linearises `map` at `orbit` by `method`: central differences of steps
/// `fd`, or the exact derivative (the SLIP's map only).
pub fn linearize_by(
    map: &mut PlantMap,
    orbit: &Orbit,
    method: JacobianMethod,
    fd: FdSteps,
) -> Result<S2s, LinearizeError> {
    match (method, map) {
        (JacobianMethod::Fd, map) => Ok(linearize(map, orbit, fd)?),
        (JacobianMethod::Exact, PlantMap::Slip(m)) => Ok(linearize_exact(m, orbit)?),
        (JacobianMethod::Exact, map) => Err(LinearizeError::NoExact { plant: map.kind() }),
    }
}

impl S2s {
    /// The linearisation from the rows `∂z'/∂(z, xd, u)` and
    /// `∂xd'/∂(z, xd, u)`.
    pub fn from_rows(dz: [f64; 3], dxd: [f64; 3], method: JacobianMethod) -> S2s {
        let j = [[dz[0], dz[1]], [dxd[0], dxd[1]]];
        let (a, b) = (dxd[1], dxd[2]);
        S2s {
            a,
            b,
            k: -a / b,
            bz: dz[2],
            j,
            eigenvalues: eigenvalues(j),
            method,
        }
    }
}

/// Eigenvalues of a 2×2 matrix, the larger modulus first.
pub fn eigenvalues(j: [[f64; 2]; 2]) -> [Complex; 2] {
    let half_tr = 0.5 * (j[0][0] + j[1][1]);
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let disc = half_tr * half_tr - det;
    if disc >= 0.0 {
        // Avoid cancellation: the larger root first, the other from det.
        let big = half_tr + half_tr.signum() * disc.sqrt();
        let small = if big != 0.0 { det / big } else { 0.0 };
        let (l1, l2) = if big.abs() >= small.abs() {
            (big, small)
        } else {
            (small, big)
        };
        [Complex { re: l1, im: 0.0 }, Complex { re: l2, im: 0.0 }]
    } else {
        let im = (-disc).sqrt();
        [
            Complex { re: half_tr, im },
            Complex {
                re: half_tr,
                im: -im,
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_known_matrices() {
        // Triangular: the diagonal.
        let e = eigenvalues([[1.5, 3.0], [0.0, 1e-3]]);
        assert_eq!((e[0].re, e[1].re), (1.5, 1e-3));
        // Rotation by 90°: ±i.
        let e = eigenvalues([[0.0, -1.0], [1.0, 0.0]]);
        assert_eq!((e[0].re, e[0].im.abs(), e[1].im), (0.0, 1.0, -e[0].im));
        // Symmetric [[2,1],[1,2]]: 3 and 1.
        let e = eigenvalues([[2.0, 1.0], [1.0, 2.0]]);
        assert!((e[0].re - 3.0).abs() < 1e-15 && (e[1].re - 1.0).abs() < 1e-15);
    }
}
