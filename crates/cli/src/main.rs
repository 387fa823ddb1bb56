//! `uwllf`: design and check underwater electro-optic detection systems with the layered
//! light field of Sun et al. (IEEE Access 2018).
//!
//! Exit codes: 0 success; 1 the run worked but a requirement failed; 2 bad input or a
//! runtime error. Results go to stdout, messages to stderr.

use std::process::ExitCode;

use clap::Parser;
use uwllf::{args, commands, progress};

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    progress::set_verbosity(cli.quiet, cli.verbose);
    let start = std::time::Instant::now();
    if cli.verbose {
        let line: Vec<String> = std::env::args().map(|a| format!("{a:?}")).collect();
        eprintln!("uwllf {}: {}", env!("CARGO_PKG_VERSION"), line.join(" "));
    }
    let code = match commands::run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    };
    if progress::verbose() {
        eprintln!("uwllf: finished in {:.2} s ({code:?})", start.elapsed().as_secs_f64());
    }
    code
}
