//! The canonical SLIP at fixed system energy and its apex-height return
//! map.

use core::f64::consts::FRAC_PI_2;

use super::error::CanonicalError;
use crate::controller::swing::Swing;
use crate::model::map::{Apex, PoincareMap, StepReport};
use crate::params::Params;

/// The constants of the spring-mass model, in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipConstants {
    /// Mass `m` (kg), > 0.
    pub m: f64,
    /// Leg rest length `l0` (m), > 0.
    pub l0: f64,
    /// Leg stiffness `k` (N/m), > 0.
    pub k: f64,
    /// Gravity `g` (m/s²), > 0.
    pub g: f64,
}

impl SlipConstants {
    /// Seyfarth, Geyer & Herr (2003), Fig. 6: `m = 80 kg`, `l0 = 1 m`,
    /// `k = 20 kN/m`, `g = 9.81 m/s²`.
    pub const SEYFARTH_2003: SlipConstants = SlipConstants {
        m: 80.0,
        l0: 1.0,
        k: 20_000.0,
        g: 9.81,
    };

    /// The system energy `E = ½ m v² + m g y` (J) of an apex at height `y`
    /// (m) with forward speed `v` (m/s).
    pub fn energy(&self, v: f64, y: f64) -> f64 {
        0.5 * self.m * v * v + self.m * self.g * y
    }

    /// The canonical SLIP parameters: the `pogox` preset with these
    /// constants, `d = 0`, `F_min = F_max = 0`, the leg held in flight and
    /// `s_max = l0` (the stroke is only a report flag here); tolerances stay
    /// at the preset's `rtol = 1e-10`, `atol = 1e-12`. Not validated.
    fn params(&self) -> Params {
        Params {
            m: self.m,
            l0: self.l0,
            k: self.k,
            g: self.g,
            d: 0.0,
            f_min: 0.0,
            f_max: 0.0,
            swing: Swing::Hold,
            s_max: self.l0,
            ..Params::pogox()
        }
    }
}

/// The canonical conservative SLIP at one system energy.
#[derive(Clone, Debug)]
pub struct CanonicalSlip {
    constants: SlipConstants,
    energy: f64,
    map: PoincareMap,
}

impl CanonicalSlip {
    /// The model with `constants` at system energy `energy` (J). The
    /// parameters are validated (an invalid constant is named by its key).
    pub fn new(constants: SlipConstants, energy: f64) -> Result<CanonicalSlip, CanonicalError> {
        let params = constants.params();
        params.validate()?;
        if !(energy.is_finite() && energy > 0.0) {
            return Err(CanonicalError::InvalidEnergy { energy });
        }
        Ok(CanonicalSlip {
            constants,
            energy,
            map: PoincareMap::new(params),
        })
    }

    /// Seyfarth, Geyer & Herr (2003), Fig. 6: [`SlipConstants::SEYFARTH_2003`]
    /// at the energy of 5 m/s forward speed at 1 m apex height,
    /// `E = ½ · 80 · 5² + 80 · 9.81 · 1 = 1784.8 J`.
    pub fn seyfarth_2003() -> Result<CanonicalSlip, CanonicalError> {
        let c = SlipConstants::SEYFARTH_2003;
        CanonicalSlip::new(c, c.energy(5.0, 1.0))
    }

    /// The constants.
    pub fn constants(&self) -> &SlipConstants {
        &self.constants
    }

    /// The full parameter set the map integrates.
    pub fn params(&self) -> &Params {
        self.map.params()
    }

    /// The system energy `E` (J).
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// Highest apex the energy reaches, `E/(m g)` (m).
    pub fn max_height(&self) -> f64 {
        self.energy / (self.constants.m * self.constants.g)
    }

    /// Touchdown height `l0 sin α0` (m) for the angle of attack `alpha0`
    /// (rad from the ground): the lowest feasible apex (exclusive).
    pub fn touchdown_height(&self, alpha0: f64) -> f64 {
        self.constants.l0 * alpha0.sin()
    }

    /// Forward speed `vx = sqrt(2 (E − m g y)/m)` (m/s) of an apex at height
    /// `y` (m); `None` above `E/(m g)` or for a non-finite `y`.
    pub fn speed_at(&self, y: f64) -> Option<f64> {
        let c = &self.constants;
        let v2 = 2.0 * (self.energy - c.m * c.g * y) / c.m;
        (y.is_finite() && v2 >= 0.0).then(|| v2.sqrt())
    }

    /// The full report of one step from the apex at height `y` (m) with the
    /// angle of attack `alpha0` (rad from the ground).
    pub fn step(&mut self, y: f64, alpha0: f64) -> Result<StepReport, CanonicalError> {
        let (apex, u) = self.input(y, alpha0)?;
        let report = self.map.step(apex, u, y)?;
        forward(report)
    }

    /// The return map `y' = P(y; α0)` (m) for the apex height `y` (m) and
    /// the angle of attack `alpha0` (rad from the ground).
    pub fn return_map(&mut self, y: f64, alpha0: f64) -> Result<f64, CanonicalError> {
        let (apex, u) = self.input(y, alpha0)?;
        // The desired height is irrelevant: the thrust bounds are [0, 0].
        let report = self.map.next_apex(apex, u, y)?;
        Ok(forward(report)?.z_next)
    }

