//! `slipsearch table`: a gain table solved over a grid, written as CSV with
//! a JSON sidecar, resumable and shardable, of the SLIP's map or of the
//! rigid plant's closed-loop map.

use crate::cli::{table_output, JacobianArg, ParamArgs, PlantArg};
use crate::failure::Failure;
use crate::progress::ProgressBar;
use clap::Args;
use slipsearch::io::Files;
use slipsearch::report::table::TableRun;
use slipsearch::solve::orbit;
use slipsearch::table::batch::{self, Job, Progress};
use slipsearch::table::grid::Shard;
use slipsearch::table::grid::{Axis, Grid};
use slipsearch::table::sidecar::sidecar_path;
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `slipsearch table`.
#[derive(Args)]
pub(crate) struct TableArgs {
    /// Apex heights h_d (m): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    heights: String,
    /// Apex velocities v_d (m/s): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    vels: String,
    /// Output CSV; the sidecar goes beside it with the extension .json.
    /// While the run lasts it holds a lock file beside it with the
    /// extension .lock: a second run writing the same table is refused.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Allow a grid of more than a million cells.
    #[arg(long)]
    force: bool,
    /// Solve share I of N of the height rows (e.g. 3/8), for a cluster;
    /// join the shares with `slipsearch merge`.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Continue an interrupted run of the same command (same --out)
    /// without recomputing the rows it finished (checked, each); with no
    /// interrupted run to continue, start anew.
    #[arg(long)]
    resume: bool,
    /// Testing: stop after this many height rows, as if interrupted.
    #[arg(long, hide = true)]
    interrupt_after: Option<usize>,
    #[command(flatten)]
    plant: PlantArg,
    #[command(flatten)]
    jacobian: JacobianArg,
    #[command(flatten)]
    params: ParamArgs,
}

/// Runs the command: 0 when the table is complete, 1 when it was stopped
/// (`--interrupt-after`) and can be resumed.
pub(crate) fn run(args: TableArgs) -> Result<ExitCode, Failure> {
    let TableArgs {
        heights,
        vels,
        out,
        threads,
        force,
        shard,
        resume,
        interrupt_after,
        plant,
        jacobian,
        params: param_args,
    } = args;
    // Resuming reopens the partial files: they are outputs, not inputs.
    let mut files = Files::new();
    param_args.inputs(&mut files);
    table_output(&mut files, "--out", &out, true);
    files.check()?;
    let p = plant.params(&param_args)?;
    let jacobian = jacobian.method(plant.kind())?;
    let grid = Grid::new(
        Axis::parse("--heights", &heights)?,
        Axis::parse("--vels", &vels)?,
        force,
    )?;
    if let Some(h) = grid
        .heights
        .values
        .iter()
        .find(|&&h| !orbit::apex_above_touchdown(&p, h))
    {
        return Err(Failure::Input(format!(
            "--heights includes {h:?} m, not above the touchdown height l0 = {} m",
            p.l0
        )));
    }
    let threads = crate::cli::threads(threads)?;
    let shard = match shard {
        None => Shard::WHOLE,
        Some(text) => Shard::parse(&text).ok_or_else(|| {
            Failure::Input(format!(
                "--shard `{text}` is not I/N with 1 ≤ I ≤ N, e.g. --shard 3/8"
            ))
        })?,
    };
    if shard.count > grid.heights.len() {
        return Err(Failure::Input(format!(
            "--shard {}/{}: the grid has only {} heights to share",
            shard.index,
            shard.count,
            grid.heights.len()
        )));
    }
    let job = Job {
        params: &p,
        plant: plant.kind(),
        grid: &grid,
        shard,
        threads,
        jacobian,
    };
    // The files are created (or reopened) before any work, so an
    // unwritable place fails at once with nothing written.
    let mut progress = if resume {
        Progress::resume(&job, &out)?
    } else {
        Progress::start(&job, &out)?
    };
    if let Some(found) = progress.resumed() {
        say!("{}: {found}", out.display());
    }
    let started = std::time::Instant::now();
    let rows = shard.rows(grid.heights.len());
    let already = (progress.next_row() - rows.start) * grid.vels.len();
    let mut bar = ProgressBar::new(rows.len() * grid.vels.len(), already);
    let complete = batch::run(&job, &mut progress, interrupt_after, |done| bar.show(done))?;
    bar.clear();
    if !complete {
        progress.interrupt()?;
        say!("stopped as asked; continue with --resume");
        return Ok(ExitCode::from(1));
    }
    let summary = progress.finish(&job, &out)?;
    let run = TableRun {
        plant: job.plant,
        cells: summary.cells,
        failed: summary.failed.len(),
        flagged: summary.flagged.len(),
        seconds: started.elapsed().as_secs_f64(),
        threads,
        table: &out,
        sidecar: &sidecar_path(&out),
    };
    say!("{}", run.text());
    Ok(ExitCode::SUCCESS)
}
