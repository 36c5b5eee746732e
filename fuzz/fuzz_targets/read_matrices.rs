//! Every matrix reader, on arbitrary text: an answer or an input error,
//! never a panic (`cargo fuzz run read_matrices`).
#![no_main]

use genmat::formats::{self, Format, ReadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = formats::read_str(text, "fuzz", None, ReadOptions::default());
    for f in [
        Format::Json,
        Format::Dnet,
        Format::MatBuilder,
        Format::LatNet,
        Format::LatNetExplicit,
        Format::JoeKuo,
        Format::Cmx,
    ] {
        let _ = formats::read_str(text, "fuzz", Some(f), ReadOptions::default());
    }
});
