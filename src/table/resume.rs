//! Resuming an interrupted table run ([`Progress::resume`]): the journal's
//! manifest must be the job's, and every row kept from the partial CSV is
//! checked against its grid cell, the loader's rules
//! ([`check`](crate::table::check)) and the journal's records; from the
//! first row that fails, the rows are solved again. With nothing valid to
//! resume the run starts anew ([`Resumed::Anew`]).

use std::path::Path;

use super::batch::{
    empty_summary, journal_path, lock_outputs, manifest, not_a_directory, Files, Job, Manifest,
    Progress, Record, TableWriteError,
};
use crate::io::atomic::{partial_path, AtomicFile};
use crate::io::input::{self, InputKind};
use crate::solve::plant::PlantMap;
use crate::table::cell::warning_kind;
use crate::table::check::{check_line, RowCell};
use crate::table::columns::header;
use crate::table::sidecar::Fingerprinter;

/// What [`Progress::resume`] found of the interrupted run.
#[derive(Clone, Debug, PartialEq)]
pub enum Resumed {
    /// Nothing valid to resume: the run started anew, for this reason.
    Anew {
        /// Why, as a clause (`there is no journal …`).
        why: String,
    },
    /// The first `kept` of the share's `rows` height rows were kept.
    Kept {
        /// Height rows kept.
        kept: usize,
        /// Height rows of the share.
        rows: usize,
        /// Why the row after the kept ones was not kept, when it was
        /// there but not valid (a torn or missing last row is not named).
        dropped: Option<String>,
    },
}

/// The sentence `table --resume` says of it.
impl std::fmt::Display for Resumed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Resumed::Anew { why } => write!(f, "nothing to resume: {why}; starting anew"),
            Resumed::Kept {
                kept,
                rows,
                dropped,
            } => {
                write!(f, "resuming: {kept} of {rows} height rows kept")?;
                if let Some(why) = dropped {
                    write!(
                        f,
                        "; the next was not this run's ({why}), so it and the rows after it are \
                         solved again"
                    )?;
                }
                Ok(())
            }
        }
    }
}

impl Progress {
    /// Picks up an interrupted run of `job` writing `out`: checks that the
    /// journal's manifest matches the job, keeps the partial CSV's complete
    /// height rows that pass the row checks and agree with their journal
    /// records, and drops the rest (solved again). A run of another job or
    /// plant is refused; with nothing valid to resume, the run starts anew
    /// ([`Progress::resumed`] says which). Refused, with nothing touched,
    /// when another run holds the outputs' lock.
    pub fn resume(job: &Job<'_>, out: &Path) -> Result<Progress, TableWriteError> {
        PlantMap::new(job.plant, job.params)?;
        not_a_directory(out)?;
        let lock = lock_outputs(out)?;
        let journal_path = journal_path(out);
        let partial = partial_path(out);
        let anew =
            |lock, why: String| Progress::start_locked(job, out, lock, Some(Resumed::Anew { why }));
        let journal = match input::read(&journal_path, InputKind::Journal) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return anew(
                    lock,
                    format!(
                        "there is no interrupted run (no journal `{}`)",
                        journal_path.display()
                    ),
                )
            }
            Err(e) => {
                return Err(TableWriteError::Resume {
                    path: out.to_owned(),
                    why: format!(
                        "its journal `{}` cannot be read: {e}",
                        journal_path.display()
                    ),
                })
            }
        };
        let journal = String::from_utf8_lossy(&journal);
        let mut lines = journal.lines();
        let Some(found) = lines
            .next()
            .and_then(|l| serde_json::from_str::<Manifest>(l).ok())
        else {
            return anew(
                lock,
                format!(
                    "the journal `{}` does not say what the run was of",
                    journal_path.display()
                ),
            );
        };
        let expected = manifest(job);
        if found.plant != expected.plant {
            return Err(TableWriteError::OtherPlant {
                path: out.to_owned(),
                found: found.plant,
                expected: expected.plant,
            });
        }
        let differs: Vec<&'static str> = [
            ("parameters", !job.params.matches_toml(&found.params_toml)),
            ("grid", found.grid != expected.grid),
            ("shard", found.shard != expected.shard),
            ("version", found.version != expected.version),
            ("Jacobian method", found.jacobian != expected.jacobian),
        ]
        .into_iter()
        .filter_map(|(what, differs)| differs.then_some(what))
        .collect();
        if !differs.is_empty() {
            return Err(TableWriteError::OtherRun {
                path: out.to_owned(),
                differs,
            });
        }
        let text = match input::read(&partial, InputKind::GainTable) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return anew(
                    lock,
                    format!("its partial table `{}` is missing", partial.display()),
                )
            }
            Err(e) => {
                return Err(TableWriteError::Resume {
                    path: out.to_owned(),
                    why: format!(
                        "its partial table `{}` cannot be read: {e}",
                        partial.display()
                    ),
                })
            }
        };
        let head = format!("{}\n", header());
        if !text.starts_with(head.as_bytes()) {
            let why = if text.is_empty() {
                format!("its partial table `{}` is empty", partial.display())
            } else {
                format!(
                    "its partial table `{}` has no complete header (or another one)",
                    partial.display()
                )
            };
            return anew(lock, why);
        }
        // The journal's records, up to a torn last line.
        let mut all = Vec::new();
        for line in lines {
            let Ok(r) = serde_json::from_str::<Record>(line) else {
                break;
            };
            all.push(r);
        }
        // Rows the journal has finished (its markers, in order from the
        // shard's first row): a row counts as done only if both the CSV and
        // the journal have it.
        let range = job.shard.rows(job.grid.heights.len());
        let mut journal_done = 0;
        for r in &all {
            if r.failed.is_none() && r.flagged.is_none() && r.row == range.start + journal_done {
                journal_done += 1;
            }
        }
        let vels = &job.grid.vels.values;
        let nv = vels.len();
        // Whole height rows, each checked cell by cell, then against its
        // journal records.
        let mut keep = head.len();
        let mut rows_done = 0;
        let mut dropped = None;
        'rows: while rows_done < journal_done.min(range.len()) {
            let row = range.start + rows_done;
            let h_d = job.grid.heights.values[row];
            let mut at = keep;
            let mut cells = Vec::with_capacity(nv);
            for (j, &v_d) in vels.iter().enumerate() {
                let Some(n) = text[at..].iter().position(|&b| b == b'\n') else {
                    break 'rows; // torn or missing: solved again, as after any kill
                };
                let line = (2 + rows_done * nv + j) as u64;
                match check_line(&text[at..at + n], line, h_d, v_d) {
                    Ok(cell) => cells.push(cell),
                    Err(e) => {
                        dropped = Some(format!("{}: {e}", partial.display()));
                        break 'rows;
                    }
                }
                at += n + 1;
            }
            if let Err(why) = agrees(&all, row, h_d, vels, &cells) {
                dropped = Some(format!(
                    "{}: line {}: {why}",
                    partial.display(),
                    2 + rows_done * nv
                ));
                break;
            }
            keep = at;
            rows_done += 1;
        }
        let next_row = range.start + rows_done;
        let mut summary = empty_summary(job);
        let records: Vec<Record> = all.into_iter().filter(|r| r.row < next_row).collect();
        for r in &records {
            r.add_to(&mut summary);
        }
        let csv = AtomicFile::reopen(out, keep as u64)?;
        let mut fingerprint = Fingerprinter::new();
        fingerprint.bytes(&text[..keep]);
        let files = Files {
            csv,
            fingerprint,
            lock,
            resumed: Some(Resumed::Kept {
                kept: rows_done,
                rows: range.len(),
                dropped,
            }),
        };
        Progress::open(files, out, next_row, summary, &found, &records)
    }
}

