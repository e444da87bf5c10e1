//! What several commands share: the parameter flags, the numbers and paths
//! they check the same way, the files of a gain table.

use crate::failure::Failure;
use clap::Args;
use slipsearch::integrate::Method;
use slipsearch::io::Files;
use slipsearch::params::Params;
use slipsearch::params::StanceAttitude;
use slipsearch::plot::Format;
use slipsearch::solve::plant::PlantKind;
use slipsearch::solve::s2s::{self, JacobianMethod};
use slipsearch::table::batch::{journal_path, lock_path};
use slipsearch::table::sidecar::sidecar_path;
use std::path::{Path, PathBuf};

/// `--params FILE` and `--set KEY=VALUE`: the model's parameters.
#[derive(Args)]
pub(crate) struct ParamArgs {
    /// Parameter file (TOML, keys as `slipsearch params` prints them);
    /// keys it leaves out keep the pogox values.
    #[arg(long, value_name = "FILE")]
    pub(crate) params: Option<PathBuf>,
    /// Override one parameter, e.g. --set k=6000 --set swing=hold (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) sets: Vec<String>,
    /// The integrator's embedded pair (the `method` key, applied before
    /// every --set): with its own default tolerances unless rtol/atol are
    /// set.
    #[arg(long = "method", value_enum, value_name = "PAIR")]
    pub(crate) method: Option<MethodArg>,
}

/// The pairs of `--method`, as the command line spells them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum MethodArg {
    /// Dormand–Prince 5(4), the design's RK45 (default; rtol 1e-10).
    Dp5,
    /// Dormand–Prince 8(5,3) (DOP853): the fastest at the default accuracy.
    Dop853,
    /// Verner's efficient 6(5) pair.
    Vern65,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Dp5 => Method::Dp5,
            MethodArg::Dop853 => Method::Dop853,
            MethodArg::Vern65 => Method::Vern65,
        }
    }
}

/// The parameter flags and `--json`.
#[derive(Args)]
pub(crate) struct ModelArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub(crate) json: bool,
}

/// The plants of `--plant`, as the command line spells them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Plant {
    /// The SLIP the controller is designed on (docs/model.md §1, §3, §9).
    Slip,
    /// The rigid-body PogoX (`pogox-rigid`: body, foot, rotors and the
    /// attitude loop; paper §III) built on the run's parameters; orbits and
    /// tables are of its closed-loop map (docs/model.md §12).
    Rigid,
}

impl From<Plant> for PlantKind {
    fn from(p: Plant) -> PlantKind {
        match p {
            Plant::Slip => PlantKind::Slip,
            Plant::Rigid => PlantKind::Rigid,
        }
    }
}

/// The methods of `--jacobian`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Jacobian {
    /// Central differences of the map (six evaluations), the paper's method.
    Fd,
    /// The variational equations with saltation at every event, exact up
    /// to the integration tolerance (the SLIP only).
    Exact,
}

/// `--jacobian fd|exact`: how the S2S Jacobians are computed.
#[derive(Args)]
pub(crate) struct JacobianArg {
    /// How A, B, K, Bz and J are computed: fd (central differences) or
    /// exact (variational equations, the SLIP only).
    #[arg(long = "jacobian", value_enum, default_value_t = Jacobian::Fd)]
    jacobian: Jacobian,
}

impl JacobianArg {
    /// The method chosen, refused for a plant without an exact Jacobian.
    pub(crate) fn method(&self, plant: PlantKind) -> Result<JacobianMethod, Failure> {
        let method = match self.jacobian {
            Jacobian::Fd => JacobianMethod::Fd,
            Jacobian::Exact => JacobianMethod::Exact,
        };
        if method == JacobianMethod::Exact && !s2s::has_exact(plant) {
            return Err(Failure::Input(format!(
                "--jacobian exact integrates the SLIP's variational equations; the {plant} plant \
                 has no exact Jacobian: use --jacobian fd, or --plant slip"
            )));
        }
        Ok(method)
    }
}

/// The stance attitudes of `--stance-attitude`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Stance {
    /// No differential thrust while the foot is down: the body pivots
    /// freely about it (the default, docs/model.md §12).
    Free,
    /// The attitude loop keeps tracking the leg's angle in stance.
    Track,
}

