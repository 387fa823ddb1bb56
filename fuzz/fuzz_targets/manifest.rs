//! Bytes → the lab's manifest reader (`uwllf_lab::manifest::parse`): an error, never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = uwllf_lab::manifest::parse(Path::new("fuzz/manifest.csv"), data);
});