    /// The same model integrated with `method` (and its default
    /// tolerances, [`Params::with_method`]).
    pub fn with_method(self, method: crate::integrate::Method) -> CanonicalSlip {
        let params = self.params().with_method(method);
        CanonicalSlip {
            map: PoincareMap::new(params),
            ..self
        }
    }

    /// The same model integrated at the tolerances `rtol`, `atol` (the
    /// rules of docs/model.md §2), e.g. to see how far a result moves
    /// when they tighten.
    pub fn with_tolerances(self, rtol: f64, atol: f64) -> Result<CanonicalSlip, CanonicalError> {
        let params = Params {
            rtol,
            atol,
            ..*self.params()
        };
        params.validate()?;
        Ok(CanonicalSlip {
            map: PoincareMap::new(params),
            ..self
        })
    }

    /// The exact slopes of the return map at `(y, alpha0)`, from the
    /// variational equations of one step of the full state
    /// ([`PoincareMap::step_sensitivity`]); at fixed energy the apex speed
    /// follows the height, `dvx/dy = −g/vx`:
    ///
    /// ```text
    /// dP/dy  = ∂y'/∂y + ∂y'/∂vx · (−g/vx)      (-)
    /// dP/dα0 = −∂y'/∂u                          (m/rad; u = π/2 − α0)
    /// ```
    pub fn return_slopes(&mut self, y: f64, alpha0: f64) -> Result<[f64; 2], CanonicalError> {
        let (apex, u) = self.input(y, alpha0)?;
        let s = self.map.step_sensitivity(apex, u, y)?;
        if s.next.xd <= 0.0 {
            return Err(CanonicalError::Reversed { v_next: s.next.xd });
        }
        if apex.xd <= 0.0 {
            // At E/(m g) the speed's derivative in y is unbounded.
            return Err(CanonicalError::AboveEnergy {
                y,
                y_max: self.max_height(),
            });
        }
        let dvx_dy = -self.constants.g / apex.xd;
        Ok([s.dz[0] + s.dz[1] * dvx_dy, -s.dz[2]])
    }

    /// `E' − E` (J) over one step from the apex at height `y` (m) with the
    /// angle of attack `alpha0` (rad): zero for the exact conservative map,
    /// so a measure of the integration's error, and the step's report.
    pub fn energy_change(
        &mut self,
        y: f64,
        alpha0: f64,
    ) -> Result<(f64, StepReport), CanonicalError> {
        let report = self.step(y, alpha0)?;
        let e = self.constants.energy(report.v_next, report.z_next);
        Ok((e - self.energy, report))
    }

    fn input(&self, y: f64, alpha0: f64) -> Result<(Apex, f64), CanonicalError> {
        for (name, value) in [("y", y), ("alpha0", alpha0)] {
            if !value.is_finite() {
                return Err(CanonicalError::NonFinite { name, value });
            }
        }
        let xd = self.speed_at(y).ok_or(CanonicalError::AboveEnergy {
            y,
            y_max: self.max_height(),
        })?;
        Ok((Apex { z: y, xd }, FRAC_PI_2 - alpha0))
    }
}

/// A step that ends moving backwards is not running.
fn forward(report: StepReport) -> Result<StepReport, CanonicalError> {
    if report.v_next > 0.0 {
        Ok(report)
    } else {
        Err(CanonicalError::Reversed {
            v_next: report.v_next,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::canonical::ScanOptions;
    use crate::params::ParamError;

    #[test]
    fn seyfarth_parameters_validate() {
        let slip = CanonicalSlip::seyfarth_2003().expect("valid preset");
        assert!(slip.params().validate().is_ok());
        assert!(slip.params().is_conservative());
        assert_eq!(slip.params().swing, Swing::Hold);
        assert!((slip.energy() - 1784.8).abs() < 1e-9);
    }

    #[test]
    fn refuses_bad_constants_and_options() {
        let mut c = SlipConstants::SEYFARTH_2003;
        c.k = -1.0;
        assert!(matches!(
            CanonicalSlip::new(c, 1000.0),
            Err(CanonicalError::Params(ParamError::Invalid { key: "k", .. }))
        ));
        let c = SlipConstants::SEYFARTH_2003;
        for energy in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                CanonicalSlip::new(c, energy),
                Err(CanonicalError::InvalidEnergy { .. })
            ));
        }
        let mut slip = CanonicalSlip::seyfarth_2003().expect("valid preset");
        let bad = ScanOptions {
            grid: 3,
            ..ScanOptions::default()
        };
        assert!(matches!(
            slip.fixed_points(1.0, &bad),
            Err(CanonicalError::InvalidOption { name: "grid", .. })
        ));
        assert!(matches!(
            slip.return_map(3.0, 1.2),
            Err(CanonicalError::AboveEnergy { .. })
        ));
        assert!(matches!(
            slip.return_map(f64::NAN, 1.2),
            Err(CanonicalError::NonFinite { name: "y", .. })
        ));
    }
}
