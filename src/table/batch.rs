//! A table run: the rows of a grid (or of one share of it) solved in
//! parallel and streamed to CSV in grid order, so that the output does not
//! depend on the thread count, with a journal that lets an interrupted run
//! be resumed. A cell that fails is a row with `converged = false` and
//! empty numbers, its reason recorded in the JSON sidecar; the batch goes
//! on.
//!
//! Files are written under `<out>.partial` and renamed into place once
//! complete, so no half-written table ever appears under the final name.
//! The journal `<out>.journal` holds what the sidecar needs of the rows
//! written so far, after a manifest of what the run is of (version, plant,
//! parameters, grid, share): a run is resumed only by the same job.
//!
//! A run holds an exclusive lock on its outputs ([`lock_path`],
//! `gains.csv` → `gains.lock`) from before it touches any file until it
//! ends, so a second run writing the same table (or its sidecar) is
//! refused ([`TableWriteError::Busy`]) and nothing of the first run's is
//! touched. The lock is the operating system's: it ends with its process,
//! and a lock file left by a killed run does not block.
//!
//! On resume every row kept from the partial CSV is checked against its
//! cell of the grid and the loader's rules ([`check`](crate::table::check))
//! and against the journal's records of its failed and flagged cells;
//! from the first row that fails, the rows are solved again. With nothing
//! valid to resume (no journal, no partial CSV, not even its header), the
//! run starts anew ([`Resumed::Anew`]).

// What a caller of a run needs beside `Job`: the share type and where the
// run's files go.
use crate::io::atomic::partial_path;
use crate::table::grid::Shard;
use crate::table::sidecar::sidecar_path;

use crate::io::atomic::{AtomicFile, WriteError, WriteStage};
use crate::io::lock::{LockError, OutputLock};
use crate::params::Params;
use crate::rigid::RigidParamError;
use crate::solve::orbit::SolverSettings;
use crate::solve::plant::{PlantKind, PlantMap};
use crate::solve::s2s::JacobianMethod;
use crate::table::cell::{solve_rows, Cell, CellData};
use crate::table::columns::{cell_line, header};
use crate::table::grid::Grid;
use crate::table::resume::Resumed;
use crate::table::sidecar::{FailedCell, Fingerprinter, Flagged, Sidecar, TableSummary};
use crate::ErrorClass;
use serde::Serialize;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why a table could not be written.
#[derive(Debug, thiserror::Error)]
pub enum TableWriteError {
    /// An output file cannot be created or written.
    #[error(transparent)]
    Io(#[from] WriteError),
    /// Shares that do not make one table.
    #[error("cannot merge: {why}")]
    Merge { why: String },
    /// A file given as a share was not made as one.
    #[error("cannot merge: {} is not a share", path.display())]
    NotAShare { path: PathBuf },
    /// An interrupted run cannot be resumed.
    #[error("cannot resume `{}`: {why}", path.display())]
    Resume { path: PathBuf, why: String },
    /// The interrupted run was of another job.
    #[error(
        "cannot resume `{}`: the interrupted run differs from this one in its {}; start anew",
        path.display(),
        differs.join(" and its ")
    )]
    OtherRun {
        path: PathBuf,
        /// What differs: `parameters`, `grid`, `shard`, `version` (at least
        /// one).
        differs: Vec<&'static str>,
    },
    /// The interrupted run was of another plant.
    #[error(
        "cannot resume `{}`: the interrupted run was of the {found} plant, this one is of the \
         {expected} plant; start anew",
        path.display()
    )]
    OtherPlant {
        path: PathBuf,
        found: PlantKind,
        expected: PlantKind,
    },
    /// The plant's map cannot be built on the parameters.
    #[error(transparent)]
    Plant(#[from] RigidParamError),
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Threads { threads: usize, message: String },
    /// Another run is writing the same outputs.
    #[error(
        "cannot write `{}`: another run{} is writing it, holding the lock `{}`{}; wait for that \
         run to end, or write to another file",
        out.display(),
        holder.map_or(String::new(), |pid| format!(" (process {pid})")),
        lock.display(),
        files_words(files)
    )]
    Busy {
        /// The table asked for.
        out: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The other run's process id, if its lock file names it.
        holder: Option<u32>,
        /// The other run's files that exist now.
        files: Vec<PathBuf>,
    },
}

/// ` (its files so far: `a`, `b`)`, or nothing for none.
fn files_words(files: &[PathBuf]) -> String {
    if files.is_empty() {
        return String::new();
    }
    let names: Vec<String> = files.iter().map(|f| format!("`{}`", f.display())).collect();
    format!(" (its files so far: {})", names.join(", "))
}

