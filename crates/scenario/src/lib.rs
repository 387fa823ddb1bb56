//! Scenario files (docs/scenario.md): the format ([`file`](mod@file)), their resolution into the
//! library's types ([`resolve`]), and errors that name the file, line, key, value and unit
//! ([`error`]).
//!
//! Changes to a scenario (a command-line flag, a Python keyword) are applied to the file
//! before it is resolved ([`Edit`], [`load_edited`]), so there is one validation path and the
//! filled-in file is the one that ran. Nothing here prints: what is allowed but likely a
//! mistake comes back as [`Loaded::warnings`].
#![deny(missing_docs)]

pub mod error;
pub mod file;
pub mod provenance;
pub mod resolve;

use std::path::Path;

pub use error::ScenarioError;
pub use file::ScenarioFile;
pub use resolve::Resolved;

/// The embedded default scenario: the paper's design case (Table 2, Eq. 8–9).
pub const DEFAULT_SCENARIO: &str = include_str!("../../../scenarios/default.toml");

/// Name shown for the embedded default.
pub const DEFAULT_ORIGIN: &str = "embedded default scenario";

/// A resolved scenario and where it came from.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The path, or [`DEFAULT_ORIGIN`].
    pub origin: String,
    /// The resolved scenario.
    pub resolved: Resolved,
}

/// Loads the scenario at `path`, or the embedded default without one.
pub fn load(path: Option<&Path>) -> Result<Loaded, ScenarioError> {
    load_edited(path, &Edit::default())
}

/// Command-line flags that stand for scenario keys, applied to the file before it is
/// resolved, so that they are checked as the keys are, with the keys' messages.
#[derive(Default)]
pub struct Edit<'a> {
    /// Sets the keys in the file as read.
    pub apply: Option<&'a dyn Fn(&mut ScenarioFile)>,
    /// `(key, flag)`: an error at `key` (`water.c_per_m`) names `flag` (`--c-per-m`,
    /// `with_water(c_per_m=…)`), not a line of the file.
    pub flags: Vec<(&'a str, &'a str)>,
}

/// [`load`], with `edit` applied to the file before it is resolved.
pub fn load_edited(path: Option<&Path>, edit: &Edit) -> Result<Loaded, ScenarioError> {
    match path {
        None => parse_edited(DEFAULT_SCENARIO, DEFAULT_ORIGIN, Path::new("."), edit),
        Some(p) => {
            let origin = p.display().to_string();
            let text = std::fs::read_to_string(p).map_err(|e| ScenarioError::unreadable(&origin, e))?;
            let base = p.parent().unwrap_or(Path::new("."));
            parse_edited(&text, &origin, base, edit)
        }
    }
}

impl Loaded {
    /// The [`fingerprint`] of the resolved scenario, every default filled in.
    pub fn fingerprint(&self) -> String {
        fingerprint(&to_toml(&self.resolved.filled))
    }

    /// The resolved scenario's warnings as lines naming the origin and the key
    /// (`scenario.toml: sources[0].position_m: …`), each message cut to a printable length.
    pub fn warnings(&self) -> Vec<String> {
        self.resolved
            .warnings
            .iter()
            .map(|(key, message)| {
                format!("{}: {key}: {}", self.origin, error::printable(message, MESSAGE_CHARS))
            })
            .collect()
    }
}

/// Most characters of a message about a scenario (a quoted value is cut short).
const MESSAGE_CHARS: usize = 600;

/// Parses and resolves scenario `text`; `origin` names it in errors, `base_dir` anchors
/// relative paths inside it.
pub fn parse(text: &str, origin: &str, base_dir: &Path) -> Result<Loaded, ScenarioError> {
    parse_edited(text, origin, base_dir, &Edit::default())
}

/// [`parse`], with `edit` applied to the file before it is resolved.
pub fn parse_edited(text: &str, origin: &str, base_dir: &Path, edit: &Edit) -> Result<Loaded, ScenarioError> {
    let origin_text = error::printable(origin, MESSAGE_CHARS);
    let mut file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError {
        origin: origin_text.clone(),
        line: e.span().map(|s| error::line_of(text, s.start)),
        key: e.span().and_then(|s| error::key_at(text, s.start)).map(|k| error::printable(&k, MESSAGE_CHARS)),
        message: error::printable(e.message().trim(), MESSAGE_CHARS),
        value: None,
        unit: None,
    })?;
    if let Some(apply) = edit.apply {
        apply(&mut file);
    }
    let resolved = resolve::resolve(&file, base_dir).map_err(|e| {
        let key = e.key.to_string();
        // The key itself or a part of it (`water.phase[1]`, `water.phase.water`).
        let under =
            |k: &str| key.strip_prefix(k).is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']));
        let flag = edit.flags.iter().find(|(k, _)| under(k)).map(|(_, f)| *f);
        ScenarioError {
            origin: origin_text.clone(),
            line: if flag.is_some() { None } else { error::locate(text, &e.key) },
            key: (!e.key.0.is_empty()).then(|| match flag {
                Some(f) => format!("{key} (set by {f})"),
                None => key.clone(),
            }),
            message: error::printable(&e.message, MESSAGE_CHARS),
            value: e.value.map(|v| error::printable(&v, MESSAGE_CHARS)),
            unit: e.unit,
        }
    })?;
    Ok(Loaded { origin: origin.to_string(), resolved })
}

