//! `slipsearch orbit`: one periodic orbit with its S2S dynamics, of the
//! SLIP's map or of the rigid plant's closed-loop map.

use crate::cli::{finite, plot_format, JacobianArg, ModelArgs, PlantArg};
use crate::failure::Failure;
use crate::stdout::{emit, print_json};
use clap::Args;
use slipsearch::io::Files;
use slipsearch::model::map::PoincareMap;
use slipsearch::model::trajectory;
use slipsearch::plot;
use slipsearch::report::orbit::OrbitSummary;
use slipsearch::solve::orbit::{self, Guess, OrbitRequest, SolverSettings};
use slipsearch::solve::plant::{PlantKind, PlantMap};
use slipsearch::solve::s2s;
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `slipsearch orbit`.
#[derive(Args)]
pub(crate) struct OrbitArgs {
    /// Desired apex height h_d (m).
    #[arg(long, allow_hyphen_values = true)]
    height: f64,
    /// Desired apex forward velocity v_d (m/s).
    #[arg(long, allow_hyphen_values = true)]
    vel: f64,
    /// Also draw the orbit (path with the leg at touchdown and liftoff,
    /// leg angle, thrust with its bounds, ground force) to FILE (.svg or
    /// .png); the SLIP only.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    plant: PlantArg,
    #[command(flatten)]
    jacobian: JacobianArg,
    #[command(flatten)]
    model: ModelArgs,
}

/// Runs the command: 0 on a converged orbit, 1 when Newton did not
/// converge (the best iterate is printed).
pub(crate) fn run(args: OrbitArgs) -> Result<ExitCode, Failure> {
    let OrbitArgs {
        height,
        vel,
        plot: plot_path,
        plant,
        jacobian,
        model,
    } = args;
    let mut files = Files::new();
    model.params.inputs(&mut files);
    if let Some(path) = &plot_path {
        files.output("--plot", path);
    }
    files.check()?;
    let p = plant.params(&model.params)?;
    let plant = plant.kind();
    let method = jacobian.method(plant)?;
    if let Some(path) = &plot_path {
        if plant != PlantKind::Slip {
            return Err(Failure::Input(format!(
                "--plot draws the SLIP's orbit, not the {plant} plant's: leave out --plot, or \
                 use --plant slip"
            )));
        }
        plot_format(path)?;
    }
    let request = OrbitRequest {
        h_d: finite("height", height)?,
        v_d: finite("vel", vel)?,
    };
    if !orbit::apex_above_touchdown(&p, request.h_d) {
        return Err(Failure::Input(format!(
            "--height {:?} m is not above the touchdown height: the apex must be higher \
             than the leg length l0 = {} m",
            request.h_d, p.l0
        )));
    }
    let mut map = PlantMap::new(plant, &p)?;
    let orbit = orbit::solve(
        &mut map,
        request,
        Guess::NeutralPoint,
        &SolverSettings::default(),
    )?;
    let lin = s2s::linearize_by(&mut map, &orbit, method, SolverSettings::default().fd);
    if let Err(e) = &lin {
        say!("warning: S2S linearisation failed: {e}");
    }
    let summary = OrbitSummary::new(plant, &orbit, lin.as_ref().ok(), method, map.work());
    if model.json {
        print_json(&summary)?;
    } else {
        emit(&summary.text(&p))?;
    }
    for w in &summary.warnings {
        if model.json {
            say!("warning: {w}");
        }
    }
    if let Some(path) = &plot_path {
        // The SLIP's (checked above).
        let mut map = PoincareMap::new(p);
        let (report, samples) =
            trajectory::sample_step(&mut map, orbit.apex(), orbit.u_star, request.h_d, 1e-3)?;
        plot::plot_orbit(&report, &samples, &p, path)?;
        say!("wrote {}", path.display());
    }
    if orbit.converged {
        Ok(ExitCode::SUCCESS)
    } else {
        say!(
            "error: the orbit solve did not converge (residual {:.1e} > {:.0e}); the best \
             iterate is printed",
            orbit.residual,
            orbit::RESIDUAL_TOL
        );
        Ok(ExitCode::from(1))
    }
}
