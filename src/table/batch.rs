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

pub use crate::io::atomic::partial_path;
use crate::io::atomic::{AtomicFile, WriteError};
use crate::model::map::PoincareMap;
use crate::params::Params;
use crate::solve::orbit::{self, Guess, Orbit, OrbitRequest, OrbitWarning, SolverSettings};
use crate::solve::s2s::{self, S2s};
use crate::table::grid::Grid;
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
        jacobian: c.s2s.residual_jacobian(),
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
    /// Shares that do not make one table.
    #[error("cannot merge: {why}")]
    Merge { why: String },
    /// An interrupted run cannot be resumed.
    #[error("cannot resume `{}`: {why}", path.display())]
    Resume { path: PathBuf, why: String },
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Threads { threads: usize, message: String },
}

impl From<WriteError> for TableWriteError {
    fn from(e: WriteError) -> Self {
        TableWriteError::Io {
            path: e.path,
            source: e.source,
        }
    }
}

/// A failed cell, as the sidecar records it.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Failure {
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// Why it failed.
    pub reason: String,
}

/// A cell with a warning, as the sidecar records it.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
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
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Summary {
    /// Cells in the grid.
    pub cells: usize,
    /// Cells that failed.
    pub failed: Vec<Failure>,
    /// Converged cells with a warning.
    pub flagged: Vec<Flagged>,
}

/// One share of a grid's height rows: `index` of `count` (1-based), a
/// contiguous block of rows, so that the shares joined in order are the
/// whole table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which share, from 1.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `I/N` with `1 ≤ I ≤ N`.
    pub fn parse(text: &str) -> Option<Shard> {
        let (i, n) = text.split_once('/')?;
        let (index, count) = (i.trim().parse().ok()?, n.trim().parse().ok()?);
        (1 <= index && index <= count).then_some(Shard { index, count })
    }

    /// The height rows of this share, of `nh` in all.
    pub fn rows(&self, nh: usize) -> std::ops::Range<usize> {
        (self.index - 1) * nh / self.count..self.index * nh / self.count
    }
}

/// A table run: what to solve and how.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// The model.
    pub params: &'a Params,
    /// The whole grid.
    pub grid: &'a Grid,
    /// The share of it this run solves.
    pub shard: Shard,
    /// Worker threads.
    pub threads: usize,
}

/// One journal record: what a failed or flagged cell of row `row` needs
/// in the sidecar, kept beside the partial CSV so an interrupted run can
/// be resumed.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
struct Record {
    row: usize,
    failed: Option<Failure>,
    flagged: Option<Flagged>,
}

/// The journal's first line: what the partial table is of.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
struct Manifest {
    version: String,
    params_toml: String,
    grid: serde_json::Value,
    shard: Shard,
}

/// The files of a run in progress: `<out>.partial` (the CSV so far) and
/// `<out>.journal` (the manifest, then one record per failed or flagged
/// cell), both flushed after every chunk of rows.
pub struct Progress {
    csv: AtomicFile,
    /// The sidecar's partial file, created up front so that an unwritable
    /// place fails before any work.
    sidecar: Option<AtomicFile>,
    journal: BufWriter<File>,
    journal_path: PathBuf,
    /// Height rows done (absolute indices `< next_row` within the shard).
    next_row: usize,
    summary: Summary,
}

impl Progress {
    /// Starts a run of `job` writing `out`: creates the partial CSV with its
    /// header and the journal with its manifest.
    pub fn start(job: &Job<'_>, out: &Path) -> Result<Progress, TableWriteError> {
        not_a_directory(out)?;
        let mut csv = AtomicFile::create(out)?;
        csv.line(&header())?;
        let first = job.shard.rows(job.grid.heights.len()).start;
        Progress::open(csv, out, first, Summary::new(job), &manifest(job), &[])
    }