/// Files that cannot be written say it themselves ([`WriteStage`]): bad
/// input when the outputs cannot be created or reopened (at
/// [`Progress::start`] and [`Progress::resume`], before any work), a
/// failed run when a later write fails. Shares that do not make a table,
/// runs that cannot be resumed, outputs another run is writing and a
/// plant that cannot be built are input; a thread pool that cannot be
/// built is not.
impl ErrorClass for TableWriteError {
    fn is_input(&self) -> bool {
        match self {
            TableWriteError::Io(e) => e.is_input(),
            TableWriteError::Merge { .. }
            | TableWriteError::NotAShare { .. }
            | TableWriteError::Resume { .. }
            | TableWriteError::OtherRun { .. }
            | TableWriteError::OtherPlant { .. }
            | TableWriteError::Plant(_)
            | TableWriteError::Busy { .. } => true,
            TableWriteError::Threads { .. } => false,
        }
    }
}

/// [`TableWriteError::Io`] for `path` at `stage`.
fn io_error(path: &Path, stage: WriteStage, source: std::io::Error) -> TableWriteError {
    TableWriteError::Io(WriteError {
        path: path.to_owned(),
        stage,
        source,
    })
}

/// A table run: what to solve and how.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// The model.
    pub params: &'a Params,
    /// The plant whose map the cells are solved on.
    pub plant: PlantKind,
    /// The whole grid.
    pub grid: &'a Grid,
    /// The share of it this run solves.
    pub shard: Shard,
    /// Worker threads.
    pub threads: usize,
    /// How the cells' S2S gains are computed.
    pub jacobian: JacobianMethod,
}

/// One journal record: what a failed or flagged cell of row `row` needs
/// in the sidecar, kept beside the partial CSV so an interrupted run can
/// be resumed.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub(super) struct Record {
    pub(super) row: usize,
    pub(super) failed: Option<FailedCell>,
    pub(super) flagged: Option<Flagged>,
}

/// The journal's first line: what the partial table is of.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub(super) struct Manifest {
    pub(super) version: String,
    /// Absent in the journals of versions before plants: the SLIP.
    #[serde(default)]
    pub(super) plant: PlantKind,
    pub(super) params_toml: String,
    pub(super) grid: serde_json::Value,
    pub(super) shard: Shard,
    /// Absent in the journals of versions before the exact Jacobian: FD.
    #[serde(default)]
    pub(super) jacobian: JacobianMethod,
}

/// The files of a run in progress: `<out>.partial` (the CSV so far) and
/// `<out>.journal` (the manifest, then one record per failed or flagged
/// cell), both flushed after every chunk of rows.
pub struct Progress {
    pub(super) csv: AtomicFile,
    /// The sidecar's partial file, created up front so that an unwritable
    /// place fails before any work.
    pub(super) sidecar: Option<AtomicFile>,
    pub(super) journal: BufWriter<File>,
    pub(super) journal_path: PathBuf,
    /// Height rows done (absolute indices `< next_row` within the shard).
    pub(super) next_row: usize,
    pub(super) summary: TableSummary,
    /// The fingerprint of the CSV written so far, for the sidecar.
    pub(super) fingerprint: Fingerprinter,
    /// What [`Progress::resume`] found.
    pub(super) resumed: Option<Resumed>,
    /// Held until the run ends (declared last: dropped after the files).
    pub(super) _lock: OutputLock,
}

impl Progress {
    /// Starts a run of `job` writing `out`: creates the partial CSV with its
    /// header and the journal with its manifest (after checking that the
    /// job's plant can be built, so that nothing is written if not).
    /// Refused, with nothing touched, when another run holds the outputs'
    /// lock.
    pub fn start(job: &Job<'_>, out: &Path) -> Result<Progress, TableWriteError> {
        PlantMap::new(job.plant, job.params)?;
        not_a_directory(out)?;
        let lock = lock_outputs(out)?;
        Progress::start_locked(job, out, lock, None)
    }

    /// [`Progress::start`] once the lock is held.
    pub(super) fn start_locked(
        job: &Job<'_>,
        out: &Path,
        lock: OutputLock,
        resumed: Option<Resumed>,
    ) -> Result<Progress, TableWriteError> {
        let mut csv = AtomicFile::create(out)?;
        let head = header();
        // The header is part of creating the table.
        csv.line(&head).map_err(|e| WriteError {
            stage: WriteStage::Create,
            ..e
        })?;
        let mut fingerprint = Fingerprinter::new();
        fingerprint.line(&head);
        let first = job.shard.rows(job.grid.heights.len()).start;
        let files = Files {
            csv,
            fingerprint,
            lock,
            resumed,
        };
        Progress::open(files, out, first, empty_summary(job), &manifest(job), &[])
    }