/// `--plant slip|rigid` and the rigid plant's `--stance-attitude`.
#[derive(Args)]
pub(crate) struct PlantArg {
    /// The plant: the SLIP, or the rigid-body model with its attitude loop.
    #[arg(long = "plant", value_enum, default_value_t = Plant::Slip)]
    plant: Plant,
    /// The rigid plant's attitude in stance (the `stance_attitude` key).
    #[arg(long = "stance-attitude", value_enum, value_name = "MODE")]
    stance: Option<Stance>,
}

impl PlantArg {
    /// The plant chosen.
    pub(crate) fn kind(&self) -> PlantKind {
        self.plant.into()
    }

    /// The parameters of `args` with `--stance-attitude` applied (refused
    /// for the SLIP, which has no attitude of its own).
    pub(crate) fn params(&self, args: &ParamArgs) -> Result<Params, Failure> {
        let mut p = params(args)?;
        if let Some(stance) = self.stance {
            if self.plant != Plant::Rigid {
                return Err(Failure::Input(
                    "--stance-attitude is the rigid plant's: add --plant rigid".into(),
                ));
            }
            p.stance_attitude = match stance {
                Stance::Free => StanceAttitude::Free,
                Stance::Track => StanceAttitude::Track,
            };
        }
        Ok(p)
    }
}

/// The parameters the flags give: the pogox values, then the file, then
/// `--method`, then each `--set`.
pub(crate) fn params(args: &ParamArgs) -> Result<Params, Failure> {
    let method = args.method.map(|m| format!("method={}", Method::from(m)));
    let sets: Vec<String> = method
        .into_iter()
        .chain(args.sets.iter().cloned())
        .collect();
    Ok(Params::resolve(args.params.as_deref(), &sets)?)
}

/// `value` of the option `--name` if it is finite.
pub(crate) fn finite(name: &str, value: f64) -> Result<f64, Failure> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Failure::Input(format!(
            "--{name} must be a finite number, got {value}"
        )))
    }
}

/// The most worker threads a command may be given (`--threads`): far
/// above the cores of any machine the tool runs on, low enough that a
/// mistyped count cannot tie the machine up starting threads.
pub(crate) const MAX_THREADS: usize = 1024;

/// The worker threads of `--threads`: the count given, from 1 to
/// [`MAX_THREADS`], or all cores (at most [`MAX_THREADS`]) without it.
pub(crate) fn threads(given: Option<usize>) -> Result<usize, Failure> {
    match given {
        Some(n) if (1..=MAX_THREADS).contains(&n) => Ok(n),
        Some(n) => Err(Failure::Input(format!(
            "--threads must be from 1 to {MAX_THREADS}, got {n}"
        ))),
        None => Ok(std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(MAX_THREADS)),
    }
}

/// Checks that a plot can be drawn to `path` (a known extension), before
/// any work.
pub(crate) fn plot_format(path: &Path) -> Result<(), Failure> {
    Format::from_path(path)?;
    Ok(())
}

/// The files of a gain table written under `flag` at `out`: the CSV, its
/// sidecar, their temporary files and, for a run of `slipsearch table`
/// (`journal`), the journal that lets it resume.
pub(crate) fn table_output(files: &mut Files, flag: &str, out: &Path, journal: bool) {
    files.output(flag, out);
    files.derived_atomic_output(flag, out, "sidecar", &sidecar_path(out));
    files.derived_output(flag, out, "lock", &lock_path(out));
    if journal {
        let journal = journal_path(out);
        let mut tmp = journal.as_os_str().to_owned();
        tmp.push(".tmp");
        files.derived_output(flag, out, "journal", &journal);
        files.derived_output(flag, out, "temporary journal", Path::new(&tmp));
    }
}

/// A gain table read from `path` given by `flag`, with the sidecar beside
/// it that is read too.
pub(crate) fn table_input(files: &mut Files, flag: &str, path: &Path) {
    files.input(flag, path);
    files.derived_input(flag, path, "sidecar", &sidecar_path(path));
}

impl ParamArgs {
    /// The parameter file, if any, as an input of `files`.
    pub(crate) fn inputs(&self, files: &mut Files) {
        if let Some(path) = &self.params {
            files.input("--params", path);
        }
    }
}
