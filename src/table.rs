//! Gain tables: periodic orbits and S2S gains over a grid of (apex height,
//! velocity) requests, solved in parallel and streamed to CSV.
//!
//! Each height's row is solved by continuation outward from the in-place
//! orbit (`v = 0`, `u* = 0`): velocities above zero in increasing order,
//! those below in decreasing order, each solve starting from the last good
//! neighbour, with intermediate steps of at most [`CONTINUATION_STEP`]
//! where the grid is coarser, so that no cell lands on a spurious orbit.
//! Rows are independent and are solved in parallel; they are written in
//! grid order, so the output does not depend on the thread count. A cell
//! that fails is a row with `converged = false` and empty numbers, its
//! reason recorded in the JSON sidecar; the batch goes on.
//!
//! Files are written under `<out>.partial` and renamed into place once
//! complete, so no half-written table ever appears under the final name.

use crate::grid::Grid;
use crate::map::PoincareMap;
use crate::orbit::{self, Guess, Orbit, OrbitRequest, OrbitWarning, SolverSettings};
use crate::params::Params;
use crate::s2s::{self, S2s};
use serde::Serialize;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The largest velocity step of the continuation along a row (m/s).
pub const CONTINUATION_STEP: f64 = 0.1;

/// The leading CSV columns, in order (more follow).
pub const COLUMNS: [&str; 13] = [
    "h_d",
    "v_d",
    "converged",
    "z_star",
    "u_star",
    "A",
    "B",
    "K",
    "Bz",
    "height_error",
    "residual",
    "max_compression",
    "stroke_ok",
];

/// The columns after [`COLUMNS`].
pub const EXTRA_COLUMNS: [&str; 3] = ["iterations", "t_stance", "warning"];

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

impl Cell {
    /// The cell as one CSV line (without the newline). Numbers use the
    /// shortest representation that reads back exactly (`{:?}`: exponent
    /// notation for very small and large magnitudes).
    pub fn csv(&self) -> String {
        let num = |v: f64| format!("{v:?}");
        let mut f: Vec<String> = vec![num(self.h_d), num(self.v_d)];
        match &self.result {
            Ok(c) => {
                f.push("true".into());
                for v in [
                    c.z_star,
                    c.u_star,
                    c.s2s.a,
                    c.s2s.b,
                    c.s2s.k,
                    c.s2s.bz,
                    c.height_error,
                    c.residual,
                    c.max_compression,
                ] {
                    f.push(num(v));
                }
                f.push(c.stroke_ok.to_string());
                f.push(c.iterations.to_string());
                f.push(num(c.t_stance));
                f.push(c.warning.map_or(String::new(), |w| warning_kind(&w).into()));
            }
            Err(_) => {
                f.push("false".into());
                f.extend(std::iter::repeat_n(String::new(), 13));
            }
        }
        f.join(",")
    }
}

/// The one-word name of a warning, for the CSV.
pub fn warning_kind(w: &OrbitWarning) -> &'static str {
    match w {
        OrbitWarning::Unreachable { .. } => "unreachable",
        OrbitWarning::Spurious { .. } => "spurious",
        OrbitWarning::StrokeExceeded { .. } => "stroke_exceeded",
    }
}

/// The CSV header line (without the newline).
pub fn header() -> String {
    COLUMNS
        .iter()
        .chain(EXTRA_COLUMNS.iter())
        .copied()
        .collect::<Vec<_>>()
        .join(",")
}

