//! Any text read as a CSV table and then as a motion of the paper's arm (and as coordinates
//! only) gives a motion or an error, never a panic.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use myoinverse::io::Table;
use myoinverse::{Model, Motion};

fn dofs() -> &'static [String] {
    static DOFS: OnceLock<Vec<String>> = OnceLock::new();
    DOFS.get_or_init(|| Model::happee1994_arm().dof_names().to_vec())
}

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(table) = Table::parse(text, Path::new("fuzz.csv")) {
            let _ = Motion::from_table(&table, dofs());
            let _ = Motion::coordinates_from_table(&table, dofs());
            if let Ok(motion) = Motion::from_table(&table, dofs()) {
                let _ = motion.resampled(0.01);
            }
        }
    }
});
