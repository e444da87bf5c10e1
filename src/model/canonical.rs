//! The canonical conservative SLIP of Seyfarth, Geyer & Herr (J Exp Biol
//! 206:2547, 2003, Fig. 6) and Seyfarth et al. (J Biomech 35:649, 2002):
//! the apex-height return map at fixed system energy, its fixed points and
//! the band of angles of attack in which a stable fixed point exists.
//!
//! The model is the map of [`crate::model::map`] with the leg held at the
//! touchdown angle all through flight ([`Swing::Hold`]), no damping and no
//! thrust (`d = 0`, `F_min = F_max = 0`, so the CLF-QP thrust is clamped to
//! 0). It conserves the mechanical energy, so an apex is fixed by its height
//! alone:
//!
//! ```text
//! E   = ½ m vx² + m g y                  system energy            (J)
//! vx  = sqrt(2 (E − m g y) / m)          forward speed at apex y  (m/s)
//! y'  = P(y; α0)                         next apex height         (m)
//! α0  = π/2 − u                          angle of attack from the ground;
//!                                        u = leg angle from the vertical,
//!                                        foot ahead (MODEL.md §1)
//! ```
//!
//! An apex height is feasible for `α0` when the leg can be held there and
//! the mass still moves:
//!
//! ```text
//! l0 sin α0  <  y  ≤  E / (m g)
//! ```
//!
//! A fixed point `y* = P(y*)` is stable when `|P'(y*)| < 1`. As `α0`
//! varies, fixed points are born in pairs at a saddle-node (`P' = +1`) and
//! the stable one of the pair loses stability where `P' = −1`; the band of
//! [`CanonicalSlip::stable_band`] is bounded by those two events.
//!
//! The return map counts a step that ends moving backwards (`xd' ≤ 0`) as a
//! failure, as Seyfarth et al. do: such a step is not running, although its
//! apex height may coincide with the previous one.

use core::f64::consts::FRAC_PI_2;

use crate::controller::swing::Swing;
use crate::model::map::{Apex, MapError, PoincareMap, StepReport};
use crate::params::{ParamError, Params};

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

/// Why a canonical-SLIP computation failed.
#[derive(Debug, thiserror::Error)]
pub enum CanonicalError {
    /// The constants do not form a valid parameter set.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The system energy is not finite or not positive.
    #[error("system energy {energy} J must be finite and > 0")]
    InvalidEnergy {
        /// The energy given (J).
        energy: f64,
    },
    /// A height or an angle is NaN or infinite.
    #[error("`{name}` is not finite ({value})")]
    NonFinite {
        /// Which input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The apex lies above the height the energy can reach.
    #[error("apex height {y} m is above E/(m g) = {y_max} m: no forward speed is left")]
    AboveEnergy {
        /// The apex height (m).
        y: f64,
        /// `E/(m g)` (m).
        y_max: f64,
    },
    /// The step ended moving backwards or standing: not running.
    #[error("the step reverses: forward speed at the next apex {v_next} m/s ≤ 0")]
    Reversed {
        /// Forward speed at the next apex (m/s).
        v_next: f64,
    },
    /// The one-step map failed (apex below touchdown height, the mass hit
    /// the ground, no ascent, …).
    #[error(transparent)]
    Map(#[from] MapError),
    /// A scan or band option breaks its rule.
    #[error("invalid option `{name}` = {value}: {rule}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule broken.
        rule: &'static str,
    },
    /// The band search needs a stable fixed point at its seed angle.
    #[error("no stable fixed point at the seed angle of attack {alpha_deg}°")]
    NoStableSeed {
        /// The seed angle of attack (deg from the ground).
        alpha_deg: f64,
    },
    /// The coarse scan found stable fixed points all the way to its reach
    /// (or to the end of the valid angles): the band has no edge there.
    #[error("stable fixed points persist up to {alpha_deg}°, the end of the search")]
    BandOpen {
        /// The last angle scanned (deg from the ground).
        alpha_deg: f64,
    },
}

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

/// How [`CanonicalSlip::stable_band`] searches the angles of attack.
/// Angles in degrees from the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandOptions {
    /// An angle inside the band (deg) (Seyfarth et al.: 68°).
    pub seed_deg: f64,
    /// Step of the coarse scan outward from the seed (deg) (> 0).
    pub coarse_step_deg: f64,
    /// Width to which each edge is bisected (deg) (> 0).
    pub tol_deg: f64,
    /// How far the coarse scan goes from the seed on each side before it
    /// gives up (deg) (> 0).
    pub reach_deg: f64,
    /// How each angle is searched for fixed points.
    pub scan: ScanOptions,
}

