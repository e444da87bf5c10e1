//! The `slipsearch` command line: parse, validate into typed requests,
//! dispatch. Exit codes: 0 success, 1 a solve that did not converge or a
//! model that failed, 2 bad input.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[macro_use]
mod stderr;
mod cli;
mod cmd;
mod failure;
mod messages;
mod progress;
mod stdout;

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
    /// its step-to-step dynamics A, B and the deadbeat gain K, on the SLIP's
    /// map or the rigid plant's closed-loop map (--plant).
    Orbit(cmd::orbit::OrbitArgs),
    /// Follow the periodic orbit as one parameter moves (pseudo-arclength
    /// continuation), with its folds, saddle-nodes, period doublings, the
    /// stroke limit, thrust saturation and the frozen gain's multiplier
    /// located along the branch; --model seyfarth2003 for the canonical
    /// SLIP in the angle of attack.
    Continue(cmd::branch::ContinueArgs),
    /// Draw heatmaps of u*, K and A over a gain table (.svg or .png).
    Plot(cmd::plot::PlotArgs),
    /// Evaluate the apex-to-apex Poincaré map once (the SLIP's, or the rigid
    /// plant's closed-loop map with --plant rigid).
    Map(cmd::map::MapArgs),
    /// Solve a gain table: orbits and S2S gains over a grid of apex heights
    /// and velocities, of the SLIP or the rigid plant (--plant), written as
    /// CSV with a JSON sidecar.
    Table(cmd::table::TableArgs),
    /// Join the shares of a table made with --shard I/N into one table.
    Merge(cmd::merge::MergeArgs),
    /// Write a gain table as firmware sources: Rust constants, a C header,
    /// or JSON (any of them in one call).
    Export(cmd::export::ExportArgs),
    /// Run the embedded controller in closed loop against the SLIP or the
    /// rigid-body plant (--plant): steady hopping, pushes, steps in the
    /// ground, target changes, lag and noise, in the plane or in 3-D.
    Sim(cmd::sim::SimArgs),
    /// The basin of the closed loop: for every start apex (z0, vx0) of a
    /// grid, whether an 8 s run recovers to the target and in how many hops,
    /// or why not (docs/model.md §14), written as CSV with a figure.
    Basin(cmd::basin::BasinArgs),
    /// The largest push the closed loop recovers from, at each phase of the
    /// steady hop (bracketing and bisection to 0.1 N).
    PushLimit(cmd::push_limit::PushLimitArgs),
    /// The viability kernel of the open-loop SLIP map: the apex states of a
    /// grid from which some sequence of touchdown angles never fails
    /// (docs/model.md §14), optionally drawn beside a closed-loop basin.
    Viability(cmd::viability::ViabilityArgs),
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
    Design(cmd::design::DesignArgs),
    /// The least and greatest total thrust that still realise a body
    /// moment, from the rotor limits of an X quadrotor (paper §II-D), the
    /// greatest capped at r m g.
    ThrustBounds(cmd::thrust_bounds::ThrustBoundsArgs),
    /// Print the effective parameters as a TOML file that --params reads.
    Params(cmd::params::ParamsArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage(&e),
    };
    failure::exit_code(match cli.command {
        Command::Orbit(args) => cmd::orbit::run(args),
        Command::Continue(args) => cmd::branch::run(args),
        Command::Plot(args) => cmd::plot::run(args),
        Command::Map(args) => cmd::map::run(args),
        Command::Table(args) => cmd::table::run(args),
        Command::Merge(args) => cmd::merge::run(args),
        Command::Export(args) => cmd::export::run(args),
        Command::Sim(args) => cmd::sim::run(args),
        Command::Basin(args) => cmd::basin::run(args),
        Command::PushLimit(args) => cmd::push_limit::run(args),
        Command::Viability(args) => cmd::viability::run(args),
        Command::Cot(args) => cmd::cot::run(args),
        Command::Identify(args) => cmd::identify::run(args),
        Command::Design(args) => cmd::design::run(args),
        Command::ThrustBounds(args) => cmd::thrust_bounds::run(args),
        Command::Params(args) => cmd::params::run(args),
    })
}

/// The end of a command line that clap answered itself: usage errors exit
/// 2 (their message written if standard error can take it); help and
/// version go to standard output with 0, or 1 when they cannot be written
/// there (a lost help text is an error, not a success), or quietly 0 when
/// the reader of standard output has gone.
fn usage(e: &clap::Error) -> ExitCode {
    if e.use_stderr() {
        let _ = e.print();
        return ExitCode::from(2);
    }
    use std::io::Write;
    let written = e.print().and_then(|()| std::io::stdout().lock().flush());
    failure::exit_code(match written {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(failure::Failure::BrokenPipe),
        Err(io) => Err(failure::Failure::Solve(format!(
            "cannot write the {} to standard output: {io}",
            if e.kind() == clap::error::ErrorKind::DisplayVersion {
                "version"
            } else {
                "help text"
            }
        ))),
    })
}
