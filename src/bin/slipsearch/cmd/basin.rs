//! `slipsearch basin`: the basin of the closed loop over a grid of start
//! apexes, written as CSV (atomic, resumable), with a figure; and the
//! closed loop's flags that `push-limit` shares ([`LoopArgs`]).

use crate::cli::{finite, plot_format, table_input, ModelArgs, PlantArg};
use crate::cmd::sim::{check_sidecar, GainsArg};
use crate::failure::Failure;
use crate::progress::ProgressBar;
use crate::stdout::{emit, print_json};
use clap::Args;
use slipsearch::controller::{Gains, Target};
use slipsearch::io::Files;
use slipsearch::number::Sig;
use slipsearch::params::Params;
use slipsearch::report::robust::BasinSummary;
use slipsearch::robust::basin::BasinGrid;
use slipsearch::robust::file::parse_line;
use slipsearch::robust::{BasinJob, BasinProgress, ClosedLoop};
use slipsearch::solve::plant::PlantKind;
use slipsearch::table::batch::{journal_path, lock_path};
use slipsearch::table::grid::Axis;
use slipsearch::table::load::GainTable;
use slipsearch::table::spot::SpotTable;
use std::path::PathBuf;
use std::process::ExitCode;

/// The closed loop's flags: target, gains, plant, controller.
#[derive(Args)]
pub(crate) struct LoopArgs {
    /// Target apex height h_d (m, world).
    #[arg(long, allow_hyphen_values = true)]
    height: f64,
    /// Target forward velocity (m/s).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    vel: f64,
    /// Gain table (CSV from `slipsearch table`); without it the orbits the
    /// target needs are solved on the spot, as `sim` solves them.
    #[arg(long, value_name = "FILE")]
    table: Option<PathBuf>,
    /// Without --table, the map the gains are solved on: `plant` the run's
    /// own plant's, `slip` the SLIP's [default: plant].
    #[arg(long, value_enum, value_name = "MAP")]
    gains: Option<GainsArg>,
    #[command(flatten)]
    plant: PlantArg,
    /// Controller rate (Hz).
    #[arg(long, default_value_t = 200.0, allow_hyphen_values = true)]
    rate: f64,
    /// Touchdown-angle saturation (rad, or degrees with a deg suffix).
    #[arg(long = "u-max", default_value = "0.35", allow_hyphen_values = true)]
    u_max: String,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    pub(crate) model: ModelArgs,
}

/// The gains a closed loop reads, and where they came from.
pub(crate) enum GainsStore {
    /// Read from a table file, with its checksum.
    Table(GainTable, u32),
    /// Solved on the spot on the map of a plant.
    Spot(SpotTable, PlantKind),
}

impl GainsStore {
    /// The gains, as the controller borrows them.
    pub(crate) fn gains(&self) -> Result<Gains<'_>, Failure> {
        Ok(match self {
            GainsStore::Table(t, _) => t.gains(),
            GainsStore::Spot(s, _) => s.gains()?,
        })
    }

    /// What the gains are, for a journal's manifest.
    pub(crate) fn describe(&self) -> String {
        match self {
            GainsStore::Table(_, crc) => format!("table crc32 {crc:08x}"),
            GainsStore::Spot(_, plant) => format!("solved on the {plant} map"),
        }
    }
}

/// What [`LoopArgs`] give: the model, the plant, the controller, the target.
pub(crate) struct Loop {
    pub(crate) params: Params,
    pub(crate) plant: PlantKind,
    pub(crate) config: slipsearch::controller::Config,
    pub(crate) target: Target,
    pub(crate) threads: usize,
}

impl LoopArgs {
    /// Records the flags' input files in `files`.
    pub(crate) fn inputs(&self, files: &mut Files) {
        self.model.params.inputs(files);
        if let Some(path) = &self.table {
            table_input(files, "--table", path);
        }
    }

