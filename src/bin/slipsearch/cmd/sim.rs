//! `slipsearch sim`: the closed-loop simulation from the command line.

use crate::cli::{finite, plot_format, table_input, ModelArgs, PlantArg};
use crate::failure::Failure;
use crate::stdout::{emit, print_json};
use clap::Args;
use slipsearch::controller::{Estimator, Gains, Target};
use slipsearch::io::Files;
use slipsearch::number::Sig;
use slipsearch::plot;
use slipsearch::report;
use slipsearch::report::sim::GainsSource;
use slipsearch::sim::{self, Ground, GroundStep, Noise, Push, Retarget, Scenario};
use slipsearch::solve::plant::PlantKind;
use slipsearch::table::load::GainTable;
use slipsearch::table::sidecar::check_for_run;
use slipsearch::table::spot::{self, SpotNodes, SpotTable};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Which map the gains solved on the spot are of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum GainsArg {
    /// The SLIP's, whose gains the paper's controller uses, whatever the
    /// plant.
    Slip,
    /// The run's own plant's (its closed-loop map, docs/model.md §12).
    Plant,
}

/// The controller's estimator of the apex state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum EstimatorArg {
    /// The least-squares fit of the flight arc since liftoff.
    Arc,
    /// Each tick's measurement, as in the paper.
    None,
}

impl EstimatorArg {
    /// The estimator for sensor noise `noise`.
    pub(crate) fn estimator(self, noise: &Noise) -> Estimator {
        match self {
            EstimatorArg::Arc => Estimator::arc_for_noise(noise.position, noise.velocity),
            EstimatorArg::None => Estimator::None,
        }
    }
}

/// The options of `slipsearch sim`.
#[derive(Args)]
pub(crate) struct SimArgs {
    /// Gain table (CSV from `slipsearch table`); without it the orbits the
    /// run needs are solved on the spot (see --gains).
    #[arg(long, value_name = "FILE")]
    table: Option<PathBuf>,
    /// Without --table, the map the gains are solved on: `plant` the run's
    /// own plant's, `slip` the SLIP's (the paper's gains, e.g. on --plant
    /// rigid for a comparison) [default: plant].
    #[arg(long, value_enum, value_name = "MAP")]
    gains: Option<GainsArg>,
    /// Desired apex height h_d (m, world); the run starts at this apex
    /// unless --z0 says otherwise.
    #[arg(long, allow_hyphen_values = true)]
    height: f64,
    /// Desired forward velocity (m/s); the run starts with it unless --vx0
    /// says otherwise.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    vel: f64,
    /// Start apex height (m, world) [default: --height], e.g. to replay a
    /// cell of `slipsearch basin`.
    #[arg(long, allow_hyphen_values = true)]
    z0: Option<f64>,
    /// Start forward velocity (m/s) [default: --vel].
    #[arg(long, allow_hyphen_values = true)]
    vx0: Option<f64>,
    /// Desired lateral velocity (m/s), 3-D only.
    #[arg(long = "vel-y", default_value_t = 0.0, allow_hyphen_values = true)]
    vel_y: f64,
    /// 2: planar (sagittal) model; 3: 3-D, each plane with its own look-up.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    dim: u8,
    #[command(flatten)]
    plant: PlantArg,
    /// Length of the run (s).
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    duration: f64,
    /// A forward force pulse FORCE@START+DURATION, e.g. 10N@3s+0.1s (repeatable).
    #[arg(long, value_name = "F@T+D", allow_hyphen_values = true)]
    push: Vec<String>,
    /// A lateral force pulse, as --push (3-D only; repeatable).
    #[arg(long = "push-y", value_name = "F@T+D", allow_hyphen_values = true)]
    push_y: Vec<String>,
    /// A step in the ground RISE@POSITION, e.g. 0.12m@2m; negative rise steps
    /// down (repeatable).
    #[arg(long, value_name = "RISE@X", allow_hyphen_values = true)]
    step: Vec<String>,
    /// Change the target velocity VX@TIME or VX,VY@TIME, e.g. 1@5s (repeatable).
    #[arg(long, value_name = "V@T", allow_hyphen_values = true)]
    retarget: Vec<String>,
    /// First-order attitude lag time constant (s); 0 for none: the leg angle on
    /// the SLIP plant, the attitude setpoint before the attitude loop on the
    /// rigid plant.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    lag: f64,
    /// The attitude lag the controller is told (s) and models: the realised
    /// leg as the first-order response to its held commands, fed forward
    /// [default: --lag on the SLIP plant, 0 on the rigid one]; 0 is the
    /// paper's controller.
    #[arg(long = "lag-model", value_name = "S", allow_hyphen_values = true)]
    lag_model: Option<f64>,
    /// Sensor noise: position sigma (m) [,velocity sigma (m/s), default 10× the
    /// position sigma per second], e.g. 0.005 or 0.005,0.05.
    #[arg(long, value_name = "POS[,VEL]", allow_hyphen_values = true)]
    noise: Option<String>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Controller rate (Hz).
    #[arg(long, default_value_t = 200.0, allow_hyphen_values = true)]
    rate: f64,
    /// Touchdown-angle saturation (rad, or degrees with a deg suffix).
    #[arg(long = "u-max", default_value = "0.35", allow_hyphen_values = true)]
    u_max: String,
    /// The apex state the controller decides on: `arc` fits the flight arc
    /// since liftoff (weighted for --noise), `none` takes each tick's
    /// measurement (the paper's controller).
    #[arg(long, value_enum, default_value_t = EstimatorArg::Arc)]
    estimator: EstimatorArg,
    /// Instead of one run, a noise sweep: for each position sigma (m) of the
    /// comma-separated list (velocity sigma 10× that per second), one run with
    /// each estimator, and their estimate errors, e.g. 0,0.0025,0.005,0.01.
    #[arg(long = "noise-sweep", value_name = "SIGMAS", value_delimiter = ',')]
    noise_sweep: Option<Vec<f64>>,
    /// Correct the constant part of the S2S prediction error (the median of
    /// the last five steps' errors), e.g. for a plant that is not the SLIP.
    #[arg(long = "bias-correction")]
    bias_correction: bool,
    /// Write the trajectory (one row per tick) as CSV here.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write the apex-to-apex steps (xd_k,u_k,xd_next per pair of consecutive
    /// apex decisions, measured velocities) as CSV here, for `slipsearch
    /// identify`.
    #[arg(long, value_name = "FILE")]
    steps: Option<PathBuf>,
    /// Draw the run (leg angle, thrust, velocity and height, ground force,
    /// with pushes and steps marked) to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    model: ModelArgs,
}

