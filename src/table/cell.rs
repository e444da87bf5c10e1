//! One cell of a gain table: the periodic orbit and S2S gains at a desired
//! (apex height, velocity), and a height's row of cells solved by
//! continuation.
//!
//! Each height's row is solved by continuation outward from the in-place
//! orbit (`v = 0`, `u* = 0`): velocities above zero in increasing order,
//! those below in decreasing order, each solve starting from the last good
//! neighbour, with intermediate steps of at most [`CONTINUATION_STEP`]
//! where the grid is coarser, so that no cell lands on a spurious orbit.
//! Rows are independent and are solved in parallel ([`solve_rows`]). A cell
//! that fails holds its reason instead of a solution.
//!
//! A table is of one plant ([`PlantKind`]): the SLIP's Poincaré map or the
//! rigid plant's closed-loop map (docs/model.md §12); each row builds its
//! own map of it.

use crate::params::Params;
use crate::rigid::RigidParamError;
use crate::solve::orbit::{self, Guess, Orbit, OrbitRequest, OrbitWarning, SolverSettings};
use crate::solve::plant::{PlantKind, PlantMap};
use crate::solve::s2s::{self, S2s};

/// The largest velocity step of the continuation along a row (m/s).
pub const CONTINUATION_STEP: f64 = 0.1;

/// A solved cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellData {
    /// The orbit's apex height (m).
    pub z_star: f64,
    /// The orbit's touchdown angle (rad).
    pub u_star: f64,
    /// The S2S linearisation.
    pub s2s: S2s,
    /// `z* − h_d` (m).
    pub height_error: f64,
    /// Newton's final residual.
    pub residual: f64,
    /// Peak leg compression (m).
    pub max_compression: f64,
    /// Whether it stays within the stroke.
    pub stroke_ok: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// Stance duration (s).
    pub t_stance: f64,
    /// The first warning, if any.
    pub warning: Option<OrbitWarning>,
}

/// One cell of the table: the request and what came of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// The solution, or why there is none.
    pub result: Result<CellData, String>,
}

/// Every one-word name [`warning_kind`] gives, for the CSV.
pub const WARNING_KINDS: [&str; 3] = ["unreachable", "spurious", "stroke_exceeded"];

/// The one-word name of a warning, for the CSV.
pub fn warning_kind(w: &OrbitWarning) -> &'static str {
    match w {
        OrbitWarning::Unreachable { .. } => "unreachable",
        OrbitWarning::Spurious { .. } => "spurious",
        OrbitWarning::StrokeExceeded { .. } => "stroke_exceeded",
        OrbitWarning::EnergyImbalance { .. } => "energy_imbalance",
    }
}

/// Solves one orbit from `guess` and linearises it; a cell that did not
/// converge, is spurious, or cannot be linearised is an error with its
/// reason.
fn solve_cell(
    map: &mut PlantMap,
    request: OrbitRequest,
    guess: Guess,
    settings: &SolverSettings,
) -> Result<(Orbit, CellData), String> {
    let o = orbit::solve(map, request, guess, settings).map_err(|e| e.to_string())?;
    if !o.converged {
        return Err(failure_reason(&o));
    }
    if let Some(w @ OrbitWarning::Spurious { .. }) = o.warnings.first() {
        return Err(w.to_string());
    }
    let lin = s2s::linearize_by(map, &o, settings.jacobian, settings.fd)
        .map_err(|e| format!("S2S linearisation failed: {e}"))?;
    let data = CellData {
        z_star: o.z_star,
        u_star: o.u_star,
        s2s: lin,
        height_error: o.height_error,
        residual: o.residual,
        max_compression: o.step.max_compression,
        stroke_ok: o.step.stroke_ok,
        iterations: o.iterations,
        t_stance: o.step.t_stance,
        warning: o.warnings.first().copied(),
    };
    Ok((o, data))
}

/// Why an orbit that came back is not a cell's solution, as a sentence:
/// Newton's stop, or the warning that makes it spurious.
fn failure_reason(o: &Orbit) -> String {
    let imbalance = o
        .warnings
        .iter()
        .find(|w| matches!(w, OrbitWarning::EnergyImbalance { .. }));
    match (o.warnings.first(), imbalance) {
        (Some(w), _) if o.converged => w.to_string(),
        (_, Some(w)) => w.to_string(),
        _ => format!(
            "Newton did not converge: {} after {} iterations (residual {:.1e})",
            o.stop, o.iterations, o.residual
        ),
    }
}

