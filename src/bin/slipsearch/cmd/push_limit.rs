//! `slipsearch push-limit`: the largest push the closed loop recovers
//! from, at each phase of the steady hop.

use crate::cli::plot_format;
use crate::cmd::basin::LoopArgs;
use crate::failure::Failure;
use crate::stdout::{emit, print_json};
use clap::Args;
use slipsearch::io::Files;
use slipsearch::report::robust::PushReport;
use slipsearch::robust::push::push_limits;
use slipsearch::robust::{ClosedLoop, Direction, PushRequest};
use slipsearch::table::grid::Axis;
use std::path::PathBuf;
use std::process::ExitCode;

/// The directions of `--direction`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum DirectionArg {
    /// Along +x, with the hop.
    Forward,
    /// Along −x.
    Backward,
    /// Along +y (runs the 3-D model).
    Sideways,
}

impl From<DirectionArg> for Direction {
    fn from(d: DirectionArg) -> Direction {
        match d {
            DirectionArg::Forward => Direction::Forward,
            DirectionArg::Backward => Direction::Backward,
            DirectionArg::Sideways => Direction::Sideways,
        }
    }
}

/// The options of `slipsearch push-limit`.
#[derive(Args)]
pub(crate) struct PushLimitArgs {
    #[command(flatten)]
    lp: LoopArgs,
    /// How long each push lasts (s).
    #[arg(
        long = "push-duration",
        default_value_t = 0.1,
        allow_hyphen_values = true
    )]
    push_duration: f64,
    /// Where the pushes start, as fractions of the steady hop's period after
    /// an apex, each in [0, 1): START:STOP:STEP or a list a,b,c.
    #[arg(long, allow_hyphen_values = true)]
    phases: String,
    /// Which way the pushes act.
    #[arg(long, value_enum, default_value_t = DirectionArg::Forward)]
    direction: DirectionArg,
    /// Draw the largest force against the phase to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

/// Runs the command: 0 when every phase was searched.
pub(crate) fn run(args: PushLimitArgs) -> Result<ExitCode, Failure> {
    let mut files = Files::new();
    args.lp.inputs(&mut files);
    if let Some(path) = &args.plot {
        files.output("--plot", path);
    }
    files.check()?;
    if let Some(path) = &args.plot {
        plot_format(path)?;
    }
    let direction = Direction::from(args.direction);
    let lp = args.lp.resolve(direction.lateral())?;
    let d = args.push_duration;
    if !(d.is_finite() && d > 0.0 && d <= 10.0) {
        return Err(Failure::Input(format!(
            "--push-duration {d:?} s must be in (0, 10]"
        )));
    }
    let phases = Axis::parse("--phases", &args.phases)?;
    if let Some(p) = phases.values.iter().find(|p| !(0.0..1.0).contains(*p)) {
        return Err(Failure::Input(format!(
            "--phases includes {p:?}: a phase is a fraction of the period in [0, 1)"
        )));
    }
    if phases.len() > 10_000 {
        return Err(Failure::Input(format!(
            "--phases has {} values, more than 10000: coarsen the step",
            phases.len()
        )));
    }
    let store = args.lp.gains(&lp)?;
    let closed_loop = ClosedLoop {
        params: &lp.params,
        plant: lp.plant,
        config: lp.config,
        gains: store.gains()?,
    };
    let request = PushRequest {
        duration: d,
        phases: phases.values,
        direction,
    };
    let (steady, points) = push_limits(&closed_loop, lp.target, &request, lp.threads)?;
    let report = PushReport {
        plant: lp.plant,
        h_d: lp.target.h_d,
        v_d: lp.target.v_x,
        direction,
        push_duration: d,
        steady,
        points,
    };
    if let Some(path) = &args.plot {
        slipsearch::plot::plot_push(&report, path)?;
        say!("wrote {}", path.display());
    }
    if args.lp.model.json {
        print_json(&report)?;
    } else {
        emit(&report.text())?;
    }
    Ok(ExitCode::SUCCESS)
}
