//! The `slipsearch` command line: parse, validate into typed requests,
//! dispatch. Exit codes: 0 success, 1 a solve that did not converge or a
//! model that failed, 2 bad input.

use clap::{Args, Parser, Subcommand};
use slipsearch::export;
use slipsearch::gaintable::GainTable;
use slipsearch::grid::{Axis, Grid};
use slipsearch::map::{Apex, MapError, PoincareMap};
use slipsearch::orbit::{self, Guess, OrbitError, OrbitRequest, SolverSettings};
use slipsearch::params::{parse_angle, Params};
use slipsearch::plot::{self, Format};
use slipsearch::report::{MapSummary, OrbitSummary};
use slipsearch::s2s;
use slipsearch::table::{self, AtomicFile, Job, Progress, Shard};
use slipsearch::trajectory;
use std::path::PathBuf;
use std::process::ExitCode;

mod sim_cmd;

#[derive(Parser)]
#[command(
    name = "slipsearch",
    version,
    about = "Periodic hopping orbits and step-to-step gains for the energy-controlled damped SLIP (PogoX)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Find the periodic orbit for an apex height and forward velocity, with
    /// its step-to-step dynamics A, B and the deadbeat gain K.
    Orbit {
        /// Desired apex height h_d (m).
        #[arg(long, allow_hyphen_values = true)]
        height: f64,
        /// Desired apex forward velocity v_d (m/s).
        #[arg(long, allow_hyphen_values = true)]
        vel: f64,
        /// Also draw the orbit (path with the leg at touchdown and liftoff,
        /// leg angle, thrust with its bounds, ground force) to FILE (.svg or
        /// .png).
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Draw heatmaps of u*, K and A over a gain table (.svg or .png).
    Plot {
        /// The gain table (CSV from `slipsearch table`).
        table: PathBuf,
        /// The picture to write (.svg or .png).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Evaluate the apex-to-apex Poincaré map once.
    Map {
        /// Apex height z (m).
        #[arg(long, allow_hyphen_values = true)]
        z: f64,
        /// Apex forward velocity xd (m/s).
        #[arg(long, allow_hyphen_values = true)]
        vel: f64,
        /// Touchdown angle from the vertical, foot ahead positive: radians,
        /// or degrees with a `deg` suffix (e.g. 2deg).
        #[arg(long, allow_hyphen_values = true)]
        u: String,
        /// Desired apex height of the energy controller h_d (m) (default: z).
        #[arg(long, allow_hyphen_values = true)]
        height: Option<f64>,
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Solve a gain table: orbits and S2S gains over a grid of apex heights
    /// and velocities, written as CSV with a JSON sidecar.
    Table {
        /// Apex heights h_d (m): START:STOP:STEP or a list a,b,c.
        #[arg(long, allow_hyphen_values = true)]
        heights: String,
        /// Apex velocities v_d (m/s): START:STOP:STEP or a list a,b,c.
        #[arg(long, allow_hyphen_values = true)]
        vels: String,
        /// Output CSV; the sidecar goes beside it with the extension .json.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Worker threads (default: all cores).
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
        /// without recomputing the rows it finished.
        #[arg(long)]
        resume: bool,
        /// Testing: stop after this many height rows, as if interrupted.
        #[arg(long, hide = true)]
        interrupt_after: Option<usize>,
        #[command(flatten)]
        params: ParamArgs,
    },
    /// Join the shares of a table made with --shard I/N into one table.
    Merge {
        /// The shares' CSV files (their .json sidecars beside them).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// The joined table; its sidecar goes beside it.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Write a gain table as firmware sources: Rust constants, a C header,
    /// or JSON (any of them in one call).
    Export {
        /// The gain table (CSV from `slipsearch table`).
        table: PathBuf,
        /// Write Rust constant arrays here.
        #[arg(long, value_name = "FILE")]
        rust: Option<PathBuf>,
        /// Write a C header here.
        #[arg(long, value_name = "FILE")]
        c: Option<PathBuf>,
        /// Write JSON here.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Run the embedded controller in closed loop against the SLIP: steady
    /// hopping, pushes, steps in the ground, target changes, lag and noise,
    /// in the plane or in 3-D.
    Sim(sim_cmd::SimArgs),
    /// Print the effective parameters as a TOML file that --params reads.
    Params {
        #[command(flatten)]
        model: ParamArgs,
    },
}

#[derive(Args)]
pub(crate) struct ParamArgs {
    /// Parameter file (TOML, keys as `slipsearch params` prints them);
    /// keys it leaves out keep the pogox values.
    #[arg(long, value_name = "FILE")]
    pub(crate) params: Option<PathBuf>,
    /// Override one parameter, e.g. --set k=6000 --set swing=hold (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) sets: Vec<String>,
}

#[derive(Args)]
pub(crate) struct ModelArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub(crate) json: bool,
}

/// A progress line on standard error (cells done, rate, time left), drawn
/// only when standard error is a terminal.
struct ProgressBar {
    total: usize,
    start_done: usize,
    started: std::time::Instant,
    tty: bool,
}

impl ProgressBar {
    fn new(total: usize, start_done: usize) -> ProgressBar {
        use std::io::IsTerminal;
        ProgressBar {
            total,
            start_done,
            started: std::time::Instant::now(),
            tty: std::io::stderr().is_terminal(),
        }
    }

    fn show(&mut self, done: usize) {
        if !self.tty || self.total == 0 {
            return;
        }
        let done = done.min(self.total).max(self.start_done);
        let elapsed = self.started.elapsed().as_secs_f64();
        let rate = (done - self.start_done) as f64 / elapsed.max(1e-9);
        let left = (self.total - done) as f64 / rate.max(1e-9);
        let width = 30;
        let filled = width * done / self.total;
        eprint!(
            "\r[{}{}] {done}/{} cells, {rate:.0} cells/s, {left:.0} s left ",
            "#".repeat(filled),
            " ".repeat(width - filled),
            self.total
        );
    }

    fn clear(&self) {
        if self.tty {
            eprint!("\r{}\r", " ".repeat(80));
        }
    }
}

/// A writer of one export format.
type Exporter = fn(&GainTable) -> String;

/// How a command ended.
pub(crate) enum Failure {
    /// Bad input: exit code 2.
    Input(String),
    /// A solve or model that failed, or output that could not be written:
    /// exit code 1.
    Solve(String),
    /// The reader of standard output went away: stop quietly.
    BrokenPipe,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with 0; usage errors exit 2.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match run(cli.command) {
        Ok(code) => code,
        Err(Failure::Input(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Solve(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
        Err(Failure::BrokenPipe) => ExitCode::SUCCESS,
    }
}

/// Writes `text` to standard output without panicking when it is closed or
/// full.
pub(crate) fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => Failure::BrokenPipe,
            _ => Failure::Solve(format!("cannot write to standard output: {e}")),
        })
}

pub(crate) fn params(args: &ParamArgs) -> Result<Params, Failure> {
    Params::resolve(args.params.as_deref(), &args.sets).map_err(|e| Failure::Input(e.to_string()))
}

pub(crate) fn finite(name: &str, value: f64) -> Result<f64, Failure> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Failure::Input(format!(
            "--{name} must be a finite number, got {value}"
        )))
    }
}

pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Failure::Solve(format!("cannot write JSON: {e}")))?;
    emit(&text)?;
    emit("\n")
}

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Sim(args) => sim_cmd::run(args),
        Command::Table {
            heights,
            vels,
            out,
            threads,
            force,
            shard,
            resume,
            interrupt_after,
            params: param_args,
        } => {
            let p = params(&param_args)?;
            let input = |e: slipsearch::grid::GridError| Failure::Input(e.to_string());
            let grid = Grid::new(
                Axis::parse("heights", &heights).map_err(input)?,
                Axis::parse("vels", &vels).map_err(input)?,
                force,
            )
            .map_err(input)?;
            if let Some(h) = grid.heights.values.iter().find(|&&h| h <= p.l0) {
                return Err(Failure::Input(format!(
                    "--heights includes {h:?} m, not above the touchdown height l0 = {} m",
                    p.l0
                )));
            }
            let threads = match threads {
                Some(0) => return Err(Failure::Input("--threads must be at least 1".into())),
                Some(n) => n,
                None => std::thread::available_parallelism().map_or(1, |n| n.get()),
            };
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
            if table::sidecar_path(&out) == out {
                return Err(Failure::Input(format!(
                    "--out {} would be overwritten by its JSON sidecar: give the table a .csv name",
                    out.display()
                )));
            }
            let job = Job {
                params: &p,
                grid: &grid,
                shard,
                threads,
            };
            // The files are created (or reopened) before any work, so an
            // unwritable place fails at once with nothing written.
            let write_err = |e: table::TableWriteError| Failure::Input(e.to_string());
            let mut progress = if resume {
                Progress::resume(&job, &out).map_err(write_err)?
            } else {
                Progress::start(&job, &out).map_err(write_err)?
            };
            let started = std::time::Instant::now();
            let solve_err = |e: table::TableWriteError| Failure::Solve(e.to_string());
            let rows = shard.rows(grid.heights.len());
            let already = (progress.next_row() - rows.start) * grid.vels.len();
            let mut bar = ProgressBar::new(rows.len() * grid.vels.len(), already);
            let complete = table::run(&job, &mut progress, interrupt_after, |done| bar.show(done))
                .map_err(solve_err)?;
            bar.clear();
            if !complete {
                progress.interrupt().map_err(solve_err)?;
                eprintln!("stopped as asked; continue with --resume");
                return Ok(ExitCode::from(1));
            }
            let summary = progress.finish(&job, &out).map_err(solve_err)?;
            eprintln!(
                "{} cells in {:.2} s on {threads} threads: {} failed, {} flagged; wrote {} and {}",
                summary.cells,
                started.elapsed().as_secs_f64(),
                summary.failed.len(),
                summary.flagged.len(),
                out.display(),
                table::sidecar_path(&out).display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Merge { parts, out } => {
            table::merge(&parts, &out).map_err(|e| match e {
                table::TableWriteError::Merge { .. } => Failure::Input(e.to_string()),
                _ => Failure::Solve(e.to_string()),
            })?;
            eprintln!("joined {} shares into {}", parts.len(), out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Export {
            table,
            rust,
            c,
            json,
        } => {
            let outputs: Vec<(PathBuf, Exporter)> = [
                (rust, export::to_rust as Exporter),
                (c, export::to_c),
                (json, export::to_json),
            ]
            .into_iter()
            .filter_map(|(path, f)| path.map(|p| (p, f)))
            .collect();
            if outputs.is_empty() {
                return Err(Failure::Input(
                    "nothing to export: give --rust FILE, --c FILE and/or --json FILE".into(),
                ));
            }
            for (i, (a, _)) in outputs.iter().enumerate() {
                if outputs[..i].iter().any(|(b, _)| b == a) || a == &table {
                    return Err(Failure::Input(format!(
                        "{} is named twice: give every export (and the table) its own file",
                        a.display()
                    )));
                }
            }
            let gains =
                GainTable::from_csv_path(&table).map_err(|e| Failure::Input(e.to_string()))?;
            // Create every file before writing any, so an unwritable one
            // leaves nothing behind.
            let write_err = |e: table::TableWriteError| Failure::Input(e.to_string());
            let mut files = Vec::new();
            for (path, f) in &outputs {
                files.push((AtomicFile::create(path).map_err(write_err)?, *f));
            }
            for (mut file, f) in files {
                file.line(&f(&gains))
                    .map_err(|e| Failure::Solve(e.to_string()))?;
                file.commit().map_err(|e| Failure::Solve(e.to_string()))?;
            }
            for (path, _) in &outputs {
                eprintln!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Params { model } => {
            emit(&params(&model)?.to_toml())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot { table, out } => {
            Format::from_path(&out).map_err(|e| Failure::Input(e.to_string()))?;
            let gains =
                GainTable::from_csv_path(&table).map_err(|e| Failure::Input(e.to_string()))?;
            plot::plot_table(&gains, &out).map_err(|e| Failure::Input(e.to_string()))?;
            eprintln!("wrote {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Orbit {
            height,
            vel,
            plot: plot_path,
            model,
        } => {
            let p = params(&model.params)?;
            if let Some(path) = &plot_path {
                Format::from_path(path).map_err(|e| Failure::Input(e.to_string()))?;
            }
            let request = OrbitRequest {
                h_d: finite("height", height)?,
                v_d: finite("vel", vel)?,
            };
            if request.h_d <= p.l0 {
                return Err(Failure::Input(format!(
                    "--height {:?} m is not above the touchdown height: the apex must be higher \
                     than the leg length l0 = {} m",
                    request.h_d, p.l0
                )));
            }
            let mut map = PoincareMap::new(p);
            let orbit = orbit::solve(
                &mut map,
                request,
                Guess::NeutralPoint,
                &SolverSettings::default(),
            )
            .map_err(|e| match e {
                OrbitError::InvalidRequest { .. } | OrbitError::Conservative => {
                    Failure::Input(e.to_string())
                }
                _ => Failure::Solve(e.to_string()),
            })?;
            let lin = s2s::linearize(&mut map, &orbit, SolverSettings::default().fd);
            if let Err(e) = &lin {
                eprintln!("warning: S2S linearisation failed: {e}");
            }
            let summary = OrbitSummary::new(&orbit, lin.as_ref().ok(), map.work());
            if model.json {
                print_json(&summary)?;
            } else {
                emit(&summary.text(&p))?;
            }
            for w in &summary.warnings {
                if model.json {
                    eprintln!("warning: {w}");
                }
            }
            if let Some(path) = &plot_path {
                let (report, samples) = trajectory::sample_step(
                    &mut map,
                    orbit.apex(),
                    orbit.u_star,
                    request.h_d,
                    1e-3,
                )
                .map_err(|e| Failure::Solve(e.to_string()))?;
                plot::plot_orbit(&report, &samples, &p, path).map_err(|e| match e {
                    plot::PlotError::Io { .. } | plot::PlotError::Format { .. } => {
                        Failure::Input(e.to_string())
                    }
                    _ => Failure::Solve(e.to_string()),
                })?;
                eprintln!("wrote {}", path.display());
            }
            if orbit.converged {
                Ok(ExitCode::SUCCESS)
            } else {
                eprintln!(
                    "error: the orbit solve did not converge (residual {:.1e} > {:.0e}); the best \
                     iterate is printed",
                    orbit.residual,
                    orbit::RESIDUAL_TOL
                );
                Ok(ExitCode::from(1))
            }
        }
        Command::Map {
            z,
            vel,
            u,
            height,
            model,
        } => {
            let p = params(&model.params)?;
            let apex = Apex {
                z: finite("z", z)?,
                xd: finite("vel", vel)?,
            };
            let u = parse_angle(&u).ok_or_else(|| {
                Failure::Input(format!(
                    "--u `{u}` is not an angle: give radians (0.036) or degrees (2deg)"
                ))
            })?;
            let h_d = finite("height", height.unwrap_or(apex.z))?;
            let mut map = PoincareMap::new(p);
            let step = map.step(apex, u, h_d).map_err(|e| match e {
                MapError::ApexBelowTouchdown { .. }
                | MapError::AngleOutOfRange { .. }
                | MapError::NonFiniteInput { .. } => Failure::Input(e.to_string()),
                _ => Failure::Solve(e.to_string()),
            })?;
            let summary = MapSummary::new(apex, u, h_d, step);
            if model.json {
                print_json(&summary)?;
            } else {
                emit(&summary.text(&p))?;
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
