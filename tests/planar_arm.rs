//! The bundled planar arm (URDF skeleton, via-point and wrapping paths, six muscles): the inverse
//! with muscle dynamics on a two-joint reach, and the errors of a model that names what is not
//! there.

mod common;

use myoinverse::compare::round_trip;
use myoinverse::inverse::{solve, InverseOptions, SampleStatus};
use myoinverse::{Model, Motion};

const MODEL: &str = "models/planar_arm/planar_arm.ron";

fn reach(model: &Model, dt: f64) -> Motion {
    Motion::minimum_jerk(model.dof_names(), &[0.2, 0.5], &[0.9, 1.4], 0.2, 0.5, dt, 0.9).unwrap()
}

#[test]
fn the_planar_arm_loads_from_ron_and_urdf() {
    let model = Model::from_file(MODEL).unwrap();
    assert_eq!(model.dof_names(), ["shoulder_flexion", "elbow_flexion"]);
    assert_eq!(model.muscles.len(), 6);
    let biceps = model.muscle_index("biceps").unwrap();
    assert_eq!(
        model.muscles[biceps].path.spanned_dofs().len(),
        2,
        "the biceps is biarticular"
    );
}

#[test]
fn the_inverse_delivers_the_torques_with_synergists_strictly_inside_their_bounds() {
    let model = Model::from_file(MODEL).unwrap();
    let motion = reach(&model, 0.01);
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    assert!(s.status.iter().all(|st| *st == SampleStatus::Ok), "{s}");
    assert!(s.diagnostics.max_residual < 1e-9, "{}", s.diagnostics.max_residual);
    // gravity: holding the flexed arm still needs a flexor torque at both joints
    assert!(s.torque[0] > 0.5 && s.torque[1] > 0.5, "{:?}", &s.torque[..2]);
    // a true interior QP solution: several muscles strictly between their bounds
    let interior = |j: usize| {
        (0..6)
            .filter(|&i| {
                let f = s.at(&s.force, j, i);
                f > s.at(&s.force_lb, j, i) + 1e-6 && f < s.at(&s.force_ub, j, i) - 1e-6
            })
            .count()
    };
    assert!((1..s.samples()).filter(|&j| interior(j) >= 2).count() > 10);
}

#[test]
fn the_round_trip_reproduces_the_reach_and_improves_with_a_smaller_step() {
    let model = Model::from_file(MODEL).unwrap();
    let mut errors = Vec::new();
    for dt in [0.01, 0.002] {
        let motion = reach(&model, dt);
        let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
        errors.push(round_trip(&model, &s, &motion).unwrap().max_position_error);
    }
    assert!(errors[0] < 0.05, "{errors:?}");
    assert!(errors[1] < 0.01 && errors[1] < errors[0] / 3.0, "{errors:?}");
}

