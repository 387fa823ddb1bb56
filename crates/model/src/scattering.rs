//! Which scattering model the analytic model computes with (docs/multiple-scattering.md §1).

use std::fmt;
use std::str::FromStr;

/// The scattering model: the paper's Duntley fits, or the project's multiple-scattering model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scattering {
    /// The paper's model: Duntley's beam-spread formula and Eq. 3–7 as printed
    /// (docs/model.md §4–6). Its `Spread` option applies.
    #[default]
    Duntley,
    /// The project's model of multiple scattering: the beam spread by forward scattering in
    /// the small-angle approximation, wide-angle light scattered out of it, and the return
    /// paths blurred the same way (docs/multiple-scattering.md).
    Multiple,
}

impl Scattering {
    /// Every model, in the order reports list them.
    pub const ALL: [Scattering; 2] = [Scattering::Duntley, Scattering::Multiple];

    /// The name used in scenario files, flags and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Scattering::Duntley => "duntley",
            Scattering::Multiple => "multiple",
        }
    }
}

impl fmt::Display for Scattering {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scattering {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scattering::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown scattering model {s:?} (expected \"duntley\" or \"multiple\")"))
    }
}
