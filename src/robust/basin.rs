//! The basin of the closed loop: for every start apex `(z0, vx0)` of a
//! grid, a run of [`DURATION`] from that apex towards the target, judged by
//! [`assess`]. Cells are independent runs, solved in parallel in chunks of
//! `z0` rows and kept in grid order (`z0` outer, `vx0` inner), so the result
//! does not depend on the thread count; [`file`](mod@super::file) streams them
//! to CSV, atomically and resumably.

use super::closed_loop::ClosedLoop;
use super::criterion::{assess, start_apex, Limits, Recovery, DURATION};
use crate::controller::Target;
use crate::sim::{Scenario, ScenarioError};
use crate::table::grid::{Axis, GridError, MAX_CELLS};
use crate::table::TableWriteError;
use crate::ErrorClass;
use rayon::prelude::*;
use serde::Serialize;

/// The start apexes of a basin: every height with every velocity.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct BasinGrid {
    /// Start apex heights `z0` (m, world).
    pub z0: Axis,
    /// Start forward velocities `vx0` (m/s).
    pub vx0: Axis,
}

impl BasinGrid {
    /// The grid of `z0 × vx0`, refused above [`MAX_CELLS`] cells.
    pub fn new(z0: Axis, vx0: Axis) -> Result<BasinGrid, GridError> {
        let cells = z0.len().saturating_mul(vx0.len());
        if cells > MAX_CELLS {
            return Err(GridError::TooLarge { cells });
        }
        Ok(BasinGrid { z0, vx0 })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.z0.len() * self.vx0.len()
    }
}

/// What a basin is of.
#[derive(Clone, Copy, Debug)]
pub struct BasinJob<'a> {
    /// The closed loop.
    pub closed_loop: ClosedLoop<'a>,
    /// The target apex height and velocity.
    pub target: Target,
    /// The start apexes.
    pub grid: &'a BasinGrid,
    /// Worker threads.
    pub threads: usize,
    /// What the runs are judged against.
    pub limits: Limits,
}

/// One cell: a start apex and the verdict on its run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BasinCell {
    /// Start apex height (m).
    pub z0: f64,
    /// Start forward velocity (m/s).
    pub vx0: f64,
    /// The verdict.
    pub recovery: Recovery,
    /// Largest leg compression (m).
    pub max_compression: f64,
    /// Time the run reached (s): [`DURATION`], or when it fell.
    pub t_end: f64,
}

/// Why a basin could not be computed or written.
#[derive(Debug, thiserror::Error)]
pub enum BasinError {
    /// A run cannot be started as asked.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The files cannot be written or resumed.
    #[error(transparent)]
    Files(#[from] TableWriteError),
}

/// A scenario or files refused are input as their errors say; a failed
/// write later is not.
impl ErrorClass for BasinError {
    fn is_input(&self) -> bool {
        match self {
            BasinError::Scenario(e) => e.is_input(),
            BasinError::Files(e) => e.is_input(),
        }
    }
}

/// The scenario of the cell `(z0, vx0)`: [`DURATION`] from that apex
/// towards `target`, undisturbed, its trajectory kept (the criterion reads
/// the thrust commands).
pub fn cell_scenario(target: Target, z0: f64, vx0: f64) -> Scenario {
    let mut s = Scenario::new(DURATION, target);
    s.start_height = z0;
    s.start_velocity = [vx0, 0.0];
    s.record = true;
    s
}

/// Runs the cell `(z0, vx0)` and judges it against `limits`.
pub fn run_cell(
    closed_loop: &ClosedLoop<'_>,
    target: Target,
    limits: &Limits,
    z0: f64,
    vx0: f64,
) -> Result<BasinCell, ScenarioError> {
    let result = closed_loop.run(&cell_scenario(target, z0, vx0))?;
    Ok(BasinCell {
        z0,
        vx0,
        recovery: assess(&result, start_apex(z0, vx0), 0.0, &target, limits),
        max_compression: result.max_compression,
        t_end: result.t_end,
    })
}

/// The rows `rows` (indices into `z0`) of `job`, in order, on `pool`.
pub fn solve_rows(
    job: &BasinJob<'_>,
    rows: std::ops::Range<usize>,
    pool: &rayon::ThreadPool,
) -> Result<Vec<Vec<BasinCell>>, ScenarioError> {
    let nv = job.grid.vx0.len();
    let z0 = &job.grid.z0.values[rows];
    let cells: Vec<Result<BasinCell, ScenarioError>> = pool.install(|| {
        (0..z0.len() * nv)
            .into_par_iter()
            .map(|i| {
                let vx0 = job.grid.vx0.values[i % nv];
                run_cell(&job.closed_loop, job.target, &job.limits, z0[i / nv], vx0)
            })
            .collect()
    });
    let cells = cells.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(cells.chunks(nv).map(<[BasinCell]>::to_vec).collect())
}

/// A pool of `threads` workers.
pub fn pool(threads: usize) -> Result<rayon::ThreadPool, TableWriteError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| TableWriteError::Threads {
            threads,
            message: e.to_string(),
        })
}

/// The whole basin in memory, in grid order (for tests and benchmarks;
/// the command line streams it with [`file::BasinProgress`](super::file::BasinProgress)).
pub fn solve(job: &BasinJob<'_>) -> Result<Vec<BasinCell>, BasinError> {
    let pool = pool(job.threads)?;
    let rows = solve_rows(job, 0..job.grid.z0.len(), &pool)?;
    Ok(rows.into_iter().flatten().collect())
}
