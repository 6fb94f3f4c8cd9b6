//! Any text given to the URDF loader gives a kinematic tree or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use myoinverse::skeleton::KinematicTree;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = KinematicTree::from_urdf_str(text, "fuzz.urdf");
    }
});
