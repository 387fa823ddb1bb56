//! The library behind the `uwllf` binary (`src/main.rs` is a thin `fn main` over it). It is a
//! library so that the fuzz targets (`fuzz/`) can call the scenario parser and resolver
//! ([`scenario::parse`]); it is not a stable API.

// The modules were the binary's private ones; they are public so the binary (and the fuzz
// targets) reach them, not documented item by item as the library crates are.
#![allow(missing_docs)]

pub mod args;
pub mod commands;
pub mod output;
pub mod progress;
pub mod record;
pub mod scenario;
// The run directories are the workflow crate's; the commands reach them by their old paths.
pub use uwllf_workflow::{lock, resume, staging};
// The figures the reports share are the workflow crate's (beside the design report's).
pub use uwllf_workflow::{figures, layered};