    /// The validated closed loop, planar or (`lateral`) 3-D.
    pub(crate) fn resolve(&self, lateral: bool) -> Result<Loop, Failure> {
        let params = self.plant.params(&self.model.params)?;
        let target = Target {
            h_d: finite("height", self.height)?,
            v_x: finite("vel", self.vel)?,
            v_y: 0.0,
        };
        if !slipsearch::solve::orbit::apex_above_touchdown(&params, target.h_d) {
            return Err(Failure::Input(format!(
                "--height {:?} m is not above the touchdown height: the apex must be more than \
                 l0 = {} m above the ground",
                target.h_d, params.l0
            )));
        }
        if let (Some(path), Some(_)) = (&self.table, self.gains) {
            return Err(Failure::Input(format!(
                "--gains chooses the map the gains are solved on when no table is given, but \
                 --table {} gives the gains: leave out --gains or --table",
                path.display()
            )));
        }
        let mut config = params.controller();
        config.lateral = lateral;
        config.rate_hz = finite("rate", self.rate)?;
        config.u_max = slipsearch::params::parse_angle(&self.u_max).ok_or_else(|| {
            Failure::Input(format!(
                "--u-max `{}` is not an angle: give radians (0.35) or degrees (20deg)",
                self.u_max
            ))
        })?;
        config.validate()?;
        Ok(Loop {
            plant: self.plant.kind(),
            params,
            config,
            target,
            threads: crate::cli::threads(self.threads)?,
        })
    }

    /// The gains of `lp`: the table's, or solved for its target as `sim`
    /// solves them (so that a replay with `sim` reads the same gains).
    pub(crate) fn gains(&self, lp: &Loop) -> Result<GainsStore, Failure> {
        match &self.table {
            Some(path) => {
                let table = GainTable::from_csv_path(path)?;
                check_sidecar(path, &lp.params, lp.plant)?;
                let bytes =
                    slipsearch::io::input::read(path, slipsearch::io::input::InputKind::GainTable)
                        .map_err(|e| Failure::Input(format!("--table {}: {e}", path.display())))?;
                Ok(GainsStore::Table(table, crc32fast::hash(&bytes)))
            }
            None => {
                let on = match self.gains.unwrap_or(GainsArg::Plant) {
                    GainsArg::Plant => lp.plant,
                    GainsArg::Slip => PlantKind::Slip,
                };
                let solved = slipsearch::robust::closed_loop::spot_gains(
                    &lp.params,
                    on,
                    lp.target,
                    lp.config.lateral,
                )?;
                for (h, v, why) in &solved.failures {
                    say!(
                        "warning: no orbit of the {on} plant at h_d = {} m, v_d = {} m/s: {why}",
                        Sig(*h),
                        Sig(*v)
                    );
                }
                Ok(GainsStore::Spot(solved, on))
            }
        }
    }
}

/// The options of `slipsearch basin`.
#[derive(Args)]
pub(crate) struct BasinArgs {
    #[command(flatten)]
    lp: LoopArgs,
    /// Start apex heights z0 (m, world): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    z: String,
    /// Start forward velocities vx0 (m/s): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    vx: String,
    /// Most hops a recovered cell may take: every apex from the (N+1)-th
    /// listed on (the start is the first) must be within 0.05 m/s and
    /// 0.02 m of the target.
    #[arg(long, default_value_t = slipsearch::robust::criterion::MAX_HOPS)]
    hops: usize,
    /// Output CSV (z0,vx0,recovered,hops,reason,…). While the run lasts it
    /// holds a lock file beside it with the extension .lock.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Draw the basin (cells coloured by hops, failures by reason, the
    /// target marked) to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Continue an interrupted run of the same command (same --out) without
    /// running again the rows it finished (checked, each).
    #[arg(long)]
    resume: bool,
    /// Testing: stop after this many z0 rows, as if interrupted.
    #[arg(long, hide = true)]
    interrupt_after: Option<usize>,
}

