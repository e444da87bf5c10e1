//! A basin written as CSV, the way a gain table is (`table::batch`): rows
//! streamed to `<out>.partial` in grid order, flushed after every chunk,
//! renamed into place when complete; `<out>.journal` holds the manifest of
//! what the run is of, so that `--resume` continues only the same job; the
//! outputs' lock (`<out>` with the extension `.lock`) refuses a second run
//! writing them. A basin's rows carry their own verdicts, so the journal is
//! the manifest alone: on resume every kept line is read back and checked
//! against its cell of the grid, and from the first `z0` row that is torn
//! or wrong the rows are run again.
//!
//! ```text
//! z0,vx0,recovered,hops,reason,apexes,z_last,vx_last,max_compression,t_end
//! ```
//!
//! `hops` is empty where it is undefined (a fall, a last apex out of
//! tolerance), `reason` where the cell recovered; `apexes` counts the listed
//! apexes (the start's included), `z_last`, `vx_last` are the last one's (m,
//! m/s), `max_compression` (m) and `t_end` (s) the run's.

use super::basin::{pool, solve_rows, BasinCell, BasinError, BasinGrid, BasinJob};
use super::criterion::{Reason, Recovery};
use crate::io::atomic::{partial_path, AtomicFile, WriteError, WriteStage};
use crate::io::csv::num;
use crate::io::input::{self, InputKind};
use crate::io::lock::OutputLock;
use crate::sim::ApexRecord;
use crate::solve::plant::PlantKind;
use crate::table::batch::{journal_path, lock_outputs};
use crate::table::{Resumed, TableWriteError};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The CSV's columns.
pub const COLUMNS: [&str; 10] = [
    "z0",
    "vx0",
    "recovered",
    "hops",
    "reason",
    "apexes",
    "z_last",
    "vx_last",
    "max_compression",
    "t_end",
];

/// The header line.
pub fn header() -> String {
    COLUMNS.join(",")
}

/// A cell's line.
pub fn cell_line(c: &BasinCell) -> String {
    let r = &c.recovery;
    [
        num(c.z0),
        num(c.vx0),
        r.recovered.to_string(),
        r.hops.map_or_else(String::new, |h| h.to_string()),
        r.reason.map_or_else(String::new, |r| r.name()),
        r.apexes.to_string(),
        num(r.last.z),
        num(r.last.vx),
        num(c.max_compression),
        num(c.t_end),
    ]
    .join(",")
}

/// Reads a line written by [`cell_line`] back; why not, if it is not one.
pub fn parse_line(line: &str) -> Result<BasinCell, String> {
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != COLUMNS.len() {
        return Err(format!(
            "{} fields, not the {} of the header",
            f.len(),
            COLUMNS.len()
        ));
    }
    let number = |i: usize| -> Result<f64, String> {
        f[i].parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{} `{}` is not a finite number", COLUMNS[i], f[i]))
    };
    let count = |i: usize| -> Result<usize, String> {
        f[i].parse::<usize>()
            .map_err(|_| format!("{} `{}` is not a count", COLUMNS[i], f[i]))
    };
    let recovered = match f[2] {
        "true" => true,
        "false" => false,
        other => return Err(format!("recovered `{other}` is not true or false")),
    };
    let hops = match f[3] {
        "" => None,
        _ => Some(count(3)?),
    };
    let reason = match f[4] {
        "" => None,
        name => Some(Reason::from_name(name).ok_or_else(|| format!("reason `{name}` is unknown"))?),
    };
    if recovered == reason.is_some() {
        return Err("a cell has a reason exactly when it did not recover".into());
    }
    let (z0, vx0) = (number(0)?, number(1)?);
    let t_end = number(9)?;
    Ok(BasinCell {
        z0,
        vx0,
        recovery: Recovery {
            recovered,
            hops,
            reason,
            apexes: count(5)?,
            last: ApexRecord {
                t: f64::NAN,
                x: f64::NAN,
                y: 0.0,
                z: number(6)?,
                vx: number(7)?,
                vy: 0.0,
            },
        },
        max_compression: number(8)?,
        t_end,
    })
}

/// The journal's line: what a basin run is of.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Manifest {
    /// The crate's version.
    pub version: String,
    /// The plant.
    pub plant: PlantKind,
    /// The parameters, as `slipsearch params` prints them.
    pub params_toml: String,
    /// Target `(h_d, v_x)`.
    pub target: [f64; 2],
    /// The grid.
    pub grid: BasinGrid,
    /// Where the gains come from (the table's checksum, or the map they
    /// were solved on).
    pub gains: String,
    /// Controller rate (Hz) and `u_max` (rad).
    pub controller: [f64; 2],
    /// Most hops a recovered cell may take.
    pub max_hops: usize,
}