    /// Picks up an interrupted run of `job` writing `out`: checks that the
    /// journal's manifest matches the job, keeps the partial CSV's complete
    /// height rows and their journal records, drops the rest.
    pub fn resume(job: &Job<'_>, out: &Path) -> Result<Progress, TableWriteError> {
        not_a_directory(out)?;
        let journal_path = journal_path(out);
        let partial = partial_path(out);
        let bad = |why: String| TableWriteError::Resume {
            path: out.to_owned(),
            why,
        };
        let journal = std::fs::read_to_string(&journal_path)
            .map_err(|_| bad("there is no interrupted run of it to resume".into()))?;
        let mut lines = journal.lines();
        let found: Manifest = lines
            .next()
            .and_then(|l| serde_json::from_str(l).ok())
            .ok_or_else(|| bad("its journal is unreadable".into()))?;
        if found != manifest(job) {
            return Err(bad(
                "the interrupted run had other parameters, grid, shard or version; start anew \
                 without --resume"
                    .into(),
            ));
        }
        let text = std::fs::read(&partial).map_err(|_| {
            bad(format!(
                "its partial table {} is missing",
                partial.display()
            ))
        })?;
        let head = format!("{}\n", header());
        if !text.starts_with(head.as_bytes()) {
            return Err(bad(
                "its partial table has no complete header (or another one); start anew".into(),
            ));
        }
        // Complete lines only, then whole height rows only.
        let complete = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let body_lines = text[..complete]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            .saturating_sub(1);
        let nv = job.grid.vels.len();
        let range = job.shard.rows(job.grid.heights.len());
        let rows_done = (body_lines / nv).min(range.len());
        // Rows the journal has finished (its markers, in order from the
        // shard's first row): a row counts as done only if both the CSV and
        // the journal have it.
        let mut all = Vec::new();
        for line in lines {
            let Ok(r) = serde_json::from_str::<Record>(line) else {
                break; // a torn last line
            };
            all.push(r);
        }
        let mut journal_done = 0;
        for r in &all {
            if r.failed.is_none() && r.flagged.is_none() && r.row == range.start + journal_done {
                journal_done += 1;
            }
        }
        let rows_done = rows_done.min(journal_done);
        let mut keep = 0;
        let mut seen = 0;
        for (i, &b) in text.iter().enumerate() {
            if b == b'\n' {
                seen += 1;
                if seen == 1 + rows_done * nv {
                    keep = i + 1;
                    break;
                }
            }
        }
        let next_row = range.start + rows_done;
        let mut summary = Summary::new(job);
        let records: Vec<Record> = all.into_iter().filter(|r| r.row < next_row).collect();
        for r in &records {
            summary.absorb(r);
        }
        let csv = AtomicFile::reopen(out, keep as u64)?;
        Progress::open(csv, out, next_row, summary, &found, &records)
    }