/// The filled-in scenario as TOML, a valid file a user can edit.
pub fn to_toml(file: &ScenarioFile) -> String {
    toml::to_string(file).expect("a scenario file always serialises")
}

/// A fingerprint of a scenario's text that every uwllf computes alike (FNV-1a, 64 bits, as 16
/// hex digits): of [`to_toml`]'s filled-in file, it tells whether two runs used the same
/// scenario, whatever file or defaults gave it.
pub fn fingerprint(text: &str) -> String {
    let h =
        text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fuzz_crash_toml_edit_prefix_is_an_error() {
        // Found by `fuzz/` (scenario target): toml_edit's parser, asked for the key of the
        // syntax error, panicked with "setting a key should set a prefix".
        let text = format!("#\na = {{{}\nti }}\n[n", ".".repeat(80));
        let err = parse(&text, "fuzz.toml", Path::new(".")).unwrap_err();
        assert_eq!(err.line, Some(3), "{err}");
    }

    #[test]
    fn errors_name_the_value_and_its_unit_as_fields() {
        // A binding (Python's `ScenarioError.value`, `.unit`) reads them without parsing the
        // message; the message still says the same.
        let cases = [
            ("c_per_m = 1.3725490196078431", "c_per_m = -1.5", "water.c_per_m", Some(("-1.5", "1/m"))),
            ("albedo = 0.8328767123287671", "albedo = 1.5", "water.albedo", Some(("1.5", "1"))),
            (
                "divergence_rad = 0.14",
                "divergence_rad = 4.0",
                "sources[0].divergence_rad",
                Some(("4", "rad")),
            ),
            ("intensity_cd = 2.24e5", "intensity_cd = nan", "sources[0].intensity_cd", Some(("NaN", "cd"))),
            ("level = \"RDLF\"", "level = \"XYZ\"", "sources[0].level", Some(("XYZ", "1"))),
            (
                "position_m = [1.35, 0.0, 0.0]",
                "position_m = [1.35, 0.0, 5e3]",
                "sources[0].position_m",
                Some(("(1.35, 0, 5000)", "m")),
            ),
            ("unit_intensity_cd = 3.28e4", "unit_intensity_cd = -1.0", "design", Some(("-1", "cd"))),
            ("[target]", "[target]\nbogus = 1", "target", None),
        ];
        for (from, to, key, given) in cases {
            assert!(DEFAULT_SCENARIO.contains(from), "{from}");
            let text = DEFAULT_SCENARIO.replacen(from, to, 1);
            let e = parse(&text, "t.toml", Path::new(".")).unwrap_err();
            assert!(e.key.as_deref().is_some_and(|k| k.starts_with(key)), "{to}: {e}");
            let got = e.value.as_deref().zip(e.unit);
            assert_eq!(got, given, "{to}: {e}");
            if let Some((value, _)) = given {
                assert!(e.message.contains(value), "{to}: {e}");
            }
        }
    }

    #[test]
    fn embedded_default_is_the_papers_design_case() {
        // The file and the library's `paper::design_case` describe one rig (Table 2, Eq. 8–9).
        // Scenario files default to the multiple-scattering model; the library's default
        // options are the paper's (docs/multiple-scattering.md §1).
        let loaded = load(None).unwrap();
        let file = loaded.resolved.model().unwrap().evaluate_range(5.10).unwrap();
        let options = uwllf_model::ModelOptions {
            scattering: uwllf_model::Scattering::Multiple,
            ..uwllf_model::ModelOptions::default()
        };
        let lib = uwllf_model::Model::new(uwllf_optics::paper::design_case(), options)
            .unwrap()
            .evaluate_range(5.10)
            .unwrap();
        assert!((file.e_rsum_lx() / lib.e_rsum_lx() - 1.0).abs() < 1e-12);
        assert!((file.contrast.unwrap() - lib.contrast.unwrap()).abs() < 1e-12);
        assert_eq!(loaded.resolved.options, options);
    }
}
