//! The fuzz targets' regression inputs (tests/data/fuzz/<target>/), run in the normal suite:
//! every file must load or give an error, never panic. CI runs these, not the fuzzers
//! (docs/development.md). A crash the fuzzers find is added here as a file.

use std::path::{Path, PathBuf};

use myoinverse::io::Table;
use myoinverse::skeleton::KinematicTree;
use myoinverse::{Model, Motion};

fn inputs(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no regression inputs in {}", dir.display());
    files
}

/// Runs `f` on the text of every input of `target` (as the fuzz target does: UTF-8 only).
fn each(target: &str, f: impl Fn(&str)) {
    for path in inputs(target) {
        let bytes = std::fs::read(&path).unwrap();
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(text)));
        assert!(outcome.is_ok(), "{} panicked", path.display());
    }
}

#[test]
fn model_inputs_load_or_give_errors() {
    each("model_ron", |text| {
        let _ = Model::from_ron(text, "fuzz.ron");
    });
}

#[test]
fn motion_inputs_read_or_give_errors() {
    let model = Model::happee1994_arm();
    each("motion_csv", |text| {
        if let Ok(table) = Table::parse(text, Path::new("fuzz.csv")) {
            let _ = Motion::coordinates_from_table(&table, model.dof_names());
            if let Ok(motion) = Motion::from_table(&table, model.dof_names()) {
                let _ = motion.resampled(0.01);
            }
        }
    });
}

#[test]
fn urdf_inputs_load_or_give_errors() {
    each("urdf", |text| {
        let _ = KinematicTree::from_urdf_str(text, "fuzz.urdf");
    });
}
