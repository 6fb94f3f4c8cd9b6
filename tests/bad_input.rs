//! Bad input gives a clear error naming the file, the place and the problem — never a panic,
//! never a silently wrong number — and the command line exits non-zero.

use std::path::{Path, PathBuf};
use std::process::Command;

use myoinverse::io::Table;
use myoinverse::{Model, Motion};

const ARM: &str = include_str!("../models/happee1994_arm.ron");

fn model_error(text: &str) -> String {
    Model::from_ron(text, "arm.ron").unwrap_err().to_string()
}

/// The 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn a_misspelled_field_is_named_with_its_line_and_the_expected_fields() {
    let text = ARM.replacen("activation_time", "activaton_time", 1);
    let e = model_error(&text);
    let line = line_of(&text, "activaton_time");
    assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
    assert!(e.contains("activaton_time") && e.contains("activation_time"), "{e}");
}

#[test]
fn a_malformed_number_is_reported_at_its_place() {
    let text = ARM.replacen("fmax: 2500.0", "fmax: 25x00.0", 1);
    let e = model_error(&text);
    let line = line_of(&text, "25x00");
    assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
}

#[test]
fn a_negative_fmax_or_time_constant_is_rejected_at_its_value() {
    for (from, to) in [
        ("fmax: 2500.0", "fmax: -2500.0"),
        ("deactivation_time: 0.050", "deactivation_time: -0.05"),
    ] {
        let text = ARM.replacen(from, to, 1);
        let e = model_error(&text);
        let line = line_of(&text, to);
        assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
        assert!(e.contains("greater than zero"), "{e}");
    }
}

#[test]
fn a_moment_arm_about_an_unknown_dof_names_both() {
    let text = ARM.replacen("{\"shoulder\": -0.04}", "{\"elbow\": -0.04}", 1);
    let e = model_error(&text);
    assert!(
        e.contains("elbow") && e.contains("shoulder") && e.contains("retroflexor"),
        "{e}"
    );
    assert!(
        e.starts_with(&format!("arm.ron:{}:", line_of(&text, "\"elbow\""))),
        "{e}"
    );
}

#[test]
fn a_repeated_muscle_name_is_an_error() {
    let text = ARM.replacen("\"retroflexor\"", "\"anteflexor\"", 1);
    let e = model_error(&text);
    assert!(e.contains("used twice"), "{e}");
}

#[test]
fn motions_with_wrong_dofs_bad_times_nan_or_missing_derivatives_are_errors_with_places() {
    let model = Model::happee1994_arm();
    let read =
        |text: &str| Table::parse(text, Path::new("m.csv")).and_then(|t| Motion::from_table(&t, model.dof_names()));
    let e = read("time,elbow,elbow.vel,elbow.acc\n0,0,0,0\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("shoulder") && e.contains("elbow") && e.starts_with("m.csv"),
        "{e}"
    );
    let e = read("time,shoulder,shoulder.vel,shoulder.acc\n0,0,0,0\n0.02,0,0,0\n0.01,0,0,0\n")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("m.csv:4:1:") && e.contains("not increasing"), "{e}");
    let e = read("time,shoulder,shoulder.vel,shoulder.acc\n0,0,0,0\n0,0,0,0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("repeated"), "{e}");
    let e = read("time,shoulder,shoulder.vel,shoulder.acc\n0,0,0,0\n0.01,NaN,0,0\n")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("m.csv:3:2:"), "{e}");
    let e = read("time,shoulder\n0,0\n0.01,0\n").unwrap_err().to_string();
    assert!(e.contains("shoulder.vel") && e.contains("differentiate"), "{e}");
}

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_command_line_exits_non_zero_with_the_message() {
    let bad_model = temp("bad.ron", &ARM.replacen("fmax: 2500.0", "fmax: -1.0", 1));
    let motion = temp(
        "m.csv",
        "time,shoulder,shoulder.vel,shoulder.acc\n0,0,0,0\n0.01,0,0,0\n",
    );
    let out = binary()
        .arg("solve")
        .arg(&bad_model)
        .arg(&motion)
        .arg("-o")
        .arg(temp("s.csv", ""))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "bad input exits 3");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("bad.ron:") && stderr.contains("greater than zero"),
        "{stderr}"
    );

    let unsorted = temp(
        "u.csv",
        "time,shoulder,shoulder.vel,shoulder.acc\n0,0,0,0\n0.02,0,0,0\n0.01,0,0,0\n",
    );
    let out = binary()
        .args(["solve", "happee1994_arm"])
        .arg(&unsorted)
        .arg("-o")
        .arg(temp("s.csv", ""))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "bad input exits 3");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("u.csv:4:1:"), "{stderr}");

    let missing = binary()
        .args(["solve", "no/such/model.ron", "m.csv", "-o", "x.csv"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(3), "a missing file is bad input");
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no/such/model.ron"));
}

