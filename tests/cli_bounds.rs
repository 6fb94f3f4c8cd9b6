//! `solve --bounds needed|every`: the bounds only where needed from the command line, the same
//! forces as every bound, the bounds not computed left empty, and an unknown policy a usage
//! error.

use std::path::PathBuf;
use std::process::Command;

fn myoinverse() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
}

fn folder() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-cli-bounds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The header and the cells of a CSV.
fn read(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines.map(|l| l.split(',').map(String::from).collect()).collect(),
    )
}

#[test]
fn the_bounds_policy_is_chosen_on_the_command_line() {
    let dir = folder();
    let motion = dir.join("motion.csv");
    let simulated = myoinverse()
        .args([
            "simulate",
            "happee1994_arm",
            "--inputs",
            "models/happee1994_arm.triphasic_inputs.csv",
            "-o",
        ])
        .arg(&motion)
        .output()
        .unwrap();
    assert!(
        simulated.status.success(),
        "{}",
        String::from_utf8_lossy(&simulated.stderr)
    );
    let solve = |policy: &str| {
        let out = dir.join(format!("{policy}.csv"));
        let run = myoinverse()
            .args(["solve", "happee1994_arm"])
            .arg(&motion)
            .args(["--bounds", policy, "-o"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{policy}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        read(&out)
    };
    let ((header, every), (same, needed)) = (solve("every"), solve("needed"));
    assert_eq!(header, same);
    let mut empty = 0;
    for (a, b) in needed.iter().zip(&every) {
        for (k, name) in header.iter().enumerate() {
            if name.ends_with(".force") {
                let (x, y): (f64, f64) = (a[k].parse().unwrap(), b[k].parse().unwrap());
                assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "{name}: {x} vs {y}");
            }
            if name.ends_with(".force_ub") && a[k].is_empty() {
                empty += 1;
                assert!(!b[k].is_empty());
            }
        }
    }
    assert!(empty > 0, "some upper bound was not computed");
    let wrong = myoinverse()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .args(["--bounds", "some", "-o"])
        .arg(dir.join("x.csv"))
        .output()
        .unwrap();
    assert_eq!(
        wrong.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&wrong.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}
