//! The `slipsearch` command line: parse, validate into typed requests,
//! dispatch. Exit codes: 0 success, 1 a solve that did not converge or a
//! model that failed, 2 bad input.

use clap::{Args, Parser, Subcommand};
use slipsearch::analysis::design::{self, DesignError, SweepSpec, VerticalHop};
use slipsearch::io::AtomicFile;
use slipsearch::model::map::{Apex, MapError, PoincareMap};
use slipsearch::model::trajectory;
use slipsearch::params::{parse_angle, Params};
use slipsearch::plot::{self, Format};
use slipsearch::report::orbit::{MapSummary, OrbitSummary};
use slipsearch::rigid::airframe::{self, Airframe, BoundsError, Moment};
use slipsearch::solve::orbit::{self, Guess, OrbitError, OrbitRequest, SolverSettings};
use slipsearch::solve::s2s;
use slipsearch::table::batch::{self, Job, Progress, Shard};
use slipsearch::table::export;
use slipsearch::table::grid::{Axis, Grid};
use slipsearch::table::load::GainTable;
use std::path::PathBuf;
use std::process::ExitCode;

mod cmd;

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
    Sim(cmd::sim::SimArgs),
    /// Cost of transport (paper Fig. 5 c): hopping (closed loop, F_min = 0)
    /// against level flight of a thrust-bounded point mass, over a sweep of
    /// thrust-to-weight ratios.
    Cot(cmd::cot::CotArgs),
    /// Fit the S2S dynamics xd_(k+1) = A xd_k + B u_k + c to a log of steps
    /// (least squares, with standard errors, the residual bound and the
    /// deadbeat controller's error invariant set).
    Identify(cmd::identify::IdentifyArgs),
    /// Vertical hopping design analysis (paper Fig. 5 a, b): the bang-bang
    /// thrust a periodic vertical hop needs, over stiffness, mass and apex
    /// height. Without a subcommand, runs the sweep.
    #[command(args_conflicts_with_subcommands = true)]
    Design {
        #[command(subcommand)]
        action: Option<DesignAction>,
        #[command(flatten)]
        sweep: SweepArgs,
    },
    /// The least and greatest total thrust that still realise a body
    /// moment, from the rotor limits of an X quadrotor (paper §II-D), the
    /// greatest capped at r m g.
    ThrustBounds {
        /// Roll moment about body x (N·m), positive rolling the right side
        /// down (FRD).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        roll: f64,
        /// Pitch moment about body y (N·m), positive nose up.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        pitch: f64,
        /// Yaw moment about body z (N·m), positive nose right.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        yaw: f64,
        /// Arm length, centre to rotor (m) [PogoX: 0.165].
        #[arg(long, allow_hyphen_values = true)]
        arm: Option<f64>,
        /// Least thrust of one rotor (N) [PogoX: 0].
        #[arg(long, allow_hyphen_values = true)]
        rotor_min: Option<f64>,
        /// Greatest thrust of one rotor (N) [PogoX: 10].
        #[arg(long, allow_hyphen_values = true)]
        rotor_max: Option<f64>,
        /// Yaw-moment coefficient: rotor drag torque per thrust (m)
        /// [PogoX: 0.016].
        #[arg(long, allow_hyphen_values = true)]
        c_tau: Option<f64>,
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Print the effective parameters as a TOML file that --params reads.
    Params {
        #[command(flatten)]
        model: ParamArgs,
    },
}

#[derive(Subcommand)]
enum DesignAction {
    /// The smallest ascending thrust F_hi that sustains one periodic apex.
    Thrust {
        /// Apex height h (m), above the leg length l0.
        #[arg(long, allow_hyphen_values = true)]
        height: f64,
        /// Mass m (kg) (default: the parameter m).
        #[arg(long, allow_hyphen_values = true)]
        mass: Option<f64>,
        /// Thrust while descending F_lo (N).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        f_lo: f64,
        #[command(flatten)]
        model: ModelArgs,
    },
}