impl Manifest {
    /// The manifest of `job` with gains described by `gains`.
    pub fn of(job: &BasinJob<'_>, gains: &str) -> Manifest {
        let c = &job.closed_loop;
        Manifest {
            version: env!("CARGO_PKG_VERSION").into(),
            plant: c.plant,
            params_toml: c.params.to_toml(),
            target: [job.target.h_d, job.target.v_x],
            grid: job.grid.clone(),
            gains: gains.into(),
            controller: [c.config.rate_hz, c.config.u_max],
            max_hops: job.limits.max_hops,
        }
    }

    /// What differs from `other` (the run's own), by name.
    fn differences(&self, ours: &Manifest, job: &BasinJob<'_>) -> Vec<&'static str> {
        [
            ("version", self.version != ours.version),
            ("plant", self.plant != ours.plant),
            (
                "parameters",
                !job.closed_loop.params.matches_toml(&self.params_toml),
            ),
            ("target", self.target != ours.target),
            ("grid", self.grid != ours.grid),
            ("gains", self.gains != ours.gains),
            ("controller", self.controller != ours.controller),
            ("hops", self.max_hops != ours.max_hops),
        ]
        .into_iter()
        .filter_map(|(what, differs)| differs.then_some(what))
        .collect()
    }
}

/// A basin run in progress: the partial CSV, the journal and the lock.
pub struct BasinProgress {
    csv: AtomicFile,
    journal: PathBuf,
    next_row: usize,
    resumed: Option<Resumed>,
    _lock: OutputLock,
}

fn io_error(path: &Path, stage: WriteStage, source: std::io::Error) -> TableWriteError {
    TableWriteError::Io(WriteError {
        path: path.to_owned(),
        stage,
        source,
    })
}

impl BasinProgress {
    /// Starts a run of `job` (gains described by `gains`) writing `out`.
    pub fn start(job: &BasinJob<'_>, gains: &str, out: &Path) -> Result<Self, TableWriteError> {
        let lock = lock_outputs(out)?;
        Self::start_locked(job, gains, out, lock, None)
    }

    fn start_locked(
        job: &BasinJob<'_>,
        gains: &str,
        out: &Path,
        lock: OutputLock,
        resumed: Option<Resumed>,
    ) -> Result<Self, TableWriteError> {
        if out.is_dir() {
            let why = std::io::Error::other("it is a directory");
            return Err(io_error(out, WriteStage::Create, why));
        }
        let mut csv = AtomicFile::create(out)?;
        csv.line(&header()).map_err(|e| WriteError {
            stage: WriteStage::Create,
            ..e
        })?;
        csv.flush()?;
        let journal = journal_path(out);
        let text = serde_json::to_string(&Manifest::of(job, gains))
            .map_err(|e| io_error(&journal, WriteStage::Create, std::io::Error::other(e)))?;
        std::fs::write(&journal, format!("{text}\n"))
            .map_err(|e| io_error(&journal, WriteStage::Create, e))?;
        Ok(BasinProgress {
            csv,
            journal,
            next_row: 0,
            resumed,
            _lock: lock,
        })
    }

