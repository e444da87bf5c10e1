//! `slipsearch params`: the effective parameters as a parameter file.

use crate::cli::{params, ParamArgs};
use crate::failure::Failure;
use crate::stdout::emit;
use clap::Args;
use std::process::ExitCode;

/// The options of `slipsearch params`.
#[derive(Args)]
pub(crate) struct ParamsArgs {
    #[command(flatten)]
    model: ParamArgs,
}

/// Runs the command: prints the TOML that `--params` reads.
pub(crate) fn run(args: ParamsArgs) -> Result<ExitCode, Failure> {
    emit(&params(&args.model)?.to_toml())?;
    Ok(ExitCode::SUCCESS)
}
