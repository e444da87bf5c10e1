//! Library errors in the command line's words. The library's message is
//! the body and names each quantity in words; here the option that gives
//! the quantity goes in front, and advice that names commands or options
//! goes behind. The one table from quantity to option is here (the grid
//! axes are named by their options where they are parsed).

use slipsearch::analysis::canonical::CanonicalError;
use slipsearch::analysis::cot::{CotError, CotField};
use slipsearch::analysis::design::DesignError;
use slipsearch::analysis::identify::IdentifyError;
use slipsearch::controller::{ConfigError, GainsError};
use slipsearch::io::{PathError, WriteError};
use slipsearch::model::map::MapError;
use slipsearch::params::ParamError;
use slipsearch::plot::PlotError;
use slipsearch::rigid::airframe::BoundsError;
use slipsearch::rigid::RigidParamError;
use slipsearch::robust::{BasinError, PushError};
use slipsearch::sim::{ScenarioError, ScenarioField};
use slipsearch::solve::continuation::{ContinuationError, ParamKeyError};
use slipsearch::solve::orbit::OrbitError;
use slipsearch::table::batch::TableWriteError;
use slipsearch::table::grid::GridError;
use slipsearch::table::load::TableError;
use slipsearch::table::sidecar::SidecarError;

/// A library error as the command line says it.
pub(crate) trait Message: std::fmt::Display {
    /// What follows the library's message: advice that names commands or
    /// options; nothing by default.
    fn advice(&self) -> &'static str {
        ""
    }

    /// The message with the options and advice added; the library's own
    /// when there is nothing to add.
    fn message(&self) -> String {
        format!("{self}{}", self.advice())
    }
}

impl Message for CanonicalError {}
impl Message for ConfigError {}
impl Message for ContinuationError {}
impl Message for ParamKeyError {}
impl Message for GainsError {}
impl Message for MapError {}
impl Message for PathError {}
impl Message for PlotError {}
impl Message for SidecarError {}
impl Message for TableError {}
impl Message for WriteError {}

impl Message for RigidParamError {
    fn advice(&self) -> &'static str {
        " (the rigid model is built on the parameters of --params and --set)"
    }
}

/// The option (or, for what no option sets, the words) a scenario
/// quantity is given by.
fn scenario_option(field: ScenarioField) -> &'static str {
    match field {
        ScenarioField::Duration => "--duration",
        ScenarioField::Target => "target",
        ScenarioField::Start => "start",
        ScenarioField::Push => "--push",
        ScenarioField::Retarget => "--retarget",
        ScenarioField::Lag => "--lag",
        ScenarioField::LagModel => "--lag-model",
        ScenarioField::Noise => "--noise",
        ScenarioField::Step => "--step",
        ScenarioField::Dimension => "--dim",
        ScenarioField::Height => "--z0 (default --height)",
        // Only the rigid plant has parameters of its own.
        ScenarioField::Plant => "--plant rigid",
    }
}

/// The option (or the words) a quantity of `slipsearch cot` is given by.
fn cot_option(field: CotField) -> &'static str {
    match field {
        CotField::Height => "--height",
        CotField::Velocity => "--vel",
        CotField::Duration => "--duration",
        CotField::Twr => "--twr",
        CotField::FlightController => "flight controller",
    }
}

/// The option of `slipsearch design` a design field (a parameter key or
/// an input) comes from; `parameters` for the keys no option sets.
fn design_option(field: &str) -> &'static str {
    match field {
        "m" | "mass" => "--mass",
        "f_lo" => "--f-lo",
        "height" => "--height",
        "heights" => "--heights",
        "masses" => "--masses",
        "stiffness" => "--stiffness",
        _ => "parameters",
    }
}

/// The option of `slipsearch thrust-bounds` an airframe field or moment
/// comes from: its name with dashes.
fn airframe_option(field: &str) -> String {
    format!("--{}", field.replace('_', "-"))
}

impl Message for GridError {
    fn advice(&self) -> &'static str {
        match self {
            GridError::TooLarge { .. } => ": pass --force if you mean it, or coarsen the grid",
            _ => "",
        }
    }
}

impl Message for ScenarioError {
    fn message(&self) -> String {
        let Some(field) = self.field() else {
            return self.to_string();
        };
        let advice = match self {
            ScenarioError::Lateral => "; use --dim 3",
            ScenarioError::TooManyTicks { recorded, .. } => {
                if *recorded {
                    " (--out, --plot); shorten the run or lower the rate"
                } else {
                    "; shorten the run or lower the rate"
                }
            }
            _ => "",
        };
        format!("{}: {}{advice}", scenario_option(field), self.detail())
    }
}

impl Message for CotError {
    fn message(&self) -> String {
        match self {
            CotError::Invalid { field, why } => format!("{}: {why}", cot_option(*field)),
            CotError::Scenario(e) => e.message(),
            CotError::Params { .. } => self.to_string(),
        }
    }
}

impl Message for DesignError {
    fn message(&self) -> String {
        let option = match self {
            DesignError::Invalid { field, .. } => design_option(field),
            DesignError::ApexBelowTouchdown { .. } => "--height",
            _ => return self.to_string(),
        };
        format!("{option}: {self}")
    }
}

impl Message for BoundsError {
    fn message(&self) -> String {
        match self {
            BoundsError::Invalid { field, .. } => format!("{}: {self}", airframe_option(field)),
            _ => self.to_string(),
        }
    }
}

impl Message for IdentifyError {
    fn advice(&self) -> &'static str {
        match self {
            IdentifyError::MissingColumn { .. } => ", as `slipsearch sim --steps FILE` writes them",
            IdentifyError::ConstantInput { .. } => " (e.g. slipsearch sim --retarget)",
            IdentifyError::ConstantVelocity { .. } => " (pushes, --retarget)",
            IdentifyError::Collinear { .. } => " (slipsearch sim --retarget)",
            _ => "",
        }
    }
}

impl Message for TableWriteError {
    fn advice(&self) -> &'static str {
        match self {
            TableWriteError::NotAShare { .. } => ": it was not made with --shard I/N",
            TableWriteError::OtherRun { .. } | TableWriteError::OtherPlant { .. } => {
                " without --resume"
            }
            TableWriteError::Plant(e) => e.advice(),
            TableWriteError::Busy { .. } => " (--out)",
            _ => "",
        }
    }
}

impl Message for BasinError {
    fn message(&self) -> String {
        match self {
            BasinError::Scenario(e) => e.message(),
            BasinError::Files(e) => e.message(),
        }
    }
}

impl Message for PushError {
    fn message(&self) -> String {
        match self {
            PushError::Scenario(e) => e.message(),
            _ => self.to_string(),
        }
    }
}

impl Message for ParamError {
    fn message(&self) -> String {
        match self {
            ParamError::MalformedSet { .. } => format!("malformed --set {self}, e.g. --set k=6000"),
            _ => self.to_string(),
        }
    }
}

impl Message for OrbitError {
    fn advice(&self) -> &'static str {
        match self {
            OrbitError::Conservative => "; use `slipsearch map` for the canonical SLIP",
            _ => "",
        }
    }
}
