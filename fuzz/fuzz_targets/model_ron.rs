//! Any text given to the RON model loader gives a model or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = myoinverse::Model::from_ron(text, "fuzz.ron");
    }
});