/// Whether the journal's records of `row` (of height `h_d`) name exactly
/// the failed and the flagged cells of the checked `cells`, with the same
/// warnings; why not, if not.
fn agrees(
    records: &[Record],
    row: usize,
    h_d: f64,
    vels: &[f64],
    cells: &[RowCell],
) -> Result<(), String> {
    let mut failed: Vec<f64> = Vec::new();
    let mut flagged: Vec<(f64, &str)> = Vec::new();
    for r in records.iter().filter(|r| r.row == row) {
        if let Some(f) = &r.failed {
            if f.h_d != h_d {
                return Err(format!(
                    "the journal records a failed cell at h_d = {:?}",
                    f.h_d
                ));
            }
            failed.push(f.v_d);
        }
        if let Some(f) = &r.flagged {
            if f.h_d != h_d {
                return Err(format!(
                    "the journal records a flagged cell at h_d = {:?}",
                    f.h_d
                ));
            }
            flagged.push((f.v_d, warning_kind(&f.warning)));
        }
    }
    for (&v_d, cell) in vels.iter().zip(cells) {
        let journal_failed = failed.iter().filter(|&&v| v == v_d).count();
        let journal_flag: Vec<&str> = flagged
            .iter()
            .filter(|(v, _)| *v == v_d)
            .map(|(_, w)| *w)
            .collect();
        let csv_flag: Vec<&str> = cell.warning.as_deref().into_iter().collect();
        if journal_failed != usize::from(!cell.converged) || journal_flag != csv_flag {
            return Err(format!(
                "the cell (h_d = {h_d:?}, v_d = {v_d:?}) is {} in the partial table but {} in \
                 the journal",
                state(!cell.converged, &csv_flag),
                state(journal_failed > 0, &journal_flag)
            ));
        }
    }
    if failed.len() + flagged.len()
        > cells
            .iter()
            .filter(|c| !c.converged || c.warning.is_some())
            .count()
    {
        return Err("the journal records cells the partial table does not have".into());
    }
    Ok(())
}

/// `failed`, `flagged (kind)` or `converged`, for [`agrees`]'s message.
fn state(failed: bool, warnings: &[&str]) -> String {
    match (failed, warnings) {
        (true, _) => "failed".into(),
        (false, []) => "converged".into(),
        (false, w) => format!("flagged ({})", w.join(", ")),
    }
}
