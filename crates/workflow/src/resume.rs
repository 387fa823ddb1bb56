//! Resuming a run directory (`experiment simulate`, `experiment analyze`) only with the options
//! that made it: the options that shape the outputs are recorded in the directory when a run
//! starts, and a rerun whose options differ is refused (exit 2, naming each option with its
//! recorded and its new value) or, with `--force`, starts over.

use std::path::Path;

use crate::error::{Error, Result};

/// The file in a run directory that records the options of its run: JSON
/// `{"uwllf_version": …, "command": …, "options": {"--seed": "1", …}}`.
pub const OPTIONS_FILE: &str = ".uwllf-options.json";

/// What a run directory holds, compared with this run's options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resume {
    /// The recorded options are this run's: what is complete may be kept.
    Same,
    /// Nothing is recorded (a new directory, or one an older uwllf wrote), or the options
    /// differ and `--force` was given: start over.
    StartOver,
}

/// Compares `options` (`(flag, value)`, the values as a user would type them) with those
/// recorded in `dir`, and records `options` there for this run. Differences are refused
/// without `force`: the message names every option that changed, with both values.
pub fn check_and_record(
    dir: &Path,
    command: &str,
    options: &[(&str, String)],
    force: bool,
) -> Result<Resume> {
    let resume = match differences(dir, options) {
        None => Resume::StartOver,
        Some(changed) => match (changed.is_empty(), force) {
            (true, _) => Resume::Same,
            (false, true) => Resume::StartOver,
            (false, false) => return Err(refusal(dir, command, &changed)),
        },
    };
    let path = dir.join(OPTIONS_FILE);
    let options: serde_json::Map<String, serde_json::Value> =
        options.iter().map(|(k, v)| (k.to_string(), serde_json::Value::String(v.clone()))).collect();
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "command": command,
        "options": options,
    }))
    .expect("JSON of strings")
        + "\n";
    crate::error::write_atomic(&path, text.as_bytes())?;
    Ok(resume)
}

/// Refuses `dir` unless it records exactly `options` (a worker of a run that another process
/// started checks this before it writes into the run); records nothing.
pub fn check_recorded(dir: &Path, command: &str, options: &[(&str, String)]) -> Result<()> {
    match differences(dir, options) {
        Some(changed) if changed.is_empty() => Ok(()),
        Some(changed) => Err(refusal(dir, command, &changed)),
        None => Err(Error::OutputDir(format!(
            "{} records no options of `uwllf {command}` ({OPTIONS_FILE}): open the run first",
            dir.display()
        ))),
    }
}

/// Each option of `options` whose recorded value in `dir` differs, in words; `None` where
/// `dir` records no options.
fn differences(dir: &Path, options: &[(&str, String)]) -> Option<Vec<String>> {
    let recorded: serde_json::Value =
        std::fs::read_to_string(dir.join(OPTIONS_FILE)).ok().and_then(|t| serde_json::from_str(&t).ok())?;
    let old = recorded.get("options")?.as_object()?;
    let mut changed = Vec::new();
    for (flag, new) in options {
        let was = old.get(*flag).and_then(|v| v.as_str());
        if was != Some(new.as_str()) {
            changed.push(format!("{flag} was {} and is now {new}", was.unwrap_or("not recorded")));
        }
    }
    Some(changed)
}

fn refusal(dir: &Path, command: &str, changed: &[String]) -> Error {
    Error::OutputDir(format!(
        "{} holds a run of `uwllf {command}` with other options: {}; resuming would mix \
         the two. Rerun with the run's options to resume it, or pass --force to start over",
        dir.display(),
        changed.join("; ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_recorded_compared_and_forced() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let a = [("--seed", "1".to_string()), ("--resolution", "40x30".to_string())];
        assert_eq!(check_and_record(d, "x", &a, false).unwrap(), Resume::StartOver);
        assert_eq!(check_and_record(d, "x", &a, false).unwrap(), Resume::Same);
        let b = [("--seed", "2".to_string()), ("--resolution", "40x30".to_string())];
        let e = check_and_record(d, "x", &b, false).unwrap_err().to_string();
        assert!(e.contains("--seed was 1 and is now 2") && e.contains("--force"), "{e}");
        assert!(!e.contains("--resolution"), "{e}");
        assert_eq!(check_and_record(d, "x", &b, true).unwrap(), Resume::StartOver);
        assert_eq!(check_and_record(d, "x", &b, false).unwrap(), Resume::Same);
    }
}
