//! `slipsearch continue`: a branch of periodic orbits in one parameter,
//! with its events (`continue` is a keyword, hence the module's name).

use crate::cli::{finite, plot_format, Jacobian, ModelArgs};
use crate::failure::Failure;
use crate::stdout::{emit, print_json};
use clap::Args;
use slipsearch::analysis::canonical::{CanonicalBranch, CanonicalSlip};
use slipsearch::io::csv::CsvFile;
use slipsearch::io::Files;
use slipsearch::plot;
use slipsearch::report::branch::BranchSummary;
use slipsearch::solve::continuation::orbit_branch::{BranchEnd, OrbitBranch, StartError};
use slipsearch::solve::continuation::tracker::short;
use slipsearch::solve::continuation::{
    continue_branch, Branch, Continuation, ContinuationParam, Settings, Stop,
};
use slipsearch::solve::orbit::OrbitRequest;
use slipsearch::solve::s2s::JacobianMethod;
use std::path::PathBuf;
use std::process::ExitCode;

/// The models of `--model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Model {
    /// The SLIP of the parameters (--params, --set), its periodic orbit
    /// (z*, u*) for the request --height, --vel.
    Slip,
    /// The canonical conservative SLIP of Seyfarth, Geyer & Herr (2003):
    /// m = 80 kg, l0 = 1 m, k = 20 kN/m, the energy of 5 m/s at 1 m, leg
    /// held, no damping, no thrust; the fixed point of its apex-height
    /// return map, continued in attack_deg.
    #[value(name = "seyfarth2003")]
    Seyfarth2003,
}

/// The options of `slipsearch continue`.
#[derive(Args)]
pub(crate) struct ContinueArgs {
    /// The parameter to continue in: a real-valued key (k, d, f_max,
    /// gamma, m, …), h_d or v_d; attack_deg (degrees from the ground) with
    /// --model seyfarth2003.
    #[arg(long, value_name = "NAME")]
    param: String,
    /// Start value of the parameter.
    #[arg(long, allow_hyphen_values = true)]
    from: f64,
    /// End value of the parameter.
    #[arg(long, allow_hyphen_values = true)]
    to: f64,
    /// Desired apex height h_d (m) (the SLIP; replaced by the branch's
    /// value when --param h_d).
    #[arg(long, allow_hyphen_values = true)]
    height: Option<f64>,
    /// Desired apex forward velocity v_d (m/s) (the SLIP; replaced by the
    /// branch's value when --param v_d).
    #[arg(long, allow_hyphen_values = true)]
    vel: Option<f64>,
    /// The model.
    #[arg(long, value_enum, default_value_t = Model::Slip)]
    model: Model,
    /// Write one CSV row per point to FILE.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Draw the branch (u*, z*, the largest multiplier) to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// First step, in the scaled arclength (1 = the whole range in the
    /// parameter; 0.1 m in z*, 0.1 rad in u*) [default: 0.02 or --ds-max,
    /// the smaller].
    #[arg(long)]
    ds: Option<f64>,
    /// Largest step (scaled as --ds).
    #[arg(long = "ds-max", default_value_t = Settings::default().ds_max)]
    ds_max: f64,
    /// Most points on the branch.
    #[arg(long = "max-points", default_value_t = Settings::default().max_points)]
    max_points: usize,
    /// End the branch at its first fold instead of following it round.
    #[arg(long = "stop-at-fold")]
    stop_at_fold: bool,
    /// How the corrector's Jacobian, J, A, B, K, the multipliers and the
    /// event tests are computed: exact (variational equations of the step,
    /// exact up to the integration tolerance; a point where their
    /// integration fails falls back to fd, and the output says so) or fd
    /// (central differences). Exact is the default here (not for orbit and
    /// table): measured faster on every branch of the README, and its
    /// events move ≤ 1e-9° with rtol = 1e-12 where fd's are off by up to
    /// 1.5e-6° (canonical) and 1.2e-4 N/m (PogoX k-branch).
    #[arg(long = "jacobian", value_enum, default_value_t = Jacobian::Exact)]
    jacobian: Jacobian,
    #[command(flatten)]
    model_args: ModelArgs,
}

