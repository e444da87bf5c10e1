//! The fixed points of the return map at one angle of attack: a scan of
//! `P(y) − y` for sign changes, golden section for close pairs, Brent's
//! method to the tolerance, and the slope `P'` at each.

use super::error::CanonicalError;
use super::slip::CanonicalSlip;
use crate::solve::brent::{brent_with_value, RootError};

/// One fixed point `y* = P(y*)` of the return map at one angle of attack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedPoint {
    /// Apex height `y*` (m).
    pub y: f64,
    /// Forward speed at the apex `vx(y*)` (m/s).
    pub speed: f64,
    /// Residual `P(y*) − y*` where the root finder stopped (m).
    pub residual: f64,
    /// Slope `dP/dy` at `y*` (-) (see [`ScanOptions::slope_step`]); NaN when
    /// the map fails on both sides of the point.
    pub slope: f64,
    /// `|slope| < 1`: perturbations of the apex height decay.
    pub stable: bool,
}

/// All fixed points found at one angle of attack.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPointScan {
    /// Angle of attack `α0` (rad from the ground).
    pub alpha0: f64,
    /// Fixed points, by increasing height.
    pub points: Vec<FixedPoint>,
    /// Grid heights at which the map was evaluated.
    pub samples: usize,
    /// Grid heights at which the map failed (skipped).
    pub failed: usize,
}

impl FixedPointScan {
    /// The stable fixed point with the smallest `|slope|`, if any.
    pub fn stable(&self) -> Option<&FixedPoint> {
        self.points
            .iter()
            .filter(|p| p.stable)
            .min_by(|a, b| a.slope.abs().total_cmp(&b.slope.abs()))
    }
}

/// How [`CanonicalSlip::fixed_points`] searches one angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanOptions {
    /// Number of grid intervals `N` over the feasible heights (≥ 4). The
    /// grid is quadratic in the height above touchdown,
    /// `y_i = y_td + (y_max − y_td) (i/N)²`, `i = 1 … N − 1`, so it is
    /// densest just above the touchdown height, where the running fixed
    /// points of steep angles lie (a few mm above it).
    pub grid: usize,
    /// Width of the bracket a fixed point is refined to (m) (> 0).
    pub y_tol: f64,
    /// Step `h` of the slope `P'(y)` (m); `None` is `∛rtol · l0` (4.6e-4 m
    /// for the preset). The slope is the central difference extrapolated
    /// once (Richardson), which cancels its `h²` error:
    ///
    /// ```text
    /// D(h) = (P(y+h) − P(y−h)) / (2h)        error  h² P'''/6 + O(h⁴)
    /// P'  ≈ (4 D(h/2) − D(h)) / 3            error  O(h⁴) + ~3 rtol y / h
    /// ```
    ///
    /// The map is accurate to about `rtol · y`, so the rounding part is
    /// ~1e-6 at the default step. The plain central difference is not
    /// enough here: just above the touchdown height `P` bends sharply
    /// (`|P'''| ≈ 3e3 m⁻²` at 68°), and `D(h)` alone is off by ~1e-4.
    /// Where `y − h` or `y + h` is infeasible, the second-order one-sided
    /// difference on the other side is used (error `h² |P'''| / 3`).
    pub slope_step: Option<f64>,
}

impl Default for ScanOptions {
    fn default() -> Self {
        ScanOptions {
            grid: 200,
            y_tol: 1e-12,
            slope_step: None,
        }
    }
}

impl CanonicalSlip {
    /// All fixed points of the return map at the angle of attack `alpha0`
    /// (rad from the ground).
    ///
    /// ```text
    /// g(y) = P(y) − y   sampled on the grid of ScanOptions::grid
    /// sign change of g between neighbouring samples      → Brent (1973) to y_tol
    /// |g| locally smallest at a sample, no sign change   → golden section on
    ///     ±g over the two neighbouring intervals; if it changes sign there,
    ///     two brackets (a pair of fixed points closer than the grid, as just
    ///     past a saddle-node)
    /// ```
    ///
    /// Samples where the map fails (the mass reaches the ground, no ascent,
    /// the step reverses) are skipped, and no bracket spans one. Fails only
    /// for a non-finite angle or invalid options.
    pub fn fixed_points(
        &mut self,
        alpha0: f64,
        options: &ScanOptions,
    ) -> Result<FixedPointScan, CanonicalError> {
        check_scan(options)?;
        if !alpha0.is_finite() {
            return Err(CanonicalError::NonFinite {
                name: "alpha0",
                value: alpha0,
            });
        }
        let y_lo = self.touchdown_height(alpha0);
        let y_hi = self.max_height();
        let mut scan = FixedPointScan {
            alpha0,
            points: Vec::new(),
            samples: 0,
            failed: 0,
        };
        if y_lo >= y_hi {
            return Ok(scan);
        }
        let n = options.grid;
        let mut samples: Vec<(f64, Option<f64>)> = Vec::with_capacity(n - 1);
        for i in 1..n {
            let s = i as f64 / n as f64;
            let y = y_lo + (y_hi - y_lo) * s * s;
            let g = self.residual(y, alpha0);
            scan.failed += usize::from(g.is_none());
            samples.push((y, g));
        }
        scan.samples = samples.len();

        let mut brackets: Vec<[(f64, f64); 2]> = Vec::new();
        for w in samples.windows(2) {
            if let [(ya, Some(ga)), (yb, Some(gb))] = *w {
                if (ga < 0.0) != (gb < 0.0) {
                    brackets.push([(ya, ga), (yb, gb)]);
                }
            }
        }
        for w in samples.windows(3) {
            if let [(ya, Some(ga)), (ym, Some(gm)), (yb, Some(gb))] = *w {
                let same = (ga < 0.0) == (gm < 0.0) && (gm < 0.0) == (gb < 0.0);
                if same && gm.abs() < ga.abs() && gm.abs() <= gb.abs() {
                    if let Some((yc, gc)) = self.sign_flip((ya, ga), (ym, gm), (yb, gb), alpha0) {
                        brackets.push([(ya, ga), (yc, gc)]);
                        brackets.push([(yc, gc), (yb, gb)]);
                    }
                }
            }
        }

        let mut roots: Vec<(f64, f64)> = Vec::new();
        for [a, b] in brackets {
            if let Some(root) = self.brent(a, b, alpha0, options.y_tol) {
                roots.push(root);
            }
        }
        roots.sort_by(|a, b| a.0.total_cmp(&b.0));
        roots.dedup_by(|b, a| (b.0 - a.0).abs() <= 10.0 * options.y_tol);

        let h = options
            .slope_step
            .unwrap_or(self.params().rtol.cbrt() * self.constants().l0);
        for (y, residual) in roots {
            let slope = self.slope(y, alpha0, h);
            scan.points.push(FixedPoint {
                y,
                speed: self.speed_at(y).unwrap_or(f64::NAN),
                residual,
                slope,
                stable: slope.abs() < 1.0,
            });
        }
        Ok(scan)
    }