    /// Picks up an interrupted run of the same job writing `out`, keeping
    /// its complete `z0` rows that read back as this grid's cells; a run of
    /// another job is refused, and with nothing to resume the run starts
    /// anew ([`BasinProgress::resumed`] says which).
    pub fn resume(job: &BasinJob<'_>, gains: &str, out: &Path) -> Result<Self, TableWriteError> {
        let lock = lock_outputs(out)?;
        let journal = journal_path(out);
        let partial = partial_path(out);
        let anew = |lock, why: String| {
            Self::start_locked(job, gains, out, lock, Some(Resumed::Anew { why }))
        };
        let cannot = |what: &str, path: &Path, e: std::io::Error| TableWriteError::Resume {
            path: out.to_owned(),
            why: format!("its {what} `{}` cannot be read: {e}", path.display()),
        };
        let text = match input::read_to_string(&journal, InputKind::Journal) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let why = format!(
                    "there is no interrupted run (no journal `{}`)",
                    journal.display()
                );
                return anew(lock, why);
            }
            Err(e) => return Err(cannot("journal", &journal, e)),
        };
        let Some(found) = text
            .lines()
            .next()
            .and_then(|l| serde_json::from_str::<Manifest>(l).ok())
        else {
            let why = format!(
                "the journal `{}` does not say what the run was of",
                journal.display()
            );
            return anew(lock, why);
        };
        let differs = found.differences(&Manifest::of(job, gains), job);
        if !differs.is_empty() {
            return Err(TableWriteError::OtherRun {
                path: out.to_owned(),
                differs,
            });
        }
        let bytes = match input::read(&partial, InputKind::Basin) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let why = format!("its partial basin `{}` is missing", partial.display());
                return anew(lock, why);
            }
            Err(e) => return Err(cannot("partial basin", &partial, e)),
        };
        let head = format!("{}\n", header());
        if !bytes.starts_with(head.as_bytes()) {
            let why = format!(
                "its partial basin `{}` has no complete header",
                partial.display()
            );
            return anew(lock, why);
        }
        let (kept, keep, dropped) = kept_rows(job.grid, &bytes, head.len(), &partial);
        let csv = AtomicFile::reopen(out, keep as u64)?;
        Ok(BasinProgress {
            csv,
            journal,
            next_row: kept,
            resumed: Some(Resumed::Kept {
                kept,
                rows: job.grid.z0.len(),
                dropped,
            }),
            _lock: lock,
        })
    }

    /// What the resume found, for a run made by [`BasinProgress::resume`].
    pub fn resumed(&self) -> Option<&Resumed> {
        self.resumed.as_ref()
    }

    /// `z0` rows done.
    pub fn next_row(&self) -> usize {
        self.next_row
    }

    /// Runs the rows from [`BasinProgress::next_row`] on in chunks (a few
    /// rows per thread), streaming each chunk to the partial CSV, calling
    /// `report(cells_done)` after each; with `stop_after_rows`, stops after
    /// that many rows as if interrupted. Whether the basin is complete.
    pub fn run(
        &mut self,
        job: &BasinJob<'_>,
        stop_after_rows: Option<usize>,
        mut report: impl FnMut(usize),
    ) -> Result<bool, BasinError> {
        let pool = pool(job.threads)?;
        let nz = job.grid.z0.len();
        let chunk = 2 * job.threads.max(1);
        let mut done = 0;
        while self.next_row < nz {
            if stop_after_rows.is_some_and(|n| done >= n) {
                return Ok(false);
            }
            let first = self.next_row;
            let last = (first + chunk).min(nz);
            let last = stop_after_rows.map_or(last, |n| last.min(first + n - done));
            let rows = solve_rows(job, first..last, &pool)?;
            for cell in rows.iter().flatten() {
                self.csv
                    .line(&cell_line(cell))
                    .map_err(TableWriteError::from)?;
            }
            self.csv.flush().map_err(TableWriteError::from)?;
            done += rows.len();
            self.next_row = last;
            report(self.next_row * job.grid.vx0.len());
        }
        Ok(true)
    }

    /// Stops here, leaving the partial files for [`BasinProgress::resume`].
    pub fn interrupt(self) -> Result<(), TableWriteError> {
        Ok(self.csv.keep_partial()?)
    }

    /// Renames the CSV into place and removes the journal.
    pub fn finish(self) -> Result<(), TableWriteError> {
        self.csv.commit()?;
        let _ = std::fs::remove_file(&self.journal);
        Ok(())
    }
}

/// The complete `z0` rows at the start of the partial CSV `bytes` (after
/// the header's `head` bytes) whose lines read back as the grid's cells:
/// how many, the bytes they end at, and why the next row was dropped when
/// it was there but wrong (a torn last row is not named).
fn kept_rows(
    grid: &BasinGrid,
    bytes: &[u8],
    head: usize,
    partial: &Path,
) -> (usize, usize, Option<String>) {
    let mut keep = head;
    let mut line_no = 1;
    for (i, &z0) in grid.z0.values.iter().enumerate() {
        let mut at = keep;
        for &vx0 in &grid.vx0.values {
            line_no += 1;
            let Some(n) = bytes[at..].iter().position(|&b| b == b'\n') else {
                return (i, keep, None);
            };
            let text = String::from_utf8_lossy(&bytes[at..at + n]);
            let checked = parse_line(&text).and_then(|c| {
                if c.z0 == z0 && c.vx0 == vx0 {
                    Ok(())
                } else {
                    Err(format!(
                        "cell ({:?}, {:?}) where the grid has ({z0:?}, {vx0:?})",
                        c.z0, c.vx0
                    ))
                }
            });
            if let Err(why) = checked {
                let why = format!("{}: line {line_no}: {why}", partial.display());
                return (i, keep, Some(why));
            }
            at += n + 1;
        }
        keep = at;
    }
    (grid.z0.len(), keep, None)
}
