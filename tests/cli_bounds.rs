//! `solve --bounds needed|every`: the bounds only where needed from the command line, the same
//! forces as every bound, the bounds not computed left empty, and an unknown policy a usage
//! error.

mod common;

use common::cli::{folder, solve_arm_with, solved_arm_with, triphasic_motion};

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
    let dir = folder("cli-bounds");
    let motion = triphasic_motion(&dir);
    let solve = |policy: &str| read(&solved_arm_with(&motion, "--bounds", policy, &dir));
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
    let wrong = solve_arm_with(&motion, "--bounds", "some", &dir.join("x.csv"));
    assert_eq!(
        wrong.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&wrong.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}