/// Runs the command: 0 when it hopped (or at least landed) to the end, 1
/// when it fell or never touched down.
pub(crate) fn run(args: SimArgs) -> Result<ExitCode, Failure> {
    let input = Failure::Input;
    let mut files = Files::new();
    args.model.params.inputs(&mut files);
    if let Some(path) = &args.table {
        table_input(&mut files, "--table", path);
    }
    for (flag, path) in [
        ("--out", &args.out),
        ("--steps", &args.steps),
        ("--plot", &args.plot),
    ] {
        if let Some(path) = path {
            files.output(flag, path);
        }
    }
    files.check()?;
    let p = args.plant.params(&args.model.params)?;
    let plant = args.plant.kind();
    if let (Some(path), Some(_)) = (&args.table, args.gains) {
        return Err(input(format!(
            "--gains chooses the map the gains are solved on when no table is given, but --table \
             {} gives the gains: leave out --gains or --table",
            path.display()
        )));
    }
    if let Some(path) = &args.plot {
        plot_format(path)?;
    }
    let target = Target {
        h_d: finite("height", args.height)?,
        v_x: finite("vel", args.vel)?,
        v_y: finite("vel-y", args.vel_y)?,
    };
    let spatial = args.dim == 3;
    if !spatial && (target.v_y != 0.0 || !args.push_y.is_empty()) {
        return Err(input(
            "--vel-y and --push-y need the 3-D model: add --dim 3".into(),
        ));
    }
    let mut scenario = Scenario::new(finite("duration", args.duration)?, target);
    if let Some(z0) = args.z0 {
        scenario.start_height = finite("z0", z0)?;
    }
    if let Some(vx0) = args.vx0 {
        scenario.start_velocity[0] = finite("vx0", vx0)?;
    }
    scenario.lag = finite("lag", args.lag)?;
    scenario.lag_model = args.lag_model.map(|s| finite("lag-model", s)).transpose()?;
    for text in &args.push {
        scenario
            .pushes
            .push(Push::parse(text, 0).map_err(|e| input(format!("--push {e}")))?);
    }
    for text in &args.push_y {
        scenario
            .pushes
            .push(Push::parse(text, 1).map_err(|e| input(format!("--push-y {e}")))?);
    }
    let steps = args
        .step
        .iter()
        .map(|t| GroundStep::parse(t).map_err(|e| input(format!("--step {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    scenario.ground = Ground::new(steps)?;
    for text in &args.retarget {
        let r = Retarget::parse(text).map_err(|e| input(format!("--retarget {e}")))?;
        if !spatial && r.v_y != 0.0 {
            return Err(input(format!(
                "--retarget {text}: a lateral velocity needs the 3-D model: add --dim 3"
            )));
        }
        scenario.retargets.push(r);
    }
    if let Some(text) = &args.noise {
        scenario.noise =
            Noise::parse(text, args.seed).map_err(|e| input(format!("--noise {e}")))?;
    }
    scenario.estimator = args.estimator.estimator(&scenario.noise);
    scenario.record = args.out.is_some() || args.plot.is_some();
    let mut config = p.controller();
    config.lateral = spatial;
    config.bias_correction = args.bias_correction;
    config.rate_hz = finite("rate", args.rate)?;
    config.u_max = slipsearch::params::parse_angle(&args.u_max).ok_or_else(|| {
        input(format!(
            "--u-max `{}` is not an angle: give radians (0.35) or degrees (20deg)",
            args.u_max
        ))
    })?;
    config.validate()?;
    scenario.validate()?;
    // Every ground level the run can stand on, for the apex height check.
    let levels = spot::ground_levels(&scenario.ground);
    if let Some(&top) = levels.iter().max_by(|a, b| a.total_cmp(b)) {
        if !slipsearch::solve::orbit::apex_above_touchdown(&p, target.h_d - top) {
            return Err(input(format!(
                "--height {:?} m is not above the touchdown height on the highest ground \
                 ({top:?} m): the apex must be more than l0 = {} m above it",
                target.h_d, p.l0
            )));
        }
    }
    // The gains: from the table, or solved for the needed look-ups.
    let loaded;
    let solved;
    let (gains, source): (Gains<'_>, GainsSource) = match &args.table {
        Some(path) => {
            loaded = GainTable::from_csv_path(path)?;
            let table_plant = check_sidecar(path, &p, plant)?;
            let source = GainsSource::Table {
                path: path.display().to_string(),
                plant: table_plant,
            };
            (loaded.gains(), source)
        }
        None => {
            let on = match args.gains.unwrap_or(GainsArg::Plant) {
                GainsArg::Plant => plant,
                GainsArg::Slip => PlantKind::Slip,
            };
            let nodes = SpotNodes::for_scenario(&scenario, spatial);
            solved = SpotTable::solve(&p, on, &nodes.heights, &nodes.vels)?;
            for (h, v, why) in &solved.failures {
                // The nodes are derived (a target less a ground level).
                say!(
                    "warning: no orbit of the {on} plant at h_d = {} m, v_d = {} m/s: {why}",
                    Sig(*h),
                    Sig(*v)
                );
            }
            (solved.gains()?, GainsSource::Solved(on))
        }
    };
    let run_one = |scenario: &Scenario| match plant {
        PlantKind::Slip => sim::run(&p, config, gains, scenario),
        PlantKind::Rigid => {
            let rigid = slipsearch::rigid::RigidParams::from_slip(&p);
            slipsearch::rigid::run(&p, &rigid, config, gains, scenario)
        }
    };
    if let Some(levels) = &args.noise_sweep {
        let mut rows = Vec::new();
        for &sigma in levels {
            if !(sigma.is_finite() && sigma >= 0.0) {
                return Err(input(format!(
                    "--noise-sweep {sigma:?}: each position sigma must be a finite number ≥ 0 (m)"
                )));
            }
            let noise = Noise {
                position: sigma,
                velocity: 10.0 * sigma,
                seed: args.seed,
            };
            for estimator in [EstimatorArg::None, EstimatorArg::Arc] {
                let mut sc = scenario.clone();
                sc.record = false;
                sc.noise = noise;
                sc.estimator = estimator.estimator(&noise);
                let r = run_one(&sc)?;
                rows.push(report::sim::NoiseSweepRow {
                    position_sigma: sigma,
                    velocity_sigma: noise.velocity,
                    estimator: sc.estimator.name(),
                    fell: r.fell,
                    errors: sim::estimate_errors(&r, &sc),
                });
            }
        }
        if args.model.json {
            print_json(&rows)?;
        } else {
            emit(&report::sim::noise_sweep_text(&rows))?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let result = run_one(&scenario)?;
    let summary = report::sim::RunSummary::new(&result, &scenario, p.s_max, plant, source);
    if args.model.json {
        print_json(&summary)?;
    } else {
        emit(&summary.text())?;
    }
    if let Some(path) = &args.out {
        report::sim::write_csv(&result.samples, path)?;
        say!("wrote {}", path.display());
    }
    if let Some(path) = &args.steps {
        let steps = slipsearch::analysis::identify::steps_from_decisions(&result.decisions);
        slipsearch::analysis::identify::write_csv(&steps, path)?;
        say!("wrote {} ({} steps)", path.display(), steps.len());
    }
    if let Some(path) = &args.plot {
        plot::plot_sim(&result, &scenario, &p, path)?;
        say!("wrote {}", path.display());
    }
    Ok(if result.fell {
        if args.model.json {
            if let Some(why) = &summary.failure {
                say!("error: the robot fell: {why}");
            }
        }
        ExitCode::from(1)
    } else if result.touchdowns == 0 {
        // A run that never landed tested no stance of the controller.
        if args.model.json {
            if let Some(why) = &summary.no_hop {
                say!("error: no hop completed: {why}");
            }
        }
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Warns when the table's sidecar names other parameters than the run's,
/// or another plant than `plant` ([`check_for_run`]); the plant the sidecar
/// names, if it is readable.
pub(crate) fn check_sidecar(
    path: &Path,
    p: &slipsearch::params::Params,
    plant: PlantKind,
) -> Result<Option<PlantKind>, Failure> {
    let check = check_for_run(path, p, plant)?;
    for w in &check.warnings {
        say!("warning: {w}");
    }
    Ok(check.plant)
}