    /// A run at `next_row` with a fresh journal of `manifest` and `records`
    /// (written beside and renamed over the old one, so a crash meanwhile
    /// leaves the old one whole) and the sidecar's partial file.
    fn open(
        csv: AtomicFile,
        out: &Path,
        next_row: usize,
        summary: Summary,
        manifest: &Manifest,
        records: &[Record],
    ) -> Result<Progress, TableWriteError> {
        let sidecar = AtomicFile::create(&sidecar_path(out))?;
        let journal_path = journal_path(out);
        let io = |path: &Path, source| TableWriteError::Io {
            path: path.to_owned(),
            source,
        };
        let mut tmp = journal_path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        let json = |e: serde_json::Error| io(&tmp, std::io::Error::other(e));
        let mut text = serde_json::to_string(manifest).map_err(json)?;
        text.push('\n');
        for r in records {
            text.push_str(&serde_json::to_string(r).map_err(json)?);
            text.push('\n');
        }
        std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
        std::fs::rename(&tmp, &journal_path).map_err(|e| io(&journal_path, e))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&journal_path)
            .map_err(|e| io(&journal_path, e))?;
        Ok(Progress {
            csv,
            sidecar: Some(sidecar),
            journal: BufWriter::new(file),
            journal_path,
            next_row,
            summary,
        })
    }

    /// Stops here, leaving the partial files for [`Progress::resume`].
    pub fn interrupt(mut self) -> Result<(), TableWriteError> {
        self.flush()?;
        Ok(self.csv.keep_partial()?)
    }

    /// Height rows already done (absolute index of the next one).
    pub fn next_row(&self) -> usize {
        self.next_row
    }

    fn journal_line<T: Serialize>(&mut self, value: &T) -> Result<(), TableWriteError> {
        let text = serde_json::to_string(value).map_err(|e| TableWriteError::Io {
            path: self.journal_path.clone(),
            source: std::io::Error::other(e),
        })?;
        self.journal
            .write_all(text.as_bytes())
            .and_then(|()| self.journal.write_all(b"\n"))
            .map_err(|source| TableWriteError::Io {
                path: self.journal_path.clone(),
                source,
            })
    }

    fn flush(&mut self) -> Result<(), TableWriteError> {
        self.csv.flush()?;
        self.journal.flush().map_err(|source| TableWriteError::Io {
            path: self.journal_path.clone(),
            source,
        })
    }

    /// Journals the solved row `row`: a record per failed or flagged cell,
    /// then the row's marker (a record with neither).
    fn journal_row(&mut self, row: usize, cells: &[Cell]) -> Result<(), TableWriteError> {
        for cell in cells {
            let record = match &cell.result {
                Err(reason) => Record {
                    row,
                    failed: Some(Failure {
                        h_d: cell.h_d,
                        v_d: cell.v_d,
                        reason: reason.clone(),
                    }),
                    flagged: None,
                },
                Ok(CellData {
                    warning: Some(w), ..
                }) => Record {
                    row,
                    failed: None,
                    flagged: Some(Flagged {
                        h_d: cell.h_d,
                        v_d: cell.v_d,
                        warning: *w,
                        message: w.to_string(),
                    }),
                },
                Ok(_) => continue,
            };
            self.summary.absorb(&record);
            self.journal_line(&record)?;
        }
        self.journal_line(&Record {
            row,
            failed: None,
            flagged: None,
        })
    }

    /// Appends a chunk of solved rows starting at row `first`: journal
    /// first (flushed), then the CSV, so that no CSV row is ever on disk
    /// without its journal records.
    fn push_rows(&mut self, first: usize, rows: &[Vec<Cell>]) -> Result<(), TableWriteError> {
        for (k, cells) in rows.iter().enumerate() {
            self.journal_row(first + k, cells)?;
        }
        self.journal.flush().map_err(|source| TableWriteError::Io {
            path: self.journal_path.clone(),
            source,
        })?;
        for cell in rows.iter().flatten() {
            self.csv.line(&cell.csv())?;
        }
        self.csv.flush()?;
        self.next_row = first + rows.len();
        Ok(())
    }

    /// Writes the sidecar and renames it, then the table, into place, and
    /// removes the journal. Should that fail, the partial files stay for
    /// `--resume`.
    pub fn finish(mut self, job: &Job<'_>, _out: &Path) -> Result<Summary, TableWriteError> {
        let text = serde_json::to_string_pretty(&Sidecar::new(job, &self.summary)).map_err(|e| {
            TableWriteError::Io {
                path: self.journal_path.clone(),
                source: std::io::Error::other(e),
            }
        });
        let sidecar = self.sidecar.take();
        let written = text.and_then(|text| match sidecar {
            Some(mut json) => {
                json.line(&text)?;
                Ok(json.commit()?)
            }
            None => Ok(()),
        });
        if let Err(e) = written {
            let _ = self.flush();
            let _ = self.csv.keep_partial();
            return Err(e);
        }
        self.csv.commit()?;
        let _ = self.journal.flush();
        let _ = std::fs::remove_file(&self.journal_path);
        Ok(self.summary)
    }
}

fn manifest(job: &Job<'_>) -> Manifest {
    Manifest {
        version: env!("CARGO_PKG_VERSION").into(),
        params_toml: job.params.to_toml(),
        grid: serde_json::to_value(job.grid).unwrap_or(serde_json::Value::Null),
        shard: job.shard,
    }
}

/// Refuses an output path (or its sidecar's) that is a directory.
fn not_a_directory(out: &Path) -> Result<(), TableWriteError> {
    for p in [out.to_owned(), sidecar_path(out)] {
        if p.is_dir() {
            return Err(TableWriteError::Io {
                path: p,
                source: std::io::Error::other("it is a directory"),
            });
        }
    }
    Ok(())
}

/// `<out>.journal`.
pub fn journal_path(out: &Path) -> PathBuf {
    let mut p = out.as_os_str().to_owned();
    p.push(".journal");
    PathBuf::from(p)
}

