//! `slipsearch cot`: the cost of transport of hopping against flying over a
//! sweep of thrust-to-weight ratios (MODEL.md §11, paper Fig. 5 c).

use crate::{emit, finite, params, print_json, Failure, ModelArgs};
use clap::{Args, ValueEnum};
use slipsearch::analysis::cot::{self, CotError, CotJson, CotPoint, CotRequest, Start};
use slipsearch::analysis::point_mass::FlightController;
use slipsearch::plot::{self, Format};
use slipsearch::table::grid::Axis;
use std::path::PathBuf;
use std::process::ExitCode;

/// How both modes start.
#[derive(Clone, Copy, ValueEnum)]
enum StartArg {
    /// Hovering / at the apex with no forward velocity.
    Rest,
    /// Already at the target speed.
    Cruise,
}

/// The options of `slipsearch cot`.
#[derive(Args)]
pub(crate) struct CotArgs {
    /// Thrust-to-weight ratios F_max/(m g): START:STOP:STEP or a list a,b,c.
    #[arg(long, default_value = "0.5:3:0.1", allow_hyphen_values = true)]
    twr: String,
    /// Target forward speed (m/s), > 0.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    vel: f64,
    /// Target height (m): the hopping apex and the flight altitude.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    height: f64,
    /// Length of each run T_f (s).
    #[arg(long, default_value_t = cot::DURATION, allow_hyphen_values = true)]
    duration: f64,
    /// How both modes start.
    #[arg(long, value_enum, default_value = "rest")]
    start: StartArg,
    /// Write the sweep as CSV here (atomically).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Draw COT against TWR (like Fig. 5 c) to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    model: ModelArgs,
}

fn cot_failure(e: CotError) -> Failure {
    match e {
        CotError::Invalid { .. } | CotError::Params { .. } | CotError::Scenario(_) => {
            Failure::Input(e.to_string())
        }
    }
}

/// Runs the command: 0 whether or not each mode is feasible.
pub(crate) fn run(args: CotArgs) -> Result<ExitCode, Failure> {
    let input = Failure::Input;
    let p = params(&args.model.params)?;
    if let Some(path) = &args.plot {
        Format::from_path(path).map_err(|e| input(e.to_string()))?;
    }
    if let (Some(out), Some(plot)) = (&args.out, &args.plot) {
        if out == plot {
            return Err(input(format!(
                "--out and --plot both name {}: give each its own file",
                out.display()
            )));
        }
    }
    let twrs = Axis::parse("twr", &args.twr)
        .map_err(|e| input(e.to_string()))?
        .values;
    let request = CotRequest {
        h_d: finite("height", args.height)?,
        v_d: finite("vel", args.vel)?,
        duration: finite("duration", args.duration)?,
        start: match args.start {
            StartArg::Rest => Start::Rest,
            StartArg::Cruise => Start::Cruise,
        },
    };
    request.validate(&p).map_err(cot_failure)?;
    let ctl = FlightController::default();
    // The CSV is created before any work, so an unwritable place fails at
    // once with nothing written.
    let mut csv = match &args.out {
        Some(path) => Some(cot::create_csv(path).map_err(|e| input(e.to_string()))?),
        None => None,
    };
    let started = std::time::Instant::now();
    let total = twrs.len();
    let progress = move |done: usize| {
        use std::io::IsTerminal;
        let elapsed = started.elapsed().as_secs_f64();
        if elapsed > 1.0 && std::io::stderr().is_terminal() {
            eprint!("\r{done}/{total} TWR values, {elapsed:.1} s ");
        }
    };
    let points = cot::sweep(&p, &request, &twrs, &ctl, &progress).map_err(cot_failure)?;
    let elapsed = started.elapsed().as_secs_f64();
    if elapsed > 1.0 {
        use std::io::IsTerminal;
        if std::io::stderr().is_terminal() {
            eprint!("\r{}\r", " ".repeat(40));
        }
        eprintln!("{total} TWR values in {elapsed:.1} s");
    }
    if let (Some(file), Some(path)) = (csv.take(), &args.out) {
        cot::write_csv(file, &points).map_err(|e| Failure::Solve(e.to_string()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot::plot_cot(&points, &request, path).map_err(|e| match e {
            plot::PlotError::Io { .. } | plot::PlotError::Format { .. } => {
                Failure::Input(e.to_string())
            }
            _ => Failure::Solve(e.to_string()),
        })?;
        eprintln!("wrote {}", path.display());
    }
    if args.model.json {
        let rows: Vec<CotJson> = points.iter().map(CotJson::from).collect();
        print_json(&rows)?;
    } else {
        emit(&text(&points, &request, p.m, p.g))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn text(points: &[CotPoint], r: &CotRequest, m: f64, g: f64) -> String {
    let mut out = format!(
        "cost of transport COT = ∫|F| dt / (L m g): m = {m} kg, g = {g} m/s², {} m/s for {} s \
         from {}, hopping apex / flight altitude {} m\n\
         hopping: closed loop with F_min = 0; flying: point mass with |F| ≤ F_max\n\
         \x20   TWR   F_max (N)   COT hop   L hop (m)   COT fly   L fly (m)\n",
        r.v_d,
        r.duration,
        match r.start {
            Start::Rest => "rest",
            Start::Cruise => "cruise",
        },
        r.h_d
    );
    let cell = |x: Option<f64>| x.map_or_else(|| "-".to_owned(), |v| format!("{v:.4}"));
    let mut reasons = Vec::new();
    for p in points {
        out += &format!(
            "  {:>5}  {:>10.3}  {:>8}  {:>10.3}  {:>8}  {:>10.3}\n",
            p.twr,
            p.f_max,
            cell(p.hop.cot()),
            p.hop.distance,
            cell(p.fly.cot()),
            p.fly.distance
        );
        for (mode, run) in [("hopping", &p.hop), ("flying", &p.fly)] {
            if let Err(why) = &run.cot {
                reasons.push(format!("  TWR {}: {mode} infeasible: {why}\n", p.twr));
            }
        }
    }
    if !reasons.is_empty() {
        out += "infeasible (-):\n";
        for r in reasons {
            out += &r;
        }
    }
    out
}
