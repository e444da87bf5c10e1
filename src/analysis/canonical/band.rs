//! The band of angles of attack in which a stable fixed point exists, and
//! the kinds of its edges.

use super::error::CanonicalError;
use super::fixed_points::{check_scan, positive, FixedPoint, ScanOptions};
use super::slip::CanonicalSlip;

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

impl CanonicalSlip {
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
