//! One module a command; each returns the process exit code.

pub(crate) mod analyze;
mod compare;
mod curves;
pub(crate) mod design;
mod detect;
mod experiment;
mod field;
mod fov;
mod model;
mod montecarlo;
mod render;
mod scenario;
mod shell;
mod suite;
mod transport;
pub(crate) mod validate;

use std::process::ExitCode;

use anyhow::Context;

use crate::args::{Cli, Command, Common, ScatteringArg, SpreadArg};
use crate::record::Provenance;
use crate::scenario::{self as sc, Loaded};

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Model(a) => model::run(&a),
        Command::Detect(a) => detect::run(&a),
        Command::Design(a) => design::run(&a),
        Command::Field(a) => field::run(&a),
        Command::Render(a) => render::run(&a),
        Command::Montecarlo(a) => montecarlo::run(&a),
        Command::Validate(a) => validate::run(&a),
        Command::Experiment(c) => experiment::run(&c),
        Command::Fov(a) => fov::run(&a),
        Command::Scenario(c) => scenario::run(&c),
        Command::Completions { shell } => shell::completions(shell),
        Command::Manpage => shell::manpage(),
    }
}

/// The scenario of `common`, with `--spread` and `--scattering` applied, and its model in the
/// pool of `pool`, if any (the walls of the multiple-scattering model).
pub(crate) fn load_in_pool(
    common: &Common,
    pool: &crate::args::PoolArgs,
) -> anyhow::Result<(Loaded, uwllf_model::Model)> {
    let mut loaded =
        scenario_with(common.scenario.as_deref(), &sc::Edit::default(), common.spread, common.scattering)?;
    loaded.resolved.options.pool = pool.pool(&loaded.resolved.scene)?;
    let model = model_of(&loaded)?;
    Ok((loaded, model))
}

/// The scenario at `path` (or the default), with `spread` and `scattering` applied, and its
/// model.
pub(crate) fn load_with(
    path: Option<&std::path::Path>,
    spread: Option<SpreadArg>,
    scattering: Option<ScatteringArg>,
) -> anyhow::Result<(Loaded, uwllf_model::Model)> {
    load_edited(path, &sc::Edit::default(), spread, scattering)
}

/// [`load_with`], with the flags of `edit` set in the file before it is resolved.
pub(crate) fn load_edited(
    path: Option<&std::path::Path>,
    edit: &sc::Edit,
    spread: Option<SpreadArg>,
    scattering: Option<ScatteringArg>,
) -> anyhow::Result<(Loaded, uwllf_model::Model)> {
    let loaded = scenario_with(path, edit, spread, scattering)?;
    let model = model_of(&loaded)?;
    Ok((loaded, model))
}

/// The scenario at `path` (or the default) with the flags of `edit` set in the file before it
/// is resolved, and `spread` and `scattering` applied; its model not yet built.
fn scenario_with(
    path: Option<&std::path::Path>,
    edit: &sc::Edit,
    spread: Option<SpreadArg>,
    scattering: Option<ScatteringArg>,
) -> anyhow::Result<Loaded> {
    let mut loaded = sc::load_edited(path, edit)?;
    if let Some(m) = scattering {
        loaded.resolved.options.scattering = m.model();
        loaded.resolved.filled.model.scattering = Some(m.model().name().into());
    }
    if spread.is_some() && loaded.resolved.options.scattering == uwllf_model::Scattering::Multiple {
        eprintln!(
            "warning: --spread applies to the duntley model only; the multiple-scattering model ignores it"
        );
    }
    if let Some(s) = spread {
        loaded.resolved.options.spread = match s {
            SpreadArg::Hemisphere => uwllf_model::Spread::Hemisphere,
            SpreadArg::Cone => uwllf_model::Spread::Cone,
        };
        loaded.resolved.filled.model.spread = Some(loaded.resolved.options.spread.name().into());
    }
    Ok(loaded)
}

/// The model of `loaded`.
fn model_of(loaded: &Loaded) -> anyhow::Result<uwllf_model::Model> {
    loaded.resolved.model().with_context(|| format!("preparing the model of {}", loaded.origin))
}

/// Provenance of a result from `loaded`.
pub(crate) fn provenance(loaded: &Loaded) -> Provenance<'_> {
    loaded.provenance()
}

/// Prints the model's warnings to stderr for people reading a table (JSON and CSV carry
/// them in the data).
pub(crate) fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
