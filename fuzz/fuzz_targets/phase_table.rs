//! Text → a tabulated phase function (`Tabulated::parse`): an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use uwllf_optics::phase::Tabulated;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    // The second column, and a named one (as `[water] phase_column` asks for it).
    let _ = Tabulated::parse("fuzz", text, None);
    let _ = Tabulated::parse("fuzz", text, Some("pf_turbid"));
});