/// Runs the command: 0 when the branch reached the end, returned past the
/// start after a fold, stopped at a fold (--stop-at-fold), hit
/// --max-points or lost the orbit (the map fails
/// beyond the last point: the orbit ceases to exist there); 1 when Newton
/// failed with the smallest step (the converged points found are still
/// printed).
pub(crate) fn run(args: ContinueArgs) -> Result<ExitCode, Failure> {
    let mut files = Files::new();
    args.model_args.params.inputs(&mut files);
    if let Some(path) = &args.out {
        files.output("--out", path);
    }
    if let Some(path) = &args.plot {
        files.output("--plot", path);
    }
    files.check()?;
    if let Some(path) = &args.plot {
        plot_format(path)?;
    }
    let (from, to) = (finite("from", args.from)?, finite("to", args.to)?);
    if from == to {
        return Err(Failure::Input(format!(
            "--from and --to are both {from}: give two different values of the parameter"
        )));
    }
    let ds = args.ds.unwrap_or(Settings::default().ds.min(args.ds_max));
    if !(ds > 0.0 && args.ds_max.is_finite() && ds <= args.ds_max) {
        return Err(Failure::Input(format!(
            "--ds {ds} must be > 0 and at most --ds-max {}",
            args.ds_max
        )));
    }
    if args.max_points < 2 {
        return Err(Failure::Input(format!(
            "--max-points {} must be at least 2",
            args.max_points
        )));
    }
    let settings = Settings {
        ds,
        ds_max: args.ds_max,
        ds_min: Settings::default().ds_min.min(ds),
        max_points: args.max_points,
        stop_at_fold: args.stop_at_fold,
        ..Settings::default()
    };
    let canonical = args.model == Model::Seyfarth2003;
    let param = ContinuationParam::parse(&args.param, canonical)?;
    let method = match args.jacobian {
        Jacobian::Fd => JacobianMethod::Fd,
        Jacobian::Exact => JacobianMethod::Exact,
    };
    let branch = if canonical {
        run_canonical(&args, method, from, to, &settings)?
    } else {
        run_slip(&args, method, param, from, to, &settings)?
    };
    let model = if canonical { "seyfarth2003" } else { "slip" };
    let integration = crate::cli::params(&args.model_args.params)?.method;
    let summary = BranchSummary::new(model, param.name(), method, integration, &branch);
    if args.model_args.json {
        print_json(&summary)?;
    } else {
        emit(&summary.text())?;
    }
    if let Some(path) = &args.out {
        let mut csv = CsvFile::create(path, summary.csv_header())?;
        for row in summary.csv_rows() {
            csv.record(row)?;
        }
        csv.commit()?;
        say!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot::plot_branch(&summary, path)?;
        say!("wrote {}", path.display());
    }
    if let Some(flags) = &summary.flagged_text {
        say!("note: {flags}");
    }
    if branch.stop.completed() {
        if matches!(branch.stop, Stop::OrbitLost { .. }) {
            say!("note: the branch ended before --to: {}", branch.stop);
        }
        Ok(ExitCode::SUCCESS)
    } else {
        say!("error: the branch stopped early: {}", branch.stop);
        Ok(ExitCode::from(1))
    }
}

/// The SLIP's orbit branch.
fn run_slip(
    args: &ContinueArgs,
    method: JacobianMethod,
    param: ContinuationParam,
    from: f64,
    to: f64,
    settings: &Settings,
) -> Result<Continuation, Failure> {
    let p = crate::cli::params(&args.model_args.params)?;
    let need = |v: Option<f64>, flag: &str, own: ContinuationParam| -> Result<f64, Failure> {
        match v {
            Some(v) => finite(flag, v),
            None if param == own => Ok(from),
            None => Err(Failure::Input(format!(
                "--{flag} is needed: the orbit's {} (or continue in it with --param {})",
                if flag == "height" {
                    "desired apex height h_d (m)"
                } else {
                    "desired forward velocity v_d (m/s)"
                },
                own.name()
            ))),
        }
    };
    let request = OrbitRequest {
        h_d: need(args.height, "height", ContinuationParam::HeightD)?,
        v_d: need(args.vel, "vel", ContinuationParam::VelD)?,
    };
    let mut branch = OrbitBranch::new(p, param, request).with_jacobian(method);
    let start = branch.start_between(from, to).map_err(|e| match e.end() {
        Some(BranchEnd::From) => Failure::Input(format!("--from: {e}")),
        Some(BranchEnd::To) => Failure::Input(format!("--to: {e}")),
        None => match e {
            StartError::Orbit(e) => e.into(),
            e => Failure::Solve(e.to_string()),
        },
    })?;
    follow(&mut branch, &start, from, to, settings)
}

/// The canonical SLIP's fixed-point branch.
fn run_canonical(
    args: &ContinueArgs,
    method: JacobianMethod,
    from: f64,
    to: f64,
    settings: &Settings,
) -> Result<Continuation, Failure> {
    let p = &args.model_args.params;
    let tolerance = |set: &String| {
        set.split_once('=')
            .is_some_and(|(k, _)| matches!(k.trim(), "rtol" | "atol" | "method"))
    };
    if p.params.is_some()
        || !p.sets.iter().all(tolerance)
        || args.height.is_some()
        || args.vel.is_some()
    {
        return Err(Failure::Input(
            "--model seyfarth2003 is the published parameter set at the energy of 5 m/s at 1 m: \
             leave out --params, --height, --vel and every --set but the integration \
             tolerances rtol, atol and the method"
                .into(),
        ));
    }
    // The tolerances as --set gives them (the rest of the set is the preset's).
    let tol = crate::cli::params(p)?;
    for (flag, value) in [("from", from), ("to", to)] {
        if !(value > 0.0 && value < 90.0) {
            return Err(Failure::Input(format!(
                "--{flag} {value}: the angle of attack attack_deg must be between 0 and 90 \
                 degrees from the ground"
            )));
        }
    }
    let slip = CanonicalSlip::seyfarth_2003()?
        .with_method(tol.method)
        .with_tolerances(tol.rtol, tol.atol)?;
    let mut branch = CanonicalBranch::new(slip).with_jacobian(method);
    let Some(y0) = branch.start(from)? else {
        return Err(Failure::Solve(format!(
            "the canonical SLIP has no fixed point at attack_deg = {from}°: start inside \
             the band of fixed points (e.g. --from 68)"
        )));
    };
    follow(&mut branch, &[y0], from, to, settings)
}

fn follow<B: Branch>(
    branch: &mut B,
    x0: &[f64],
    from: f64,
    to: f64,
    settings: &Settings,
) -> Result<Continuation, Failure> {
    let mut count = 0usize;
    Ok(continue_branch(branch, x0, from, to, settings, |p| {
        count += 1;
        if count.is_multiple_of(100) {
            say!("… {count} points, at {}", short(p.lambda()));
        }
    })?)
}