    /// What the resume found, for a run made by [`Progress::resume`].
    pub fn resumed(&self) -> Option<&Resumed> {
        self.resumed.as_ref()
    }

    /// A run at `next_row` with a fresh journal of `manifest` and `records`
    /// (written beside and renamed over the old one, so a crash meanwhile
    /// leaves the old one whole) and the sidecar's partial file.
    pub(super) fn open(
        files: Files,
        out: &Path,
        next_row: usize,
        summary: TableSummary,
        manifest: &Manifest,
        records: &[Record],
    ) -> Result<Progress, TableWriteError> {
        let sidecar = AtomicFile::create(&sidecar_path(out))?;
        let journal_path = journal_path(out);
        // Writing the fresh journal is part of opening the run's files.
        let io = |path: &Path, source| io_error(path, WriteStage::Create, source);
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
        let Files {
            csv,
            fingerprint,
            lock,
            resumed,
        } = files;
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
            fingerprint,
            resumed,
            _lock: lock,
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
        let text = serde_json::to_string(value).map_err(|e| {
            io_error(
                &self.journal_path,
                WriteStage::Write,
                std::io::Error::other(e),
            )
        })?;
        self.journal
            .write_all(text.as_bytes())
            .and_then(|()| self.journal.write_all(b"\n"))
            .map_err(|source| io_error(&self.journal_path, WriteStage::Write, source))
    }

    fn flush(&mut self) -> Result<(), TableWriteError> {
        self.csv.flush()?;
        self.journal
            .flush()
            .map_err(|source| io_error(&self.journal_path, WriteStage::Write, source))
    }

