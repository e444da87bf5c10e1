//! Joining the shares of a table solved in pieces ([`Shard`]) into the
//! one table (CSV and sidecar) a single run would have written.
//!
//! Every row of every share is checked against its cell of the grid and
//! the loader's rules ([`check`](crate::table::check)) and every share's
//! sidecar against its CSV ([`check_pair`]) before anything is
//! copied; a share that fails is refused, naming its file and line. The
//! merge holds the lock of its output ([`lock_path`]) and of each share
//! while it runs, so it neither writes a table another run is writing nor
//! reads a share being written.

use crate::io::atomic::AtomicFile;
use crate::io::lock::{LockError, OutputLock};
use crate::solve::plant::PlantKind;
use crate::table::batch::{lock_outputs, lock_path, TableWriteError};
use crate::table::check::check_line;
use crate::table::columns::header;
use crate::table::grid::{Grid, Shard};
use crate::table::sidecar::{check_pair, read_sidecar, sidecar_path, Fingerprinter};
use std::path::{Path, PathBuf};

/// Joins the shares of a table, each solved as one [`Shard`], into `out`, after
/// checking that they come from the same version, plant, parameters,
/// tolerances and grid, that they are exactly the shares 1 to N, and that each holds all
/// its rows. The result (CSV and sidecar) is byte-identical to the table
/// made in one run.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<(), TableWriteError> {
    let bad = |why: String| TableWriteError::Merge { why };
    let _lock = lock_outputs(out)?;
    let mut share_locks = Vec::new();
    for csv in parts {
        let lock = lock_path(csv);
        if lock == lock_path(out) || share_locks.iter().any(|l: &OutputLock| l.path() == lock) {
            continue;
        }
        match OutputLock::acquire(&lock, csv) {
            Ok(l) => share_locks.push(l),
            Err(LockError::Held { lock, holder, .. }) => {
                return Err(bad(format!(
                    "{} is being written by another run{} (it holds the lock `{}`): merge it \
                     once that run has ended",
                    csv.display(),
                    holder.map_or(String::new(), |pid| format!(" (process {pid})")),
                    lock.display()
                )))
            }
            // A place that cannot be written has no writer to wait for.
            Err(LockError::Io { .. }) => {}
        }
    }
    let mut shares = Vec::new();
    for csv in parts {
        let meta: serde_json::Value = read_sidecar(csv).map_err(|e| bad(e.to_string()))?;
        // A single table without a shard is the share 1/1 (a cluster array
        // of one).
        let shard: Shard = match meta.get("shard") {
            None if parts.len() == 1 => Shard::WHOLE,
            v => v
                .and_then(|v| serde_json::from_value(v.clone()).ok())
                .filter(|s: &Shard| s.index >= 1 && s.index <= s.count)
                .ok_or_else(|| TableWriteError::NotAShare { path: csv.clone() })?,
        };
        let body = crate::io::input::read_to_string(csv, crate::io::input::InputKind::GainTable)
            .map_err(|e| bad(format!("cannot read {}: {e}", csv.display())))?;
        shares.push((csv.clone(), meta, shard, body));
    }
    let count = shares.len();
    shares.sort_by_key(|s| s.2.index);
    let first = shares[0].1.clone();
    // A sidecar without a plant (written before plants) is the SLIP's.
    let plant = |path: &Path, meta: &serde_json::Value| match meta.get("plant") {
        None => Ok(PlantKind::Slip),
        Some(v) => serde_json::from_value::<PlantKind>(v.clone()).map_err(|_| {
            bad(format!(
                "the sidecar of {} names the plant {v}, neither \"slip\" nor \"rigid\"",
                path.display()
            ))
        }),
    };
    let first_plant = plant(&shares[0].0, &first)?;
    for (path, meta, shard, _) in &shares {
        let this = plant(path, meta)?;
        if this != first_plant {
            return Err(bad(format!(
                "{} is a table of the {this} plant, {} of the {first_plant} plant: shares must \
                 come from one table command",
                path.display(),
                shares[0].0.display()
            )));
        }
        // A sidecar without a method (written before the exact Jacobian)
        // is of FD gains.
        let method = |m: &serde_json::Value| m.get("jacobian").cloned().unwrap_or("fd".into());
        if method(meta) != method(&first) {
            return Err(bad(format!(
                "{} has gains by the {} Jacobian, {} by the {}: shares must come from one table \
                 command",
                path.display(),
                method(meta),
                shares[0].0.display(),
                method(&first)
            )));
        }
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
    // Every share checked whole before the output is created: its rows,
    // then whether its sidecar is of this CSV.
    for (path, meta, shard, body) in &shares {
        let mut lines = body.split_inclusive('\n');
        if lines.next().map(|l| l.trim_end_matches('\n')) != Some(head.as_str()) {
            return Err(bad(format!("{} has another header", path.display())));
        }
        let rows: Vec<&str> = lines.collect();
        let range = shard.rows(nh);
        let expected = range.len() * nv;
        let which = format!("share {}/{}", shard.index, shard.count);
        for k in 0..rows.len().max(expected) {
            let line = (k + 2) as u64;
            if k >= expected {
                return Err(bad(format!(
                    "{} line {line}: a row after the last cell of {which}, which has {expected} \
                     rows",
                    path.display()
                )));
            }
            let (h_d, v_d) = (
                grid.heights.values[range.start + k / nv],
                grid.vels.values[k % nv],
            );
            let Some(row) = rows.get(k) else {
                return Err(bad(format!(
                    "{} ends after line {}: the cell (h_d = {h_d:?}, v_d = {v_d:?}) of {which} \
                     is missing",
                    path.display(),
                    line - 1
                )));
            };
            let Some(text) = row.strip_suffix('\n') else {
                return Err(bad(format!(
                    "{} line {line}: the last row has no line end: the file is cut short",
                    path.display()
                )));
            };
            check_line(text.as_bytes(), line, h_d, v_d).map_err(|e| {
                bad(format!(
                    "{}: {e}; it is not the row the table command wrote, solve {which} again",
                    path.display()
                ))
            })?;
        }
        check_pair(path, meta).map_err(|e| bad(e.to_string()))?;
    }
    let mut csv = AtomicFile::create(out)?;
    let mut fingerprint = Fingerprinter::new();
    csv.line(&head)?;
    fingerprint.line(&head);
    let (mut failed, mut flagged) = (Vec::new(), Vec::new());
    for (path, meta, _, body) in &shares {
        for row in body.lines().skip(1) {
            csv.line(row)?;
            fingerprint.line(row);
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
    let fingerprint = serde_json::to_value(fingerprint.finish()).map_err(|e| bad(e.to_string()))?;
    m.insert("csv".into(), fingerprint);
    let text = serde_json::to_string_pretty(&meta).map_err(|e| bad(e.to_string()))?;
    let mut json = AtomicFile::create(&sidecar_path(out))?;
    json.line(&text)?;
    // The sidecar first, the table last (as a table run renames them).
    json.commit()?;
    Ok(csv.commit()?)
}
