//! `solve --contraction`: the CE/SE method from the command line. The stretch quadrature (the
//! default) meets the reference integrator's forces far closer than Kutta-Merson at 1e-9 does,
//! the default is the quadrature, and an unknown method is a usage error.

mod common;

use std::path::Path;

use common::cli::{folder, solve_arm_with, solved_arm_with, triphasic_motion};

/// The muscles' force columns of a solution CSV, row by row.
fn forces(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let columns: Vec<usize> = (0..header.len()).filter(|&i| header[i].ends_with(".force")).collect();
    assert!(!columns.is_empty());
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            columns.iter().map(|&i| cells[i].parse().unwrap()).collect()
        })
        .collect()
}

#[test]
fn the_contraction_method_is_chosen_on_the_command_line() {
    let dir = folder("cli-contraction");
    let motion = triphasic_motion(&dir);
    let solve = |method: &str| forces(&solved_arm_with(&motion, "--contraction", method, &dir));
    let reference = solve("reference");
    let worst = |rows: &[Vec<f64>]| {
        rows.iter()
            .zip(&reference)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs() / y.abs().max(1.0)))
            .fold(0.0f64, f64::max)
    };
    let (quadrature, default) = (worst(&solve("stretch-quadrature")), worst(&solve("kutta-merson")));
    // Verner's pair reaches the command line (on the paper's muscle: no sides to its
    // force-velocity relation, so no crossing located; 1e-11 m per step)
    let verner = worst(&solve("verner"));
    assert!(verner < 1e-7, "verner off the reference by {verner}");
    // the CSV keeps 12 digits; the default is off by 1e-5-1e-4 relative on this movement
    assert!(
        quadrature < 1e-7,
        "stretch quadrature off the reference by {quadrature}"
    );
    assert!(
        default > 10.0 * quadrature,
        "default {default}, quadrature {quadrature}"
    );

    let bad = solve_arm_with(&motion, "--contraction", "euler", &dir.join("bad.csv"));
    assert_eq!(bad.status.code(), Some(2), "an unknown method is a usage error");
    assert!(String::from_utf8_lossy(&bad.stderr).contains("stretch-quadrature"));
    std::fs::remove_dir_all(&dir).unwrap();
}