    /// Journals the solved row `row`: a record per failed or flagged cell,
    /// then the row's marker (a record with neither).
    fn journal_row(&mut self, row: usize, cells: &[Cell]) -> Result<(), TableWriteError> {
        for cell in cells {
            let record = match &cell.result {
                Err(reason) => Record {
                    row,
                    failed: Some(FailedCell {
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
            record.add_to(&mut self.summary);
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
        self.journal
            .flush()
            .map_err(|source| io_error(&self.journal_path, WriteStage::Write, source))?;
        for cell in rows.iter().flatten() {
            let line = cell_line(cell);
            self.csv.line(&line)?;
            self.fingerprint.line(&line);
        }
        self.csv.flush()?;
        self.next_row = first + rows.len();
        Ok(())
    }

    /// Writes the sidecar (with the fingerprint of the CSV) and renames it,
    /// then the table, into place, and removes the journal: killed between
    /// the renames, the pair is a new sidecar beside an old CSV, which the
    /// readers refuse ([`read_table_sidecar`](crate::table::sidecar::read_table_sidecar)).
    /// Should writing fail, the partial files stay for [`Progress::resume`].
    pub fn finish(mut self, job: &Job<'_>, _out: &Path) -> Result<TableSummary, TableWriteError> {
        let text = serde_json::to_string_pretty(&Sidecar::new(
            job.params,
            job.plant,
            job.jacobian,
            job.grid,
            job.shard,
            &self.summary,
            self.fingerprint.finish(),
        ))
        .map_err(|e| {
            io_error(
                &self.journal_path,
                WriteStage::Write,
                std::io::Error::other(e),
            )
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

pub(super) fn manifest(job: &Job<'_>) -> Manifest {
    Manifest {
        version: env!("CARGO_PKG_VERSION").into(),
        plant: job.plant,
        params_toml: job.params.to_toml(),
        grid: serde_json::to_value(job.grid).unwrap_or(serde_json::Value::Null),
        shard: job.shard,
        jacobian: job.jacobian,
    }
}

/// Refuses an output path (or its sidecar's) that is a directory.
pub(super) fn not_a_directory(out: &Path) -> Result<(), TableWriteError> {
    for p in [out.to_owned(), sidecar_path(out)] {
        if p.is_dir() {
            return Err(io_error(
                &p,
                WriteStage::Create,
                std::io::Error::other("it is a directory"),
            ));
        }
    }
    Ok(())
}

/// What [`Progress::open`] takes over: the CSV, its fingerprint so far,
/// the lock and what a resume found.
pub(super) struct Files {
    pub(super) csv: AtomicFile,
    pub(super) fingerprint: Fingerprinter,
    pub(super) lock: OutputLock,
    pub(super) resumed: Option<Resumed>,
}

/// The lock a run writing the table `out` holds: `out` with the extension
/// `.lock` (`gains.csv` → `gains.lock`), which every table sharing its
/// sidecar shares; `<out>.lock` when `out` itself ends in `.lock`.
pub fn lock_path(out: &Path) -> PathBuf {
    let p = out.with_extension("lock");
    if p == out {
        let mut p = out.as_os_str().to_owned();
        p.push(".lock");
        PathBuf::from(p)
    } else {
        p
    }
}

/// Takes the lock of the outputs of the table `out` ([`lock_path`]);
/// refused, naming the other run's files, when another run holds it.
pub(crate) fn lock_outputs(out: &Path) -> Result<OutputLock, TableWriteError> {
    let lock = lock_path(out);
    OutputLock::acquire(&lock, out).map_err(|e| match e {
        LockError::Held {
            lock,
            holder,
            writes,
        } => {
            // The other run's files: of the table it names, else of ours.
            let theirs = writes.unwrap_or_else(|| out.to_owned());
            TableWriteError::Busy {
                out: out.to_owned(),
                lock,
                holder,
                files: [
                    partial_path(&theirs),
                    journal_path(&theirs),
                    partial_path(&sidecar_path(&theirs)),
                ]
                .into_iter()
                .filter(|f| f.exists())
                .collect(),
            }
        }
        // The place of the outputs cannot be written: said of the table,
        // naming the lock file.
        LockError::Io { lock, source } => io_error(
            out,
            WriteStage::Create,
            std::io::Error::new(
                source.kind(),
                format!("cannot create its lock file `{}`: {source}", lock.display()),
            ),
        ),
    })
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
    let solver = Solver::new(job)?;
    let vels = &job.grid.vels.values;
    let range = job.shard.rows(job.grid.heights.len());
    let mut solved = 0;
    while progress.next_row < range.end {
        if stop_after_rows.is_some_and(|n| solved >= n) {
            return Ok(false);
        }
        let first = progress.next_row;
        let rows = solver.chunk(job, first, range.end)?;
        progress.push_rows(first, &rows)?;
        solved += rows.len();
        report((progress.next_row - range.start) * vels.len());
    }
    Ok(true)
}

/// Solves the rows of `job` in memory, with no file: the cells
/// [`run`] writes, row by row in grid order, whatever the thread count.
/// After each chunk of rows `keep_going(cells_done)` is asked whether to
/// go on; `Ok(None)` when it said no (the caller cancelled: an
/// interactive interrupt, say).
pub fn solve_cells(
    job: &Job<'_>,
    mut keep_going: impl FnMut(usize) -> bool,
) -> Result<Option<Vec<Vec<Cell>>>, TableWriteError> {
    let solver = Solver::new(job)?;
    let range = job.shard.rows(job.grid.heights.len());
    let mut rows = Vec::with_capacity(range.len());
    while range.start + rows.len() < range.end {
        let chunk = solver.chunk(job, range.start + rows.len(), range.end)?;
        rows.extend(chunk);
        if !keep_going(rows.len() * job.grid.vels.len()) {
            return Ok(None);
        }
    }
    Ok(Some(rows))
}

/// The thread pool and settings a run solves its chunks of rows with.
struct Solver {
    pool: rayon::ThreadPool,
    settings: SolverSettings,
    /// Rows per chunk: a few per thread, so that memory stays flat in the
    /// number of heights and the output keeps the grid's order.
    chunk: usize,
}

impl Solver {
    fn new(job: &Job<'_>) -> Result<Solver, TableWriteError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(job.threads)
            .build()
            .map_err(|e| TableWriteError::Threads {
                threads: job.threads,
                message: e.to_string(),
            })?;
        let settings = SolverSettings {
            jacobian: job.jacobian,
            ..SolverSettings::default()
        };
        Ok(Solver {
            pool,
            settings,
            chunk: 2 * job.threads.max(1),
        })
    }

    /// The rows from `first` (at most one chunk, none past `end`), each
    /// cell with a number that is not finite made a failed cell.
    fn chunk(
        &self,
        job: &Job<'_>,
        first: usize,
        end: usize,
    ) -> Result<Vec<Vec<Cell>>, TableWriteError> {
        let last = (first + self.chunk).min(end);
        let heights = &job.grid.heights.values[first..last];
        let vels = &job.grid.vels.values;
        let mut rows = self
            .pool
            .install(|| solve_rows(job.params, job.plant, heights, vels, &self.settings))?;
        rows.iter_mut().flatten().for_each(finite_or_failed);
        Ok(rows)
    }
}

/// A solved cell with a number that is not finite becomes a failed cell
/// naming it: the table holds only rows its loader takes.
fn finite_or_failed(cell: &mut Cell) {
    let Ok(data) = &cell.result else {
        return;
    };
    let names = crate::table::columns::COLUMNS[crate::table::columns::NUMERIC].iter();
    let bad = names
        .zip(crate::table::columns::numbers(data))
        .chain([(&"t_stance", data.t_stance)])
        .find(|(_, x)| !x.is_finite());
    if let Some((name, x)) = bad {
        cell.result = Err(format!(
            "the solve gave {name} = {x:?}, not a finite number"
        ));
    }
}

/// The summary of `job` before any row: its cells, none failed or flagged.
pub(super) fn empty_summary(job: &Job<'_>) -> TableSummary {
    TableSummary {
        cells: job.shard.rows(job.grid.heights.len()).len() * job.grid.vels.len(),
        failed: Vec::new(),
        flagged: Vec::new(),
    }
}

impl Record {
    /// Adds the record's failed or flagged cell to `summary`.
    pub(super) fn add_to(&self, summary: &mut TableSummary) {
        if let Some(f) = &self.failed {
            summary.failed.push(f.clone());
        }
        if let Some(f) = &self.flagged {
            summary.flagged.push(f.clone());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::orbit::SolverSettings;
    use crate::table::cell::solve_row;
    use crate::table::check::check_line;
    use crate::table::columns::cell_line;

    /// The cells solved in memory are those of one row solved alone, in
    /// grid order, on one thread as on three; a caller that says stop
    /// after the first chunk gets none.
    #[test]
    fn cells_in_memory_are_the_rows_whatever_the_threads() {
        use crate::table::grid::Axis;
        let p = Params::pogox();
        let grid = Grid::new(
            Axis::parse("heights", "1.0,1.1,1.2").unwrap(),
            Axis::parse("vels", "-0.2,0.3").unwrap(),
            false,
        )
        .unwrap();
        let job = |threads| Job {
            params: &p,
            plant: PlantKind::Slip,
            grid: &grid,
            shard: Shard::WHOLE,
            threads,
            jacobian: JacobianMethod::Fd,
        };
        let mut asked = Vec::new();
        let one = solve_cells(&job(1), |done| {
            asked.push(done);
            true
        })
        .unwrap()
        .unwrap();
        // Chunks of two rows on one thread: asked after 4 and 6 cells.
        assert_eq!(asked, [4, 6]);
        let three = solve_cells(&job(3), |_| true).unwrap().unwrap();
        assert_eq!(one, three);
        let settings = SolverSettings::default();
        for (row, &h) in one.iter().zip(&grid.heights.values) {
            let alone = solve_row(&p, PlantKind::Slip, h, &grid.vels.values, &settings).unwrap();
            assert_eq!(*row, alone);
        }
        assert!(solve_cells(&job(1), |_| false).unwrap().is_none());
    }

    /// A cell whose solve gave a number that is not finite is written as a
    /// failed cell, which the row check (and so the loader) takes.
    #[test]
    fn cells_with_numbers_not_finite_are_failed() {
        let settings = SolverSettings::default();
        let p = Params::pogox();
        let cells = solve_row(&p, PlantKind::Slip, 1.1, &[0.0, 0.5], &settings).unwrap();
        let mut good = cells[1].clone();
        finite_or_failed(&mut good);
        assert_eq!(good, cells[1]);
        for corrupt in [
            (|c: &mut CellData| c.s2s.k = f64::NAN) as fn(&mut CellData),
            |c| c.residual = f64::INFINITY,
            |c| c.t_stance = f64::NAN,
        ] {
            let mut cell = cells[1].clone();
            if let Ok(c) = &mut cell.result {
                corrupt(c);
            }
            let line = cell_line(&cell);
            assert!(check_line(line.as_bytes(), 3, 1.1, 0.5).is_err(), "{line}");
            finite_or_failed(&mut cell);
            let why = cell.result.as_ref().unwrap_err();
            assert!(why.contains("not a finite number"), "{why}");
            let line = cell_line(&cell);
            assert!(!check_line(line.as_bytes(), 3, 1.1, 0.5).unwrap().converged);
        }
    }
}
