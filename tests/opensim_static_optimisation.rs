//! arm26's static optimisation against OpenSim's own regression standards (OpenSim's
//! testStaticOptimization: per-column RMS over time below 0.005 activation and 1 N force).
//!
//! As OpenSim's test does, the model's muscle elements are read as Thelen2003Muscle_Deprecated
//! (the class name renamed in a copy of the file). The motion is OpenSim's IK result, filtered
//! at 6 Hz and fitted by quintic splines, solved over 0.25-0.75 s without reserves.

use std::path::{Path, PathBuf};

use myoinverse::criterion::CriterionSpec;
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::io::Storage;
use myoinverse::osim::{import_str, ImportOptions};
use myoinverse::smoothing::{smooth_motion, SmoothingSpec};
use myoinverse::{Model, Motion};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim")
        .join(name)
}

/// arm26 with its muscles as `class`.
fn arm26_as(class: &str) -> Model {
    let text = std::fs::read_to_string(data("arm26.osim")).unwrap();
    let text = text.replace("Thelen2003Muscle", class);
    let import = import_str(&text, data("arm26.osim"), &ImportOptions::default()).unwrap();
    Model::from_spec(import.spec, data("arm26.osim")).unwrap()
}

/// The IK motion preprocessed as OpenSim's AnalyzeTool does, over 0.25-0.75 s.
fn motion(model: &Model) -> Motion {
    let storage = Storage::read(&data("arm26_InverseKinematics.mot")).unwrap();
    let table = storage.motion_table(model.dof_names(), &model.angular_dofs()).unwrap();
    let positions = Motion::coordinates_from_table(&table, model.dof_names()).unwrap();
    let smoother = SmoothingSpec {
        method: "lowpass".into(),
        cutoff: Some(6.0),
        ..Default::default()
    }
    .build()
    .unwrap();
    let smooth = smooth_motion(smoother.as_ref(), &positions).unwrap().0;
    smooth.window(Some(0.25), Some(0.75)).unwrap()
}

fn static_solve(model: &Model) -> Solution {
    let options = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    solve(model, &motion(model), &options).unwrap()
}

/// Per muscle, the RMS over time of `ours` (samples x muscles) minus the standard's column.
fn rms_per_muscle(solution: &Solution, ours: &[f64], standard: &str) -> Vec<(String, f64)> {
    let std = Storage::read(&data(standard)).unwrap();
    let n = solution.muscle_names.len();
    let t = std.table.require_time().unwrap();
    assert_eq!(t.len(), solution.time.len(), "the standard's frames");
    solution
        .muscle_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let want = std.table.column(name).unwrap();
            let sum: f64 = (0..t.len()).map(|j| (ours[j * n + i] - want[j]).powi(2)).sum();
            (name.clone(), (sum / t.len() as f64).sqrt())
        })
        .collect()
}

#[test]
fn arm26_static_optimisation_matches_opensims_standards() {
    let model = arm26_as("Thelen2003Muscle_Deprecated");
    let solution = static_solve(&model);
    assert!(
        solution.diagnostics.infeasible.is_empty(),
        "{:?}",
        solution.diagnostics.infeasible
    );
    let forces = rms_per_muscle(
        &solution,
        &solution.force,
        "std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_force.sto",
    );
    let activations = rms_per_muscle(
        &solution,
        &solution.input,
        "std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_activation.sto",
    );
    for ((m, f), (_, a)) in forces.iter().zip(&activations) {
        eprintln!("{m:9} force RMS {f:.3} N, activation RMS {a:.2e}");
    }
    for ((m, f), (_, a)) in forces.iter().zip(&activations) {
        assert!(*f < 1.0, "{m}: force RMS {f} N (OpenSim's tolerance 1 N)");
        assert!(*a < 0.005, "{m}: activation RMS {a} (OpenSim's tolerance 0.005)");
    }
}

#[test]
fn arm26_static_optimisation_with_p3_shares_differently_and_stays_feasible() {
    let model = arm26_as("Thelen2003Muscle_Deprecated");
    let p2 = static_solve(&model);
    let model3 = arm26_as("Thelen2003Muscle_Deprecated")
        .with_criterion(CriterionSpec::opensim_static_optimisation(3.0))
        .unwrap();
    let p3 = static_solve(&model3);
    assert!(p3.diagnostics.infeasible.is_empty());
    // the same net torques, met to rounding
    let worst = p3.residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(worst < 1e-6, "residual {worst} N m");
    // a higher power spreads the load: the largest activation of each sample falls
    let n = p2.muscle_names.len();
    let peak = |s: &Solution, j: usize| s.input[j * n..(j + 1) * n].iter().fold(0.0f64, |m, a| m.max(*a));
    let lower = (0..p2.time.len())
        .filter(|&j| peak(&p3, j) < peak(&p2, j) - 1e-6)
        .count();
    assert!(
        lower > p2.time.len() / 2,
        "p = 3 lowered the peak activation on {lower} of {} frames",
        p2.time.len()
    );
}
