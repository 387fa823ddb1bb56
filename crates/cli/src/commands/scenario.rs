//! `uwllf scenario show|check`.

use std::process::ExitCode;

use crate::args::ScenarioCommand;
use crate::output;
use crate::scenario::{self as sc};

pub fn run(c: &ScenarioCommand) -> anyhow::Result<ExitCode> {
    match c {
        ScenarioCommand::Show { scenario } => {
            let loaded = sc::load(scenario.as_deref())?;
            let mut body = sc::to_toml(&loaded.resolved.filled);
            if loaded.resolved.filled.water.visibility_m.is_some() {
                body = note_visibility(&body, loaded.resolved.scene.water.c_per_m());
            }
            let text = format!(
                "# {} — resolved by uwllf {}, every default filled in\n{body}",
                loaded.origin,
                env!("CARGO_PKG_VERSION"),
            );
            output::emit(&text, None)?;
        }
        ScenarioCommand::Check { file } => {
            let loaded = sc::load(Some(file))?;
            let s = &loaded.resolved.scene;
            output::emit(
                &format!(
                    "{}: valid — `{}`, {} source(s), c = {} /m, target at {} m\n",
                    loaded.origin,
                    loaded.resolved.name,
                    s.sources.len(),
                    output::num(s.water.c_per_m()),
                    output::num(s.target.range_m())
                ),
                None,
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes the `c` that `water.visibility_m` resolves to beside it, as a comment: the file
/// keeps the user's visibility (and stays valid), and the reader sees the `c` the model uses
/// (docs/model.md §1: `c = 3.912 / visibility_m`).
fn note_visibility(toml_text: &str, c_per_m: f64) -> String {
    let mut doc: toml_edit::DocumentMut = toml_text.parse().expect("a serialised scenario parses");
    if let Some(v) =
        doc.get_mut("water").and_then(|w| w.get_mut("visibility_m")).and_then(|i| i.as_value_mut())
    {
        let k = uwllf_optics::units::SECCHI_CONSTANT;
        v.decor_mut().set_suffix(format!("  # c = {k} / visibility_m = {c_per_m} 1/m"));
    }
    doc.to_string()
}
