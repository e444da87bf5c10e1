//! Gains solved on the spot for one run, when no table is given: the
//! orbits at the heights and target velocities the run's look-ups ask for.
//!
//! The controller looks up `(h_d − z_g, v_d)` at the *target* velocity, so
//! the velocity axis needs only the run's target velocities (forward and,
//! in 3-D, lateral). The height axis holds `h_d − z` for every ground
//! level `z` of the run, each with neighbours 5 cm above and below, since
//! the foothold estimate is off by up to `|zd| dt/2` (under 1 cm).

use crate::controller::{Gains, GainsError};
use crate::params::Params;
use crate::solve::orbit::SolverSettings;
use crate::table::batch;

/// How far the height nodes reach around each needed height (m).
const HEIGHT_MARGIN: f64 = 0.05;

/// An owned table of solved cells.
#[derive(Clone, Debug, PartialEq)]
pub struct SpotTable {
    /// Height nodes (m).
    pub heights: Vec<f64>,
    /// Velocity nodes (m/s).
    pub vels: Vec<f64>,
    converged: Vec<bool>,
    u_star: Vec<f64>,
    k: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    /// Why cells failed: `(h_d, v_d, reason)`.
    pub failures: Vec<(f64, f64, String)>,
}

/// Sorted, with near-duplicates (within 1e-9) merged.
fn nodes(mut values: Vec<f64>) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    values.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
    values
}

impl SpotTable {
    /// Solves the cells for apex heights `heights` (m, above the ground)
    /// and target velocities `vels` (m/s), each height with its neighbours
    /// ±5 cm (those above `l0` only).
    pub fn solve(params: &Params, heights: &[f64], vels: &[f64]) -> SpotTable {
        let hs = nodes(
            heights
                .iter()
                .flat_map(|&h| [h - HEIGHT_MARGIN, h, h + HEIGHT_MARGIN])
                .filter(|&h| h > params.l0 + 0.01)
                .collect(),
        );
        let vs = nodes(vels.to_vec());
        let settings = SolverSettings::default();
        let rows: Vec<Vec<batch::Cell>> = {
            use rayon::prelude::*;
            hs.par_iter()
                .map(|&h| batch::solve_row(params, h, &vs, &settings))
                .collect()
        };
        let mut out = SpotTable {
            heights: hs,
            vels: vs,
            converged: Vec::new(),
            u_star: Vec::new(),
            k: Vec::new(),
            a: Vec::new(),
            b: Vec::new(),
            failures: Vec::new(),
        };
        for cell in rows.into_iter().flatten() {
            let (ok, [u, k, a, b]) = match &cell.result {
                Ok(c) => (true, [c.u_star, c.s2s.k, c.s2s.a, c.s2s.b]),
                Err(why) => {
                    out.failures.push((cell.h_d, cell.v_d, why.clone()));
                    (false, [f64::NAN; 4])
                }
            };
            out.converged.push(ok);
            out.u_star.push(u);
            out.k.push(k);
            out.a.push(a);
            out.b.push(b);
        }
        out
    }

    /// The table as the controller borrows it.
    pub fn gains(&self) -> Result<Gains<'_>, GainsError> {
        Gains::new(
            &self.heights,
            &self.vels,
            &self.converged,
            &self.u_star,
            &self.k,
            &self.a,
            &self.b,
        )
    }
}