/// Solves the rows of `job` from `progress.next_row()` on, streaming them
/// to the partial files in grid order (flushed after every chunk), and
/// calls `report(cells_done)` after each chunk. Interrupting it loses at
/// most the chunk in flight; [`Progress::resume`] picks up from there.
pub fn run(
    job: &Job<'_>,
    progress: &mut Progress,
    stop_after_rows: Option<usize>,
    mut report: impl FnMut(usize),
) -> Result<bool, TableWriteError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(job.threads)
        .build()
        .map_err(|e| TableWriteError::Threads {
            threads: job.threads,
            message: e.to_string(),
        })?;
    let settings = SolverSettings::default();
    let vels = &job.grid.vels.values;
    let range = job.shard.rows(job.grid.heights.len());
    // Rows in chunks of a few per thread: memory stays flat in the number
    // of heights, and the order of the output is the grid's.
    let chunk = 2 * job.threads.max(1);
    let mut solved = 0;
    while progress.next_row < range.end {
        if stop_after_rows.is_some_and(|n| solved >= n) {
            return Ok(false);
        }
        let first = progress.next_row;
        let last = (first + chunk).min(range.end);
        let heights = &job.grid.heights.values[first..last];
        let rows: Vec<Vec<Cell>> = pool.install(|| {
            heights
                .par_iter()
                .map(|&h| solve_row(job.params, h, vels, &settings))
                .collect()
        });
        progress.push_rows(first, &rows)?;
        solved += rows.len();
        report((progress.next_row - range.start) * vels.len());
    }
    Ok(true)
}

impl Summary {
    fn new(job: &Job<'_>) -> Summary {
        Summary {
            cells: job.shard.rows(job.grid.heights.len()).len() * job.grid.vels.len(),
            failed: Vec::new(),
            flagged: Vec::new(),
        }
    }

    fn absorb(&mut self, r: &Record) {
        if let Some(f) = &r.failed {
            self.failed.push(f.clone());
        }
        if let Some(f) = &r.flagged {
            self.flagged.push(f.clone());
        }
    }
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
    /// The share of the grid this file holds (absent for the whole grid).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Failed cells and flagged ones.
    pub summary: &'a Summary,
}

impl<'a> Sidecar<'a> {
    /// The sidecar of the table `job` made.
    pub fn new(job: &Job<'a>, summary: &'a Summary) -> Sidecar<'a> {
        let (params, grid) = (job.params, job.grid);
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
            shard: (job.shard != Shard::WHOLE).then_some(job.shard),
            summary,
        }
    }
}

/// The sidecar's path beside `csv`: `gains.csv` → `gains.json`.
pub fn sidecar_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}