/// Solves one orbit from `guess` and linearises it; a cell that did not
/// converge, is spurious, or cannot be linearised is an error with its
/// reason.
fn solve_cell(
    map: &mut PoincareMap,
    request: OrbitRequest,
    guess: Guess,
    settings: &SolverSettings,
) -> Result<(Orbit, CellData), String> {
    let o = orbit::solve(map, request, guess, settings).map_err(|e| e.to_string())?;
    if !o.converged {
        return Err(format!(
            "Newton did not converge ({:?} after {} iterations, residual {:.1e})",
            o.stop, o.iterations, o.residual
        ));
    }
    if let Some(w @ OrbitWarning::Spurious { .. }) = o.warnings.first() {
        return Err(w.to_string());
    }
    let lin = s2s::linearize(map, &o, settings.fd)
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

/// The guess a solved cell gives its neighbour: its point and its residual
/// Jacobian, so that Newton starts without four map evaluations.
fn near(c: &CellData) -> Guess {
    Guess::Near {
        z: c.z_star,
        u: c.u_star,
        jacobian: orbit::residual_jacobian(&c.s2s),
    }
}

/// Solves the row of height `h_d` over the (strictly increasing) `vels`.
pub fn solve_row(params: &Params, h_d: f64, vels: &[f64], settings: &SolverSettings) -> Vec<Cell> {
    let mut map = PoincareMap::new(*params);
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
            return cells;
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
                    Ok(o) if o.converged && o.warnings.is_empty() => {
                        if let Guess::Near { z, u, .. } = &mut guess {
                            (*z, *u) = (o.z_star, o.u_star);
                        }
                    }
                    other => {
                        let why = match other {
                            Err(e) => e.to_string(),
                            Ok(o) => format!("residual {:.1e}, {:?}", o.residual, o.warnings),
                        };
                        failed = Some(format!("continuation failed at v = {vs:?} m/s: {why}"));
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
    cells
}

/// Why a table could not be written.
#[derive(Debug, thiserror::Error)]
pub enum TableWriteError {
    /// The output file cannot be created or written.
    #[error("cannot write `{}`: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Threads { threads: usize, message: String },
}

/// A file written under `<path>.partial` and renamed into place on
/// [`AtomicFile::commit`]; dropped uncommitted, it removes the partial file.
pub struct AtomicFile {
    path: PathBuf,
    partial: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates `<path>.partial` (fails at once if the place is unwritable).
    pub fn create(path: &Path) -> Result<AtomicFile, TableWriteError> {
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = File::create(&partial).map_err(|source| TableWriteError::Io {
            path: path.to_owned(),
            source,
        })?;
        Ok(AtomicFile {
            path: path.to_owned(),
            partial,
            out: Some(BufWriter::new(file)),
        })
    }

    /// Appends one line.
    pub fn line(&mut self, text: &str) -> Result<(), TableWriteError> {
        let io = |source| TableWriteError::Io {
            path: self.partial.clone(),
            source,
        };
        match self.out.as_mut() {
            Some(w) => w
                .write_all(text.as_bytes())
                .and_then(|()| w.write_all(b"\n"))
                .map_err(io),
            None => Ok(()),
        }
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<(), TableWriteError> {
        let io = |path: &Path, source| TableWriteError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(w) = self.out.take() {
            let file = w
                .into_inner()
                .map_err(|e| io(&self.partial, e.into_error()))?;
            file.sync_all().map_err(|e| io(&self.partial, e))?;
        }
        std::fs::rename(&self.partial, &self.path).map_err(|e| io(&self.path, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.is_some() {
            self.out = None;
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

/// A failed cell, as the sidecar records it.
#[derive(Clone, Debug, Serialize)]
pub struct Failure {
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// Why it failed.
    pub reason: String,
}

/// A cell with a warning, as the sidecar records it.
#[derive(Clone, Debug, Serialize)]
pub struct Flagged {
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// The warning.
    pub warning: OrbitWarning,
    /// As a sentence.
    pub message: String,
}

/// What a table run did.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Cells in the grid.
    pub cells: usize,
    /// Cells that failed.
    pub failed: Vec<Failure>,
    /// Converged cells with a warning.
    pub flagged: Vec<Flagged>,
}

/// Solves `grid` with `threads` worker threads and streams the rows to
/// `csv` in grid order, calling `progress(cells_done)` after each chunk.
pub fn run(
    params: &Params,
    grid: &Grid,
    threads: usize,
    csv: &mut AtomicFile,
    mut progress: impl FnMut(usize),
) -> Result<Summary, TableWriteError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| TableWriteError::Threads {
            threads,
            message: e.to_string(),
        })?;
    let settings = SolverSettings::default();
    let vels = &grid.vels.values;
    csv.line(&header())?;
    let mut summary = Summary {
        cells: grid.cells(),
        failed: Vec::new(),
        flagged: Vec::new(),
    };
    // Rows in chunks of a few per thread: memory stays flat in the number
    // of heights, and the order of the output is the grid's.
    let chunk = 2 * threads.max(1);
    let mut done = 0;
    for heights in grid.heights.values.chunks(chunk) {
        let rows: Vec<Vec<Cell>> = pool.install(|| {
            heights
                .par_iter()
                .map(|&h| solve_row(params, h, vels, &settings))
                .collect()
        });
        for cell in rows.iter().flatten() {
            csv.line(&cell.csv())?;
            match &cell.result {
                Err(reason) => summary.failed.push(Failure {
                    h_d: cell.h_d,
                    v_d: cell.v_d,
                    reason: reason.clone(),
                }),
                Ok(CellData {
                    warning: Some(w), ..
                }) => summary.flagged.push(Flagged {
                    h_d: cell.h_d,
                    v_d: cell.v_d,
                    warning: *w,
                    message: w.to_string(),
                }),
                Ok(_) => {}
            }
        }
        done += rows.iter().map(Vec::len).sum::<usize>();
        progress(done);
    }
    Ok(summary)
}

/// The JSON sidecar: everything needed to know what the table is.
#[derive(Clone, Debug, Serialize)]
pub struct Sidecar<'a> {
    /// `slipsearch`.
    pub generator: &'static str,
    /// The crate version.
    pub version: &'static str,
    /// The parameters, as the TOML file `--params` reads.
    pub params_toml: String,
    /// The parameters, as an object.
    pub params: serde_json::Value,
    /// The grid.
    pub grid: &'a Grid,
    /// Tolerances of the integration and the orbit solve.
    pub tolerances: serde_json::Value,
    /// The CSV columns.
    pub columns: Vec<&'static str>,
    /// Failed cells and flagged ones.
    pub summary: &'a Summary,
}

impl<'a> Sidecar<'a> {
    /// The sidecar of a table of `grid` with `params`.
    pub fn new(params: &Params, grid: &'a Grid, summary: &'a Summary) -> Sidecar<'a> {
        let params_toml = params.to_toml();
        let params_value = toml::from_str::<toml::Table>(&params_toml)
            .ok()
            .and_then(|t| serde_json::to_value(t).ok())
            .unwrap_or(serde_json::Value::Null);
        let s = SolverSettings::default();
        Sidecar {
            generator: "slipsearch",
            version: env!("CARGO_PKG_VERSION"),
            params_toml,
            params: params_value,
            grid,
            tolerances: serde_json::json!({
                "rtol": params.rtol,
                "atol": params.atol,
                "residual_tol": s.tol,
                "max_iter": s.max_iter,
                "fd_steps": s.fd,
                "continuation_step": CONTINUATION_STEP,
            }),
            columns: COLUMNS
                .iter()
                .chain(EXTRA_COLUMNS.iter())
                .copied()
                .collect(),
            summary,
        }
    }
}

/// The sidecar's path beside `csv`: `gains.csv` → `gains.json`.
pub fn sidecar_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}