#[test]
fn simulate_then_solve_through_the_command_line() {
    let dir = std::env::temp_dir().join(format!("myoinverse-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let motion = dir.join("motion.csv");
    let solution = dir.join("solution.csv");
    let ok = binary()
        .args([
            "simulate",
            "models/happee1994_arm.ron",
            "--inputs",
            "models/happee1994_arm.triphasic_inputs.csv",
        ])
        .args(["--duration", "0.7", "-o"])
        .arg(&motion)
        .status()
        .unwrap();
    assert!(ok.success());
    let ok = binary()
        .args(["solve", "models/happee1994_arm.ron"])
        .arg(&motion)
        .arg("-o")
        .arg(&solution)
        .status()
        .unwrap();
    assert!(ok.success());
    let table = Table::read(&solution).unwrap();
    assert_eq!(&table.names[..3], ["time", "status", "input_time"]);
    assert_eq!(table.rows(), 71);
    assert!(table.text_column("status").unwrap().iter().all(|s| s == "ok"));
    // the last three inputs are empty cells, not numbers
    let u = table.column("anteflexor.input").unwrap();
    assert!(u[70].is_nan() && u[68].is_nan() && u[67].is_finite());
}

#[test]
fn the_command_line_criterion_overrides_the_model_and_a_bad_one_is_explained() {
    // four synergists of different moment arms and sizes: the criterion decides how they share
    // (on the two-muscle arm every criterion gives the same forces: one muscle always sits on a
    // bound and the torque fixes the other)
    let dir = std::env::temp_dir().join(format!("myoinverse-criterion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = Model::from_file("models/four_synergists.ron").unwrap();
    let motion = dir.join("motion.csv");
    Motion::minimum_jerk(model.dof_names(), &[0.2], &[1.0], 0.1, 0.4, 0.01, 0.6)
        .unwrap()
        .to_table()
        .write(&motion)
        .unwrap();
    let solve = |criterion: &str, out: &str| {
        binary()
            .args(["solve", "models/four_synergists.ron"])
            .arg(&motion)
            .arg("-o")
            .arg(dir.join(out))
            .args(["--criterion", criterion])
            .output()
            .unwrap()
    };
    let cubic = solve("power(p: 3.0, normalise: fmax)", "cubic.csv");
    assert!(cubic.status.success(), "{}", String::from_utf8_lossy(&cubic.stderr));
    let quadratic = solve("power(p: 2.0)", "quadratic.csv");
    assert!(quadratic.status.success());
    let (c, q) = (
        Table::read(&dir.join("cubic.csv")).unwrap(),
        Table::read(&dir.join("quadratic.csv")).unwrap(),
    );
    assert!(c.column("elbow.residual").unwrap().iter().all(|r| r.abs() < 1e-9));
    let differ = |name: &str| {
        let (a, b) = (c.column(name).unwrap(), q.column(name).unwrap());
        a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1.0)
    };
    assert!(
        differ("flexor_a.force") || differ("flexor_b.force"),
        "the override changed nothing"
    );
    // a misspelled field and a non-convex power: the message says what was expected
    let typo = solve("power(p: 3.0, normalize: fmax)", "typo.csv");
    assert!(!typo.status.success());
    let stderr = String::from_utf8_lossy(&typo.stderr);
    assert!(stderr.contains("normalize") && stderr.contains("normalise"), "{stderr}");
    let concave = solve("power(p: 0.5)", "concave.csv");
    assert!(!concave.status.success());
    assert!(String::from_utf8_lossy(&concave.stderr).contains(">= 1"));
}

/// Parameters that would make the muscle's equations singular are refused when the model loads,
/// at their own line, with what was expected: never a NaN at sample 731.
#[test]
fn parameters_that_make_a_muscle_singular_are_refused_at_load_time() {
    for (from, to, expected) in [
        (
            "minimal_active_state: 0.005,  // A_min",
            "minimal_active_state: 0.0,  // A_min",
            "minimal_active_state must be > 0",
        ),
        ("p1: 0.54, p2: 1.38", "p1: 1.6, p2: 1.38", "expected p1 < pi/2"),
        ("p1: 0.54, p2: 1.38", "p1: 0.54, p2: 0.5", "expected 1/p2 - p1 < 1.3"),
    ] {
        let text = ARM.replacen(from, to, 1);
        assert_ne!(text, ARM, "{from}");
        let e = model_error(&text);
        let field = to.split(':').next().unwrap().trim();
        let field = if expected.contains("1/p2") { "p2" } else { field };
        let line = line_of(&text, to);
        assert!(e.starts_with(&format!("arm.ron:{line}:")), "{to}: {e}");
        assert!(
            e.contains(expected) && e.contains("anteflexor") && e.contains(field),
            "{e}"
        );
    }
    // a force-length relation with a zero floor
    let text = ARM.replacen(
        "force_velocity: Tangent(max_shortening_velocity: 1.0, p1: 0.54, p2: 1.38), // MV_max m/s",
        "force_velocity: Tangent(max_shortening_velocity: 1.0, p1: 0.54, p2: 1.38),\n                force_length: Some(Gaussian(optimal_length: 0.1, floor: 0.0)),",
        1,
    );
    let e = model_error(&text);
    assert!(e.contains("floor must be > 0"), "{e}");
    assert!(e.starts_with(&format!("arm.ron:{}:", line_of(&text, "floor"))), "{e}");
}