impl Default for BandOptions {
    fn default() -> Self {
        BandOptions {
            seed_deg: 68.0,
            coarse_step_deg: 0.25,
            tol_deg: 1e-4,
            reach_deg: 20.0,
            scan: ScanOptions::default(),
        }
    }
}

/// How the stable fixed point is lost at an edge of the band.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeKind {
    /// The stable and the unstable fixed point merge (`P' → +1`) and vanish.
    SaddleNode,
    /// The fixed point persists but `P' → −1` (period doubling).
    PeriodDoubling,
}

impl EdgeKind {
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            EdgeKind::SaddleNode => "saddle-node",
            EdgeKind::PeriodDoubling => "slope -1",
        }
    }
}

/// One edge of the stable band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandEdge {
    /// The edge, midpoint of the final bracket (deg from the ground).
    pub deg: f64,
    /// Bracket side with a stable fixed point (deg).
    pub inside_deg: f64,
    /// Bracket side without one (deg); `|inside − outside| ≤ tol_deg`.
    pub outside_deg: f64,
    /// The stable fixed point at `inside_deg`, the one closest to losing
    /// stability.
    pub point: FixedPoint,
    /// How stability is lost, from the sign of `point.slope`.
    pub kind: EdgeKind,
}

/// The band of angles of attack with a stable fixed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StableBand {
    /// Lower edge (flatter leg).
    pub lo: BandEdge,
    /// Upper edge (steeper leg).
    pub hi: BandEdge,
    /// Angles searched for fixed points, coarse and bisection together.
    pub scans: usize,
}

