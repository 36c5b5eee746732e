//! The spec parsers (TOML and MatBuilder profiles) and the validation of
//! what they read, on arbitrary text (`cargo fuzz run parse_spec`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = genmat::spec::parse_spec(text, "fuzz");
    }
});
