//! The one check of a Monte Carlo path count (docs/model.md §4–6, §9): at least 2, since a
//! standard error needs two, and at most a cap, each front naming its own argument
//! (`--samples`, `--paths`, `samples`) in the message.

use crate::error::{Error, Result};

/// The fewest paths a run can estimate a standard error from.
pub const MIN_PATHS: u64 = 2;

/// Refuses fewer than [`MIN_PATHS`]: `name` is the argument as the front calls it, `per` what
/// one count covers (`per range and run`, `a region`, `a pixel`, `a run`).
pub fn check_at_least_two(name: &str, per: &str, paths: u64) -> Result<()> {
    if paths < MIN_PATHS {
        return Err(Error::InvalidOption(format!(
            "{name} must be at least {MIN_PATHS} paths {per} (a standard error needs two), got {paths} paths"
        )));
    }
    Ok(())
}

/// [`check_at_least_two`], and refuses more than `max` paths `per`.
pub fn check_paths(name: &str, per: &str, paths: u64, max: u64) -> Result<()> {
    check_at_least_two(name, per, paths)?;
    if paths > max {
        return Err(Error::InvalidOption(format!(
            "{name} {paths} is more than the limit of {max} paths {per}"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_path_is_refused_naming_the_argument_and_the_cap_holds() {
        let e = check_paths("--paths", "a region", 1, 10).unwrap_err().to_string();
        assert_eq!(e, "--paths must be at least 2 paths a region (a standard error needs two), got 1 paths");
        let e = check_paths("samples", "a run", 11, 10).unwrap_err().to_string();
        assert_eq!(e, "samples 11 is more than the limit of 10 paths a run");
        check_paths("--samples", "a run", 2, 10).unwrap();
        check_paths("--samples", "a run", 10, 10).unwrap();
        assert!(check_at_least_two("--samples", "a pixel", 0).is_err());
    }
}