/// Runs the command: 0 when the basin is complete, 1 when it was stopped
/// (`--interrupt-after`) and can be resumed.
pub(crate) fn run(args: BasinArgs) -> Result<ExitCode, Failure> {
    let mut files = Files::new();
    args.lp.inputs(&mut files);
    // The CSV (written through `<out>.partial`), its lock and its journal.
    files.output("--out", &args.out);
    files.derived_output("--out", &args.out, "lock", &lock_path(&args.out));
    files.derived_output("--out", &args.out, "journal", &journal_path(&args.out));
    if let Some(path) = &args.plot {
        files.output("--plot", path);
    }
    files.check()?;
    if let Some(path) = &args.plot {
        plot_format(path)?;
    }
    let lp = args.lp.resolve(false)?;
    let (z0, vx0) = (Axis::parse("--z", &args.z)?, Axis::parse("--vx", &args.vx)?);
    let grid = BasinGrid::new(z0, vx0)
        .map_err(|e| Failure::Input(format!("--z and --vx: {e}; coarsen the grid")))?;
    if let Some(z) = grid
        .z0
        .values
        .iter()
        .find(|&&z| !slipsearch::solve::orbit::apex_above_touchdown(&lp.params, z))
    {
        return Err(Failure::Input(format!(
            "--z includes {z:?} m, not above the touchdown height l0 cos θn: the start apex must \
             clear the ground"
        )));
    }
    if args.hops > 1000 {
        return Err(Failure::Input(format!(
            "--hops {} asks for more apexes than a run of 8 s has: give at most 1000",
            args.hops
        )));
    }
    let store = args.lp.gains(&lp)?;
    let mut limits = slipsearch::robust::Limits::of(&lp.params);
    limits.max_hops = args.hops;
    let job = BasinJob {
        closed_loop: ClosedLoop {
            params: &lp.params,
            plant: lp.plant,
            config: lp.config,
            gains: store.gains()?,
        },
        target: lp.target,
        grid: &grid,
        threads: lp.threads,
        limits,
    };
    let gains = store.describe();
    let mut progress = if args.resume {
        BasinProgress::resume(&job, &gains, &args.out)?
    } else {
        BasinProgress::start(&job, &gains, &args.out)?
    };
    if let Some(found) = progress.resumed() {
        say!("{}: {found}", args.out.display());
    }
    let started = std::time::Instant::now();
    let nv = grid.vx0.len();
    let mut bar = ProgressBar::new(grid.cells(), progress.next_row() * nv);
    let complete = progress.run(&job, args.interrupt_after, |done| bar.show(done))?;
    bar.clear();
    if !complete {
        progress.interrupt()?;
        say!("stopped as asked; continue with --resume");
        return Ok(ExitCode::from(1));
    }
    progress.finish()?;
    let seconds = started.elapsed().as_secs_f64();
    // The cells as written (a resumed run's kept rows too).
    let text =
        slipsearch::io::input::read_to_string(&args.out, slipsearch::io::input::InputKind::Basin)
            .map_err(|e| Failure::Solve(format!("cannot read back {}: {e}", args.out.display())))?;
    let cells = text
        .lines()
        .skip(1)
        .map(parse_line)
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Failure::Solve(format!("cannot read back {}: {e}", args.out.display())))?;
    let summary = BasinSummary::new(
        lp.plant,
        lp.target.h_d,
        lp.target.v_x,
        args.hops,
        &cells,
        seconds,
        lp.threads,
        args.out.display().to_string(),
    );
    if let Some(path) = &args.plot {
        slipsearch::plot::plot_basin(&cells, &grid, lp.target, args.hops, path)?;
        say!("wrote {}", path.display());
    }
    if args.lp.model.json {
        print_json(&summary)?;
    } else {
        emit(&summary.text())?;
    }
    Ok(ExitCode::SUCCESS)
}
