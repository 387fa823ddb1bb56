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
    /// The project's model of multiple scattering: each lamp's light field summed from a
    /// pencil beam's, tabulated once per water by photon transport; the path luminance by the
    /// transfer equation along the line of sight; the target's return by where the camera's
    /// ray first meets the target (docs/multiple-scattering.md).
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