/// Joins the shares of a table made with `--shard I/N` into `out`, after
/// checking that they come from the same version, parameters, tolerances and
/// grid, that they are exactly the shares 1 to N, and that each holds all
/// its rows. The result (CSV and sidecar) is byte-identical to the table
/// made in one run.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<(), TableWriteError> {
    let bad = |why: String| TableWriteError::Merge { why };
    let mut shares = Vec::new();
    for csv in parts {
        let side = sidecar_path(csv);
        let text = std::fs::read_to_string(&side)
            .map_err(|e| bad(format!("cannot read the sidecar {}: {e}", side.display())))?;
        let meta: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            bad(format!(
                "{} is not a slipsearch sidecar: {e}",
                side.display()
            ))
        })?;
        // A single table without a shard is the share 1/1 (a cluster array
        // of one).
        let shard: Shard = match meta.get("shard") {
            None if parts.len() == 1 => Shard::WHOLE,
            v => v
                .and_then(|v| serde_json::from_value(v.clone()).ok())
                .filter(|s: &Shard| s.index >= 1 && s.index <= s.count)
                .ok_or_else(|| {
                    bad(format!(
                        "{} is not a share: it was not made with --shard I/N",
                        csv.display()
                    ))
                })?,
        };
        let body = std::fs::read_to_string(csv)
            .map_err(|e| bad(format!("cannot read {}: {e}", csv.display())))?;
        shares.push((csv.clone(), meta, shard, body));
    }
    let count = shares.len();
    shares.sort_by_key(|s| s.2.index);
    let first = shares[0].1.clone();
    for (path, meta, shard, _) in &shares {
        for key in [
            "generator",
            "version",
            "params_toml",
            "tolerances",
            "grid",
            "columns",
        ] {
            if meta[key] != first[key] {
                return Err(bad(format!(
                    "{} differs from {} in its {key}: shares must come from one table command",
                    path.display(),
                    shares[0].0.display()
                )));
            }
        }
        if shard.count != count {
            return Err(bad(format!(
                "{} is share {}/{}, but {count} shares were given",
                path.display(),
                shard.index,
                shard.count
            )));
        }
    }
    for (k, (path, _, shard, _)) in shares.iter().enumerate() {
        if shard.index != k + 1 {
            return Err(bad(format!(
                "share {} is missing or given twice (see {})",
                k + 1,
                path.display()
            )));
        }
    }
    let grid: Grid = serde_json::from_value(first["grid"].clone())
        .map_err(|e| bad(format!("unreadable grid in the sidecar: {e}")))?;
    let (nh, nv) = (grid.heights.len(), grid.vels.len());
    let head = header();
    let mut csv = AtomicFile::create(out)?;
    csv.line(&head)?;
    let (mut failed, mut flagged) = (Vec::new(), Vec::new());
    for (path, meta, shard, body) in &shares {
        let mut lines = body.lines();
        if lines.next() != Some(head.as_str()) {
            return Err(bad(format!("{} has another header", path.display())));
        }
        let rows: Vec<&str> = lines.collect();
        let range = shard.rows(nh);
        if rows.len() != range.len() * nv {
            return Err(bad(format!(
                "{} holds {} rows, share {}/{} of this grid has {}",
                path.display(),
                rows.len(),
                shard.index,
                shard.count,
                range.len() * nv
            )));
        }
        for (k, row) in rows.iter().enumerate() {
            let h: Option<f64> = row.split(',').next().and_then(|f| f.parse().ok());
            if h != Some(grid.heights.values[range.start + k / nv]) {
                return Err(bad(format!(
                    "{} line {}: height {:?} is not this share's",
                    path.display(),
                    k + 2,
                    row.split(',').next().unwrap_or("")
                )));
            }
            csv.line(row)?;
        }
        for (list, key) in [(&mut failed, "failed"), (&mut flagged, "flagged")] {
            let a = meta
                .get("summary")
                .and_then(|m| m.get(key))
                .and_then(|a| a.as_array())
                .ok_or_else(|| {
                    bad(format!(
                        "the sidecar of {} has no summary.{key} list",
                        path.display()
                    ))
                })?;
            list.extend(a.iter().cloned());
        }
    }
    let mut meta = first.clone();
    let Some(m) = meta.as_object_mut() else {
        return Err(bad("the sidecar is not a JSON object".into()));
    };
    m.shift_remove("shard");
    m.insert(
        "summary".into(),
        serde_json::json!({ "cells": nh * nv, "failed": failed, "flagged": flagged }),
    );
    let text = serde_json::to_string_pretty(&meta).map_err(|e| bad(e.to_string()))?;
    let mut json = AtomicFile::create(&sidecar_path(out))?;
    json.line(&text)?;
    csv.commit()?;
    Ok(json.commit()?)
}

/// Solves a table in memory (rows in parallel on the global rayon pool, the
/// result independent of the thread count), for runs that need gains
/// without a file: the same cells `slipsearch table` writes, read back
/// through the same validation as a file.
pub fn solve_in_memory(
    params: &Params,
    heights: &[f64],
    vels: &[f64],
    settings: &SolverSettings,
) -> Result<crate::table::load::GainTable, crate::table::load::TableError> {
    use rayon::prelude::*;
    let rows: Vec<Vec<Cell>> = heights
        .par_iter()
        .map(|&h| solve_row(params, h, vels, settings))
        .collect();
    let mut text = header();
    text.push('\n');
    for cell in rows.iter().flatten() {
        text.push_str(&cell.csv());
        text.push('\n');
    }
    crate::table::load::GainTable::from_csv_reader(text.as_bytes())
}