    /// `P(y) − y`, or `None` where the map fails.
    fn residual(&mut self, y: f64, alpha0: f64) -> Option<f64> {
        self.return_map(y, alpha0).ok().map(|p| p - y)
    }

    /// Golden-section search for a sign change of `g` inside `[a, b]`,
    /// given an interior `m` where `|g|` is below its values at both ends;
    /// `None` when `|g|`'s minimum keeps the sign (or the map fails).
    fn sign_flip(
        &mut self,
        a: (f64, f64),
        m: (f64, f64),
        b: (f64, f64),
        alpha0: f64,
    ) -> Option<(f64, f64)> {
        const R: f64 = 0.381_966_011_250_105_1; // 2 − φ
        let sign = if m.1 < 0.0 { -1.0 } else { 1.0 };
        let (mut lo, mut hi) = (a.0, b.0);
        let (mut x, mut fx) = (m.0, sign * m.1);
        for _ in 0..60 {
            if hi - lo <= 1e-12 * (1.0 + x.abs()) {
                break;
            }
            // Probe the larger of the two sub-intervals.
            let right = hi - x > x - lo;
            let t = if right {
                x + R * (hi - x)
            } else {
                x - R * (x - lo)
            };
            let gt = self.residual(t, alpha0)?;
            let ft = sign * gt;
            if ft < 0.0 {
                return Some((t, gt));
            }
            if ft < fx {
                if right {
                    lo = x;
                } else {
                    hi = x;
                }
                (x, fx) = (t, ft);
            } else if right {
                hi = t;
            } else {
                lo = t;
            }
        }
        None
    }

    /// Brent's method ([`brent_with_value`]) on `g = P − y` in a
    /// sign-change bracket; returns `(y*, g(y*))`, `None` if the map fails
    /// inside.
    fn brent(
        &mut self,
        (a, fa): (f64, f64),
        (b, fb): (f64, f64),
        alpha0: f64,
        tol: f64,
    ) -> Option<(f64, f64)> {
        /// The map failed inside the bracket, or Brent's method did.
        struct NoRoot;
        impl From<RootError> for NoRoot {
            fn from(_: RootError) -> NoRoot {
                NoRoot
            }
        }
        let g = |y: f64| self.residual(y, alpha0).ok_or(NoRoot);
        brent_with_value(g, a, b, fa, fb, tol).ok()
    }

    /// `dP/dy` at `y`: the Richardson-extrapolated central difference with
    /// step `h` (see [`ScanOptions::slope_step`]), or the second-order
    /// one-sided difference where one side is infeasible.
    fn slope(&mut self, y: f64, alpha0: f64, h: f64) -> f64 {
        let mut p = |dy: f64| self.return_map(y + dy, alpha0).ok();
        let central = |minus: f64, plus: f64, h: f64| (plus - minus) / (2.0 * h);
        if let (Some(m1), Some(p1), Some(m2), Some(p2)) = (p(-h), p(h), p(-0.5 * h), p(0.5 * h)) {
            return (4.0 * central(m2, p2, 0.5 * h) - central(m1, p1, h)) / 3.0;
        }
        let p0 = p(0.0);
        for side in [1.0, -1.0] {
            if let (Some(p0), Some(p1), Some(p2)) = (p0, p(side * h), p(side * 2.0 * h)) {
                return side * (-3.0 * p0 + 4.0 * p1 - p2) / (2.0 * h);
            }
        }
        f64::NAN
    }
}

pub(super) fn check_scan(o: &ScanOptions) -> Result<(), CanonicalError> {
    if o.grid < 4 {
        return Err(CanonicalError::InvalidOption {
            name: "grid",
            value: o.grid as f64,
            rule: "must be ≥ 4",
        });
    }
    positive("y_tol", o.y_tol)?;
    if let Some(h) = o.slope_step {
        positive("slope_step", h)?;
    }
    Ok(())
}

pub(super) fn positive(name: &'static str, value: f64) -> Result<(), CanonicalError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CanonicalError::InvalidOption {
            name,
            value,
            rule: "must be finite and > 0",
        })
    }
}