fn edited(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(MODEL).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

fn error_of(text: &str) -> String {
    // the URDF is found relative to the model file, so keep the file's folder
    Model::from_ron(text, MODEL).unwrap_err().to_string()
}

#[test]
fn a_body_that_the_urdf_does_not_have_is_named() {
    let e = error_of(&edited(
        "(body: \"forearm\", position: (0.015, 0.0, -0.04))",
        "(body: \"radius\", position: (0.015, 0.0, -0.04))",
    ));
    assert!(
        e.contains("radius") && e.contains("brachialis") && e.contains("forearm"),
        "{e}"
    );
    assert!(e.starts_with("models/planar_arm/planar_arm.ron:"), "{e}");
}

#[test]
fn a_negative_obstacle_radius_an_unknown_obstacle_and_a_missing_urdf_are_errors() {
    let e = error_of(&edited("radius: 0.018", "radius: -0.018"));
    assert!(e.contains("elbow") && e.contains("-0.018"), "{e}");
    let e = error_of(&edited(
        "(obstacle: \"elbow\", range: (1, 2))",
        "(obstacle: \"olecranon\", range: (1, 2))",
    ));
    assert!(e.contains("olecranon") && e.contains("triceps_lateral"), "{e}");
    let e = error_of(&edited(
        "Urdf(file: \"planar_arm.urdf\")",
        "Urdf(file: \"no_such_arm.urdf\")",
    ));
    assert!(e.contains("no_such_arm.urdf"), "{e}");
}

#[test]
fn a_via_point_path_on_a_single_joint_is_an_error() {
    let arm = include_str!("../models/happee1994_arm.ron").replacen(
        "ConstantMomentArms(length_at_zero: 0.30, moment_arms: {\"shoulder\": 0.04})",
        "ViaPoints(points: [(body: \"thorax\", position: (0.0, 0.0, 0.0))])",
        1,
    );
    let e = Model::from_ron(&arm, "arm.ron").unwrap_err().to_string();
    assert!(e.contains("anteflexor") && e.contains("Tree or Urdf"), "{e}");
}

#[test]
fn the_geometry_command_writes_lengths_and_moment_arms_that_agree_with_differences() {
    let dir = std::env::temp_dir().join(format!("myoinverse-geometry-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (motion, out) = (dir.join("q.csv"), dir.join("g.csv"));
    // three poses: a base pose and the elbow moved by -h and +h
    let h = 1e-6;
    std::fs::write(
        &motion,
        format!(
            "time,shoulder_flexion,elbow_flexion\n0,0.4,{}\n1,0.4,1.8\n2,0.4,{}\n",
            1.8 - h,
            1.8 + h
        ),
    )
    .unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_myoinverse"))
        .args(["geometry", MODEL])
        .arg(&motion)
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let table = myoinverse::io::Table::read(&out).unwrap();
    assert_eq!(table.names.len(), 1 + 6 * 3);
    for muscle in ["brachialis", "triceps_lateral", "biceps", "deltoid_anterior"] {
        let l = table.column(&format!("{muscle}.length")).unwrap();
        let r = table.column(&format!("{muscle}.moment_arm.elbow_flexion")).unwrap()[1];
        let numeric = -(l[2] - l[0]) / (2.0 * h);
        assert!((numeric - r).abs() < 1e-6, "{muscle}: {r} vs {numeric}");
    }
    // the deltoid does not span the elbow
    assert_eq!(
        table.column("deltoid_anterior.moment_arm.elbow_flexion").unwrap()[1],
        0.0
    );
}

#[test]
fn the_fast_active_set_path_agrees_with_clarabel_on_six_muscles() {
    let model = Model::from_file(MODEL).unwrap();
    let motion = reach(&model, 0.01);
    let (fast, slow) = common::fast_and_clarabel(&model, &motion);
    assert!(fast.diagnostics.fast_path_solves > 0);
    common::assert_same_forces(&fast, &slow, 1e-7, "planar arm");
}

/// `solve --timings` reports each stage of the inverse; the library's diagnostics hold the same
/// times, every stage that runs is timed, and their sum is the total.
#[test]
fn the_stages_of_the_inverse_are_timed() {
    let model = Model::from_file(MODEL).unwrap();
    let motion = reach(&model, 0.01);
    let s = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let t = s.diagnostics.times;
    for (name, d) in [
        ("geometry", t.geometry),
        ("bounds", t.bounds),
        ("programme", t.programme),
        ("inverse muscle", t.inverse_muscle),
    ] {
        assert!(d.as_nanos() > 0, "{name} was not timed");
    }
    let sum = t.geometry + t.inverse_dynamics + t.bounds + t.programme + t.inverse_muscle + t.bookkeeping;
    assert_eq!(sum, t.total());
    let dir = std::env::temp_dir().join(format!("myoinverse_timings_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (motion_file, out) = (dir.join("motion.csv"), dir.join("solution.csv"));
    motion.to_table().write(&motion_file).unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_myoinverse"))
        .args(["solve", MODEL])
        .arg(&motion_file)
        .arg("-o")
        .arg(&out)
        .arg("--timings")
        .output()
        .unwrap();
    assert!(output.status.success());
    let stdout = String::from_utf8_lossy(&output.stdout);
    for stage in [
        "geometry",
        "inverse dynamics",
        "bounds",
        "programme",
        "inverse muscle",
        "total",
    ] {
        assert!(
            stdout.lines().any(|l| l.starts_with(stage)),
            "{stage} missing:\n{stdout}"
        );
    }
}
