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

/// The scenario of `common`, with `--spread` applied, and its model.
pub(crate) fn load(common: &Common) -> anyhow::Result<(Loaded, uwllf_model::Model)> {
    load_with(common.scenario.as_deref(), common.spread, common.scattering)
}

/// [`load`] with the model in the pool of `pool` (the walls of the multiple-scattering model).
pub(crate) fn load_in_pool(
    common: &Common,
    pool: &crate::args::PoolArgs,
) -> anyhow::Result<(Loaded, uwllf_model::Model)> {
    let (mut loaded, model) = load(common)?;
    let Some(pool) = pool.pool(&loaded.resolved.scene)? else { return Ok((loaded, model)) };
    loaded.resolved.options.pool = Some(pool);
    let model = loaded
        .resolved
        .model()
        .with_context(|| format!("preparing the model of {} in the pool", loaded.origin))?;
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
    let model =
        loaded.resolved.model().with_context(|| format!("preparing the model of {}", loaded.origin))?;
    Ok((loaded, model))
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