#[derive(Args)]
struct SweepArgs {
    /// Write the sweep as CSV here (atomically: FILE.partial, then renamed).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Draw both panels to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Leg stiffnesses k (N/m) of both panels: START:STOP:STEP or a list.
    #[arg(long, default_value = "2000:10000:2000", allow_hyphen_values = true)]
    stiffness: String,
    /// Masses (kg) of panel (a): START:STOP:STEP or a list.
    #[arg(long, default_value = "1:5:1", allow_hyphen_values = true)]
    masses: String,
    /// Apex height (m) of panel (a).
    #[arg(long, default_value_t = 1.3, allow_hyphen_values = true)]
    height: f64,
    /// Apex heights (m) of panel (b): START:STOP:STEP or a list.
    #[arg(long, default_value = "0.5:2.0:0.1", allow_hyphen_values = true)]
    heights: String,
    /// Mass (kg) of panel (b) (default: the parameter m).
    #[arg(long, allow_hyphen_values = true)]
    mass: Option<f64>,
    /// Thrust while descending F_lo (N).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    f_lo: f64,
    #[command(flatten)]
    model: ModelArgs,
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

/// A plot that could not be made: the user's path or format (exit 2), or
/// the drawing itself (exit 1).
pub(crate) fn plot_failure(e: plot::PlotError) -> Failure {
    match e {
        plot::PlotError::Io { .. } | plot::PlotError::Format { .. } => {
            Failure::Input(e.to_string())
        }
        _ => Failure::Solve(e.to_string()),
    }
}

pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Failure::Solve(format!("cannot write JSON: {e}")))?;
    emit(&text)?;
    emit("\n")
}

/// A design error as a command-line failure: bad input names the option
/// it came from (exit 2); an infeasible hop exits 1.
fn design_failure(e: DesignError) -> Failure {
    if !e.is_input() {
        return Failure::Solve(e.to_string());
    }
    let flag = match &e {
        DesignError::Invalid { field, .. } => match *field {
            "m" | "mass" => "--mass",
            "f_lo" => "--f-lo",
            "height" => "--height",
            "heights" => "--heights",
            "masses" => "--masses",
            "stiffness" => "--stiffness",
            _ => "parameters",
        },
        _ => "--height",
    };
    Failure::Input(format!("{flag}: {e}"))
}

fn bounds_failure(e: BoundsError) -> Failure {
    match &e {
        BoundsError::Invalid { field, .. } => {
            Failure::Input(format!("--{}: {e}", field.replace('_', "-")))
        }
        _ => Failure::Solve(e.to_string()),
    }
}

/// `x` to 4 significant decimals for a table, `-` for none.
fn cell(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.4}"))
}

/// The sweep as two text tables, one per panel.
fn design_text(hopper: &VerticalHop, spec: &SweepSpec, points: &[design::SweepPoint]) -> String {
    use design::Panel;
    let find = |panel: Panel, k: f64, m: f64, h: f64| {
        points
            .iter()
            .find(|p| p.panel == panel && p.k == k && p.m == m && p.h == h)
            .and_then(|p| p.outcome.as_ref().ok())
            .map(|(need, _)| need)
    };
    let mut out = format!(
        "vertical hopping design (MODEL.md §10): g = {} m/s², d = {} N·s/m, l0 = {} m, F_lo = {} N\n",
        hopper.g, hopper.d, hopper.l0, hopper.f_lo
    );
    out += &format!(
        "(a) smallest F_hi (N) for a periodic {} m apex\n  {:>10}",
        spec.height_a, "k (N/m)"
    );
    for m in &spec.masses {
        out += &format!("  {:>10}", format!("m = {m} kg"));
    }
    out += "\n";
    for &k in &spec.stiffness {
        out += &format!("  {k:>10}");
        for &m in &spec.masses {
            out += &format!(
                "  {:>10}",
                cell(find(Panel::A, k, m, spec.height_a).map(|n| n.f_hi))
            );
        }
        out += "\n";
    }
    out += &format!(
        "(b) TWR = F_hi/(m g) at m = {} kg\n  {:>10}",
        spec.mass_b, "h (m)"
    );
    for k in &spec.stiffness {
        out += &format!("  {:>10}", format!("k = {k}"));
    }
    out += "\n";
    for &h in &spec.heights {
        out += &format!("  {h:>10}");
        for &k in &spec.stiffness {
            out += &format!(
                "  {:>10}",
                cell(find(Panel::B, k, spec.mass_b, h).map(|n| n.twr))
            );
        }
        out += "\n";
    }
    out
}