impl StableBand {
    /// `(lo, hi)` (deg from the ground).
    pub fn degrees(&self) -> (f64, f64) {
        (self.lo.deg, self.hi.deg)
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
            .unwrap_or(self.params().rtol.cbrt() * self.constants.l0);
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

    /// The band of angles of attack (deg from the ground) in which a stable
    /// fixed point exists, around `options.seed_deg`:
    ///
    /// ```text
    /// S(α0) = "fixed_points(α0) has a point with |P'| < 1"
    /// coarse: α = seed ∓ j·step, j = 1, 2, …  until S(α) is false
    /// edges:  bisection on S between the last true and the first false α,
    ///         to a bracket ≤ tol_deg
    /// ```
    ///
    /// The coarse step must be finer than any gap in the band; the edge
    /// kinds (saddle-node, slope −1) are read off the slope at the inner end.
    pub fn stable_band(&mut self, options: &BandOptions) -> Result<StableBand, CanonicalError> {
        check_band(options)?;
        let mut scans = 0;
        let seed = options.seed_deg;
        if self.stable_at(seed, &options.scan, &mut scans)?.is_none() {
            return Err(CanonicalError::NoStableSeed { alpha_deg: seed });
        }
        let lo = self.edge(-1.0, options, &mut scans)?;
        let hi = self.edge(1.0, options, &mut scans)?;
        Ok(StableBand { lo, hi, scans })
    }

    /// One edge of the band, searching from the seed in `direction` (±1).
    fn edge(
        &mut self,
        direction: f64,
        options: &BandOptions,
        scans: &mut usize,
    ) -> Result<BandEdge, CanonicalError> {
        let seed = options.seed_deg;
        let step = options.coarse_step_deg;
        // Every valid angle of attack lies in (0°, 180°).
        let (min_deg, max_deg) = (1e-9, 180.0 - 1e-9);
        let mut inside = seed;
        let mut outside = None;
        let mut j = 1.0;
        while j * step <= options.reach_deg {
            let a = (seed + direction * j * step).clamp(min_deg, max_deg);
            if self.stable_at(a, &options.scan, scans)?.is_none() {
                outside = Some(a);
                break;
            }
            inside = a;
            if a == min_deg || a == max_deg {
                break;
            }
            j += 1.0;
        }
        let Some(mut outside) = outside else {
            return Err(CanonicalError::BandOpen { alpha_deg: inside });
        };
        while (outside - inside).abs() > options.tol_deg {
            let mid = 0.5 * (inside + outside);
            if self.stable_at(mid, &options.scan, scans)?.is_some() {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        let point = self
            .stable_points(inside, &options.scan, scans)?
            .into_iter()
            .max_by(|a, b| a.slope.abs().total_cmp(&b.slope.abs()))
            .ok_or(CanonicalError::NoStableSeed { alpha_deg: inside })?;
        Ok(BandEdge {
            deg: 0.5 * (inside + outside),
            inside_deg: inside,
            outside_deg: outside,
            point,
            kind: if point.slope > 0.0 {
                EdgeKind::SaddleNode
            } else {
                EdgeKind::PeriodDoubling
            },
        })
    }

    fn stable_at(
        &mut self,
        alpha_deg: f64,
        options: &ScanOptions,
        scans: &mut usize,
    ) -> Result<Option<FixedPoint>, CanonicalError> {
        Ok(self
            .stable_points(alpha_deg, options, scans)?
            .first()
            .copied())
    }

    fn stable_points(
        &mut self,
        alpha_deg: f64,
        options: &ScanOptions,
        scans: &mut usize,
    ) -> Result<Vec<FixedPoint>, CanonicalError> {
        *scans += 1;
        let scan = self.fixed_points(alpha_deg.to_radians(), options)?;
        Ok(scan.points.into_iter().filter(|p| p.stable).collect())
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

    /// Brent's method (Brent 1973, *Algorithms for Minimization without
    /// Derivatives*, ch. 4, `zeroin`) on `g = P − y` in a sign-change
    /// bracket; returns `(y*, g(y*))`, `None` if the map fails inside.
    fn brent(
        &mut self,
        (mut a, mut fa): (f64, f64),
        (mut b, mut fb): (f64, f64),
        alpha0: f64,
        tol: f64,
    ) -> Option<(f64, f64)> {
        if fa == 0.0 {
            return Some((a, fa));
        }
        if fb == 0.0 {
            return Some((b, fb));
        }
        let (mut c, mut fc) = (a, fa);
        let mut d = b - a;
        let mut e = d;
        for _ in 0..200 {
            if (fb < 0.0) == (fc < 0.0) {
                (c, fc) = (a, fa);
                d = b - a;
                e = d;
            }
            if fc.abs() < fb.abs() {
                (a, fa) = (b, fb);
                (b, fb) = (c, fc);
                (c, fc) = (a, fa);
            }
            let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
            let xm = 0.5 * (c - b);
            if xm.abs() <= tol1 || fb == 0.0 {
                return Some((b, fb));
            }
            if e.abs() >= tol1 && fa.abs() > fb.abs() {
                // Inverse quadratic interpolation, or secant.
                let s = fb / fa;
                let (mut p, mut q) = if a == c {
                    (2.0 * xm * s, 1.0 - s)
                } else {
                    let q = fa / fc;
                    let r = fb / fc;
                    (
                        s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0)),
                        (q - 1.0) * (r - 1.0) * (s - 1.0),
                    )
                };
                if p > 0.0 {
                    q = -q;
                }
                p = p.abs();
                if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                    e = d;
                    d = p / q;
                } else {
                    d = xm;
                    e = d;
                }
            } else {
                d = xm;
                e = d;
            }
            (a, fa) = (b, fb);
            b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
            fb = self.residual(b, alpha0)?;
        }
        Some((b, fb))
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

fn check_scan(o: &ScanOptions) -> Result<(), CanonicalError> {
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

fn check_band(o: &BandOptions) -> Result<(), CanonicalError> {
    if !(o.seed_deg.is_finite() && o.seed_deg > 0.0 && o.seed_deg < 180.0) {
        return Err(CanonicalError::InvalidOption {
            name: "seed_deg",
            value: o.seed_deg,
            rule: "must be in (0, 180)",
        });
    }
    positive("coarse_step_deg", o.coarse_step_deg)?;
    positive("tol_deg", o.tol_deg)?;
    positive("reach_deg", o.reach_deg)?;
    check_scan(&o.scan)
}

fn positive(name: &'static str, value: f64) -> Result<(), CanonicalError> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
