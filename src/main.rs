//! The `slipsearch` command line: parse, validate into typed requests,
//! dispatch. Exit codes: 0 success, 1 a solve that did not converge or a
//! model that failed, 2 bad input.

use clap::{Args, Parser, Subcommand};
use slipsearch::map::{Apex, MapError, PoincareMap};
use slipsearch::orbit::{self, Guess, OrbitError, OrbitRequest, SolverSettings};
use slipsearch::params::{parse_angle, Params};
use slipsearch::report::{MapSummary, OrbitSummary};
use slipsearch::s2s;
use std::path::PathBuf;
use std::process::ExitCode;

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
        #[command(flatten)]
        model: ModelArgs,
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
    /// Print the effective parameters as a TOML file that --params reads.
    Params {
        #[command(flatten)]
        model: ParamArgs,
    },
}

#[derive(Args)]
struct ParamArgs {
    /// Parameter file (TOML, keys as `slipsearch params` prints them);
    /// keys it leaves out keep the pogox values.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Override one parameter, e.g. --set k=6000 --set swing=hold (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

#[derive(Args)]
struct ModelArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
}

/// How a command ended.
enum Failure {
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
fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => Failure::BrokenPipe,
            _ => Failure::Solve(format!("cannot write to standard output: {e}")),
        })
}

fn params(args: &ParamArgs) -> Result<Params, Failure> {
    Params::resolve(args.params.as_deref(), &args.sets).map_err(|e| Failure::Input(e.to_string()))
}

fn finite(name: &str, value: f64) -> Result<f64, Failure> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Failure::Input(format!(
            "--{name} must be a finite number, got {value}"
        )))
    }
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Failure::Solve(format!("cannot write JSON: {e}")))?;
    emit(&text)?;
    emit("\n")
}

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Params { model } => {
            emit(&params(&model)?.to_toml())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Orbit { height, vel, model } => {
            let p = params(&model.params)?;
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