fn run_design_sweep(args: SweepArgs) -> Result<ExitCode, Failure> {
    let p = params(&args.model.params)?;
    if let Some(path) = &args.plot {
        Format::from_path(path).map_err(|e| Failure::Input(e.to_string()))?;
    }
    if let (Some(out), Some(plot)) = (&args.out, &args.plot) {
        if out == plot {
            return Err(Failure::Input(format!(
                "--out and --plot both name {}: give each its own file",
                out.display()
            )));
        }
    }
    let input = |e: slipsearch::table::grid::GridError| Failure::Input(e.to_string());
    let spec = SweepSpec {
        stiffness: Axis::parse("stiffness", &args.stiffness)
            .map_err(input)?
            .values,
        masses: Axis::parse("masses", &args.masses).map_err(input)?.values,
        height_a: finite("height", args.height)?,
        heights: Axis::parse("heights", &args.heights).map_err(input)?.values,
        mass_b: finite("mass", args.mass.unwrap_or(p.m))?,
    };
    let hopper = VerticalHop {
        f_lo: finite("f-lo", args.f_lo)?,
        ..VerticalHop::from_params(&p)
    };
    // Check F_lo against every mass it will meet, naming the option.
    for m in spec.masses.iter().chain([&spec.mass_b]) {
        if *m > 0.0 {
            VerticalHop { m: *m, ..hopper }
                .validate()
                .map_err(design_failure)?;
        }
    }
    // The CSV is created before any work, so an unwritable place fails at
    // once with nothing written.
    let csv = match &args.out {
        Some(path) => Some(design::create_csv(path).map_err(|e| Failure::Input(e.to_string()))?),
        None => None,
    };
    let points = design::sweep(&hopper, &spec).map_err(design_failure)?;
    if let (Some(file), Some(path)) = (csv, &args.out) {
        design::write_csv(file, &points, p.s_max).map_err(|e| Failure::Solve(e.to_string()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot::plot_design(&points, &spec, &hopper, path).map_err(plot_failure)?;
        eprintln!("wrote {}", path.display());
    }
    if args.model.json {
        /// What every point shares (`k` and `m` vary over the sweep).
        #[derive(serde::Serialize)]
        struct Shared {
            g: f64,
            d: f64,
            l0: f64,
            f_lo: f64,
        }
        #[derive(serde::Serialize)]
        struct SweepJson<'a> {
            model: Shared,
            spec: &'a SweepSpec,
            points: Vec<design::PointSummary>,
        }
        print_json(&SweepJson {
            model: Shared {
                g: hopper.g,
                d: hopper.d,
                l0: hopper.l0,
                f_lo: hopper.f_lo,
            },
            spec: &spec,
            points: points
                .iter()
                .map(|pt| design::PointSummary::new(pt, p.s_max))
                .collect(),
        })?;
    } else {
        emit(&design_text(&hopper, &spec, &points))?;
        let beyond = points
            .iter()
            .filter(|pt| matches!(&pt.outcome, Ok((_, hop)) if hop.max_compression > p.s_max))
            .count();
        emit(&format!(
            "{beyond} of {} points compress the leg beyond the stroke limit s_max = {} m \
             (stroke_ok in the CSV)\n",
            points.len(),
            p.s_max
        ))?;
    }
    let failed: Vec<_> = points.iter().filter(|p| p.outcome.is_err()).collect();
    if !failed.is_empty() {
        eprintln!(
            "warning: {} of {} points are infeasible:",
            failed.len(),
            points.len()
        );
        for p in failed.iter().take(5) {
            if let Err(e) = &p.outcome {
                eprintln!("  k = {} N/m, m = {} kg, h = {} m: {e}", p.k, p.m, p.h);
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Sim(args) => cmd::sim::run(args),
        Command::Cot(args) => cmd::cot::run(args),
        Command::Identify(args) => cmd::identify::run(args),
        Command::Design {
            action: None,
            sweep,
        } => run_design_sweep(sweep),
        Command::Design {
            action:
                Some(DesignAction::Thrust {
                    height,
                    mass,
                    f_lo,
                    model,
                }),
            ..
        } => {
            let p = params(&model.params)?;
            let hopper = VerticalHop {
                m: finite("mass", mass.unwrap_or(p.m))?,
                f_lo: finite("f-lo", f_lo)?,
                ..VerticalHop::from_params(&p)
            };
            let h = finite("height", height)?;
            let need = hopper.thrust_for_apex(h).map_err(design_failure)?;
            if model.json {
                print_json(&need)?;
            } else {
                let hop = hopper.hop(h, need.f_hi).map_err(design_failure)?;
                emit(&format!(
                    "periodic vertical hop to h = {h} m: m = {} kg, k = {} N/m, d = {} N·s/m, F_lo = {} N\n\
                     \x20 F_hi = {:.6} N   TWR = F_hi/(m g) = {:.6}\n\
                     \x20 stance {:.4} s (compression {:.4} s, extension {:.4} s), flight {:.4} s\n\
                     \x20 max compression {:.4} m{}, compression at liftoff {:.4} m\n\
                     \x20 thrust work {:.4} J = damper {:.4} J + leg spring {:.4} J\n",
                    hopper.m,
                    hopper.k,
                    hopper.d,
                    hopper.f_lo,
                    need.f_hi,
                    need.twr,
                    hop.t_stance(),
                    hop.t_compression,
                    hop.t_extension,
                    hop.t_descent + hop.t_ascent,
                    hop.max_compression,
                    if hop.max_compression > p.s_max {
                        format!(" (beyond the stroke limit s_max = {} m)", p.s_max)
                    } else {
                        String::new()
                    },
                    hop.s_lo,
                    hop.thrust_work,
                    hop.damper_loss,
                    hop.spring_loss,
                ))?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::ThrustBounds {
            roll,
            pitch,
            yaw,
            arm,
            rotor_min,
            rotor_max,
            c_tau,
            model,
        } => {
            let p = params(&model.params)?;
            let base = Airframe::pogox();
            let frame = Airframe {
                arm: arm.unwrap_or(base.arm),
                rotor_min: rotor_min.unwrap_or(base.rotor_min),
                rotor_max: rotor_max.unwrap_or(base.rotor_max),
                c_tau: c_tau.unwrap_or(base.c_tau),
            };
            let moment = Moment { roll, pitch, yaw };
            let cap = airframe::twr_cap(&p);
            let b = airframe::thrust_bounds(&frame, &moment, Some(cap)).map_err(bounds_failure)?;
            if model.json {
                #[derive(serde::Serialize)]
                struct BoundsJson<'a> {
                    f_min: f64,
                    f_max: f64,
                    f_max_uncapped: f64,
                    cap: f64,
                    twr: f64,
                    rotors_at_f_min: [f64; 4],
                    rotors_at_f_max: [f64; 4],
                    moment: &'a Moment,
                    airframe: &'a Airframe,
                }
                print_json(&BoundsJson {
                    f_min: b.f_min,
                    f_max: b.f_max,
                    f_max_uncapped: b.f_max_uncapped,
                    cap,
                    twr: p.twr(),
                    rotors_at_f_min: b.rotors_at_f_min,
                    rotors_at_f_max: b.rotors_at_f_max,
                    moment: &moment,
                    airframe: &frame,
                })?;
            } else {
                let rotors = |f: &[f64; 4]| {
                    f.iter()
                        .map(|x| format!("{x:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                emit(&format!(
                    "total thrust bounds for roll {roll} N·m, pitch {pitch} N·m, yaw {yaw} N·m\n\
                     (X quadrotor: arm {} m, rotors {} to {} N, c_tau {} m; cap r m g = {cap:.4} N, r = {:.4})\n\
                     \x20 F_t min = {:.6} N   rotors 1-4 [{}] N\n\
                     \x20 F_t max = {:.6} N   rotors 1-4 [{}] N{}\n",
                    frame.arm,
                    frame.rotor_min,
                    frame.rotor_max,
                    frame.c_tau,
                    p.twr(),
                    b.f_min,
                    rotors(&b.rotors_at_f_min),
                    b.f_max,
                    rotors(&b.rotors_at_f_max),
                    if b.f_max < b.f_max_uncapped {
                        format!(" (capped; the rotors allow {:.6} N)", b.f_max_uncapped)
                    } else {
                        String::new()
                    },
                ))?;
            }
            Ok(ExitCode::SUCCESS)
        }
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
            let input = |e: slipsearch::table::grid::GridError| Failure::Input(e.to_string());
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
            if batch::sidecar_path(&out) == out {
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
            let write_err = |e: batch::TableWriteError| Failure::Input(e.to_string());
            let mut progress = if resume {
                Progress::resume(&job, &out).map_err(write_err)?
            } else {
                Progress::start(&job, &out).map_err(write_err)?
            };
            let started = std::time::Instant::now();
            let solve_err = |e: batch::TableWriteError| Failure::Solve(e.to_string());
            let rows = shard.rows(grid.heights.len());
            let already = (progress.next_row() - rows.start) * grid.vels.len();
            let mut bar = ProgressBar::new(rows.len() * grid.vels.len(), already);
            let complete = batch::run(&job, &mut progress, interrupt_after, |done| bar.show(done))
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
                batch::sidecar_path(&out).display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Merge { parts, out } => {
            slipsearch::table::merge::merge(&parts, &out).map_err(|e| match e {
                batch::TableWriteError::Merge { .. } => Failure::Input(e.to_string()),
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
            let write_err = |e: slipsearch::io::WriteError| Failure::Input(e.to_string());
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
                plot::plot_orbit(&report, &samples, &p, path).map_err(plot_failure)?;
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
