//! Scenario text → parse and resolve (`uwllf::scenario::parse`): an error, never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    // A base directory that does not exist: relative paths in the scenario (phase tables) fail
    // to read instead of picking up whatever lies in the fuzzer's working directory.
    let _ = uwllf::scenario::parse(text, "fuzz.toml", Path::new("/nonexistent/uwllf-fuzz"));
});
