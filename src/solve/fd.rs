//! Finite-difference steps, shared by the Newton Jacobian of the orbit
//! solve and the S2S linearisation.

use serde::Serialize;

/// Finite-difference steps, for the Newton Jacobian and the S2S
/// linearisation alike.
///
/// Central differences have truncation error `h² f'''/6` and rounding error
/// `ε_f/h`, where `ε_f` is the accuracy of one map evaluation. With the
/// integrator at `rtol = 1e-10`, `ε_f ≈ 1e-11`, and the error is smallest
/// near `h = ∛(3 ε_f) ≈ 3e-4` times the unknown's scale (order one here);
/// 2e-4 is used. Halving the steps moves `A` and `B` by less than 1e-6
/// relative (a test checks it), well below the seven digits printed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FdSteps {
    /// Step in apex height (m).
    pub z: f64,
    /// Step in apex velocity (m/s).
    pub v: f64,
    /// Step in touchdown angle (rad).
    pub u: f64,
}

impl Default for FdSteps {
    fn default() -> Self {
        FdSteps {
            z: 2e-4,
            v: 2e-4,
            u: 2e-4,
        }
    }
}

impl FdSteps {
    /// All steps scaled by `factor`.
    pub fn scaled(self, factor: f64) -> FdSteps {
        FdSteps {
            z: self.z * factor,
            v: self.v * factor,
            u: self.u * factor,
        }
    }
}
