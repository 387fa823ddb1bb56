use std::process::ExitCode;
pub fn run(_a: &crate::args::ValidateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("validate: in progress")
}