/// The guess a solved cell gives its neighbour: its point and its residual
/// Jacobian, so that Newton starts without four map evaluations.
fn near(c: &CellData) -> Guess {
    Guess::Near {
        z: c.z_star,
        u: c.u_star,
        jacobian: c.s2s.residual_jacobian(),
    }
}

/// Solves the row of height `h_d` over the (strictly increasing) `vels` on
/// the map of `plant`; refused only when the plant's own parameters are
/// invalid (cells that fail hold their reason).
pub fn solve_row(
    params: &Params,
    plant: PlantKind,
    h_d: f64,
    vels: &[f64],
    settings: &SolverSettings,
) -> Result<Vec<Cell>, RigidParamError> {
    let mut map = PlantMap::new(plant, params)?;
    let mut cells: Vec<Cell> = vels
        .iter()
        .map(|&v_d| Cell {
            h_d,
            v_d,
            result: Err(String::new()),
        })
        .collect();
    let in_place = OrbitRequest { h_d, v_d: 0.0 };
    let base = match solve_cell(&mut map, in_place, Guess::NeutralPoint, settings) {
        Ok(b) => b,
        Err(why) => {
            for c in &mut cells {
                c.result = Err(format!("the in-place orbit at this height failed: {why}"));
            }
            return Ok(cells);
        }
    };
    let split = vels.partition_point(|&v| v < 0.0);
    // Upward from 0, then downward from 0.
    let up: Vec<usize> = (split..vels.len()).collect();
    let down: Vec<usize> = (0..split).rev().collect();
    for side in [up, down] {
        // The last good solution on this side: velocity, and the guess it
        // gives its neighbour (the point and its residual Jacobian).
        let mut last = (0.0, near(&base.1));
        for i in side {
            let v = vels[i];
            if v == 0.0 {
                cells[i].result = Ok(base.1);
                continue;
            }
            // Intermediate continuation steps where the grid is coarse.
            let n = ((v - last.0).abs() / CONTINUATION_STEP - 1e-9)
                .ceil()
                .max(1.0) as usize;
            let mut guess = last.1;
            let mut failed = None;
            for s in 1..n {
                let vs = last.0 + (v - last.0) * s as f64 / n as f64;
                match orbit::solve(&mut map, OrbitRequest { h_d, v_d: vs }, guess, settings) {
                    // The same test as a cell's own: converged and not
                    // spurious (an unreachable or stroke warning on the way
                    // does not stop the continuation).
                    Ok(o)
                        if o.converged
                            && !matches!(
                                o.warnings.first(),
                                Some(OrbitWarning::Spurious { .. })
                            ) =>
                    {
                        if let Guess::Near { z, u, .. } = &mut guess {
                            (*z, *u) = (o.z_star, o.u_star);
                        }
                    }
                    other => {
                        let why = match other {
                            Err(e) => e.to_string(),
                            Ok(o) => failure_reason(&o),
                        };
                        failed = Some(format!(
                            "continuation failed at v = {:?} m/s: {why}",
                            crate::params::short(vs)
                        ));
                        break;
                    }
                }
            }
            cells[i].result = match failed {
                Some(why) => Err(why),
                None => solve_cell(&mut map, OrbitRequest { h_d, v_d: v }, guess, settings).map(
                    |(_, data)| {
                        last = (v, near(&data));
                        data
                    },
                ),
            };
        }
    }
    Ok(cells)
}

/// Solves the rows of `heights` over the (strictly increasing) `vels` on
/// the map of `plant`, in parallel on the current rayon pool (one map per
/// row); the rows in the order of `heights`, whatever the thread count.
pub fn solve_rows(
    params: &Params,
    plant: PlantKind,
    heights: &[f64],
    vels: &[f64],
    settings: &SolverSettings,
) -> Result<Vec<Vec<Cell>>, RigidParamError> {
    use rayon::prelude::*;
    // Checked once up front, so that a plant that cannot be built fails
    // before any work.
    PlantMap::new(plant, params)?;
    heights
        .par_iter()
        .map(|&h| solve_row(params, plant, h, vels, settings))
        .collect()
}
