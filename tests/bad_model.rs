//! The RON model catalogue of bad input: each case is a small inline text (the paper's arm with
//! one thing wrong, or a small tree), with the error expected — its message fragment and the
//! file, line and column it names. None panics; every message names what was expected.

use myoinverse::Model;

const ARM: &str = include_str!("../models/happee1994_arm.ron");

/// A two-body tree with one hinge `elbow` and one via-point muscle `m`; `extra` replaces parts.
const TREE: &str = r#"(
    name: "tree",
    skeleton: Tree(
        gravity: (0.0, 0.0, -9.81),
        bodies: [
            (name: "upper"),
            (name: "lower", mass: 1.0, com: (0.0, 0.0, -0.1), inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.001)),
        ],
        joints: [
            (name: "elbow", parent: "upper", child: "lower", kind: Revolute(axis: (0.0, 1.0, 0.0))),
        ],
    ),
    obstacles: [],
    muscles: [
        (
            name: "m",
            path: ViaPoints(points: [
                (body: "upper", position: (0.02, 0.0, -0.05)),
                (body: "lower", position: (0.02, 0.0, -0.05)),
            ]),
            dynamics: WintersStark(fmax: 500.0, force_velocity: Tangent(max_shortening_velocity: 1.0),
                series_elastic: Exponential(stretch_at_fmax: 0.01)),
        ),
    ],
    criterion: power(p: 2.0),
)"#;

/// The error of loading `text` as `arm.ron`; a panic fails the test with the case named.
fn error_of(text: &str) -> String {
    match Model::from_ron(text, "arm.ron") {
        Ok(_) => panic!("the model loaded: expected an error"),
        Err(e) => e.to_string(),
    }
}

/// `text` with the first `from` replaced by `to` (which must be there).
fn with(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "`{from}` is not in the base text");
    base.replacen(from, to, 1)
}

/// The 1-based line and column of the first `needle` in `text`.
fn place(text: &str, needle: &str) -> (usize, usize) {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` not in the text"));
    let line_start = text[..at].rfind('\n').map_or(0, |p| p + 1);
    (
        text[..at].matches('\n').count() + 1,
        text[line_start..at].chars().count() + 1,
    )
}

/// The 1-based line and column of byte `offset` of `text`.
fn offset_place(text: &str, offset: usize) -> (usize, usize) {
    let line_start = text[..offset].rfind('\n').map_or(0, |p| p + 1);
    (
        text[..offset].matches('\n').count() + 1,
        text[line_start..offset].chars().count() + 1,
    )
}

/// Asserts that the error starts with `arm.ron:LINE:COL:` and contains each fragment.
fn expect(text: &str, line: usize, column: usize, fragments: &[&str]) {
    let e = error_of(text);
    assert!(
        e.starts_with(&format!("arm.ron:{line}:{column}: ")),
        "expected at {line}:{column}: {e}"
    );
    for f in fragments {
        assert!(e.contains(f), "expected `{f}` in: {e}");
    }
}

#[test]
fn the_bases_load() {
    Model::from_ron(ARM, "arm.ron").unwrap();
    Model::from_ron(TREE, "tree.ron").unwrap();
}

/// The arm with `from` replaced by `to`; the error is at the first `at` of the new text.
fn arm_case(from: &str, to: &str, at: &str, fragments: &[&str]) {
    let text = with(ARM, from, to);
    let (line, column) = place(&text, at);
    expect(&text, line, column, fragments);
}

const POSITIVE: &str = "expected a finite number greater than zero";

#[test]
fn syntax_errors_name_what_was_expected_at_their_place() {
    let text = with(ARM, "name: \"happee1994_arm\",", "name: \"happee1994_arm\"");
    let (line, _) = place(&text, "description:");
    expect(&text, line, 5, &["Expected comma"]);
    let unclosed = ARM.trim_end().trim_end_matches(')');
    let last = unclosed.lines().count();
    let e = error_of(unclosed);
    assert!(
        e.starts_with(&format!("arm.ron:{last}:")) && e.contains("Unexpected end of RON"),
        "{e}"
    );
    expect("(name: @)", 1, 7, &["Expected string"]);
    expect("", 1, 1, &["Expected opening `(` for struct `ModelSpec`"]);
    arm_case("fmax: 2500.0", "fmax: 25x00.0", "x00", &["Expected comma"]);
}

#[test]
fn unknown_and_missing_fields_name_the_fields_expected() {
    arm_case(
        "activation_time",
        "activaton_time",
        "activaton_time",
        &[
            "unknown field `activaton_time` in `WintersStark`",
            "expected one of",
            "activation_time",
        ],
    );
    arm_case(
        "WintersStark(",
        "WinterStark(",
        "WinterStark",
        &[
            "`WinterStark`",
            "expected one of `WintersStark`, `Thelen2003`, `Thelen2003Deprecated`, `Schutte1993`, or `Custom`",
        ],
    );
    // fmax has no default: the error is at the end of the struct that lacks it
    let text = with(
        ARM,
        "                fmax: 2500.0,                 // N (100 N m at the joint)\n",
        "",
    );
    let e = error_of(&text);
    assert!(e.contains("missing field `fmax` in `WintersStark`"), "{e}");
    let (line, _) = place(&text, "            ),\n        ),");
    assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
    let start = ARM.find("    skeleton:").unwrap();
    let text = format!("{}{}", &ARM[..start], &ARM[ARM.find("    muscles:").unwrap()..]);
    assert!(error_of(&text).contains("missing field `skeleton` in `ModelSpec`"));
}

#[test]
fn wrong_types_name_the_type_expected() {
    // (ron puts a value of the wrong type at the space before it)
    arm_case("fmax: 2500.0", "fmax: \"big\"", " \"big\"", &["Expected float"]);
    let text = with(ARM, "name: \"anteflexor\"", "name: 3");
    let (line, column) = place(&text, " 3,");
    expect(&text, line, column, &["Expected string"]);
}

#[test]
fn zero_negative_and_non_finite_parameters_are_rejected_at_their_value() {
    for (from, to) in [
        ("fmax: 2500.0", "fmax: 0.0"),
        ("fmax: 2500.0", "fmax: -1.0"),
        ("fmax: 2500.0", "fmax: NaN"),
        ("fmax: 2500.0", "fmax: inf"),
        ("excitation_time: 0.040", "excitation_time: 0.0"),
        ("activation_time: 0.010", "activation_time: -0.01"),
        ("deactivation_time: 0.050", "deactivation_time: 0.0"),
        ("inertia: 0.25", "inertia: 0.0"),
        ("inertia: 0.25", "inertia: -0.25"),
        ("stretch_at_fmax: 0.0201", "stretch_at_fmax: 0.0"),
        ("stretch_at_fmax: 0.0201", "stretch_at_fmax: -0.02"),
        ("shape: 3.0", "shape: 0.0"),
        ("max_shortening_velocity: 1.0", "max_shortening_velocity: 0.0"),
        ("length_at_zero: 0.30", "length_at_zero: 0.0"),
    ] {
        let text = with(ARM, from, to);
        // the error is at the value, after `key: `
        let value_at = text.find(to).unwrap() + to.find(": ").unwrap() + 2;
        let (line, column) = offset_place(&text, value_at);
        expect(&text, line, column, &[POSITIVE, "got"]);
    }
    arm_case(
        "damping: 0.2",
        "damping: -0.2",
        "-0.2",
        &["expected a finite number not below zero, got -0.2"],
    );
}

#[test]
fn the_minimal_active_state_must_lie_in_zero_one() {
    for to in ["1.0", "1.5", "-0.1"] {
        let text = with(
            ARM,
            "minimal_active_state: 0.005",
            &format!("minimal_active_state: {to}"),
        );
        let (line, column) = place(&text, to);
        expect(
            &text,
            line,
            column,
            &["expected a number from 0 up to (not including) 1"],
        );
    }
    arm_case(
        "minimal_active_state: 0.005",
        "minimal_active_state: 0.0",
        "minimal_active_state: 0.0",
        &["minimal_active_state must be > 0", "the paper uses 0.005"],
    );
}

#[test]
fn force_velocity_constants_with_a_pole_in_range_are_rejected() {
    arm_case("p1: 0.54", "p1: 1.6", "p1: 1.6", &["pole", "expected p1 < pi/2"]);
    for p2 in ["0.5", "0.3"] {
        arm_case(
            "p2: 1.38",
            &format!("p2: {p2}"),
            &format!("p2: {p2}"),
            &["pole", "expected 1/p2 - p1 < 1.3"],
        );
    }
}

#[test]
fn repeated_names_are_errors_at_the_second() {
    arm_case("\"retroflexor\"", "\"anteflexor\"", "\"anteflexor\",\n            path: ConstantMomentArms(length_at_zero: 0.30, moment_arms: {\"shoulder\": -0.04}", &["the muscle name `anteflexor` is used twice"]);
    let hinge = "(name: \"elbow\", parent: \"upper\", child: \"lower\", kind: Revolute(axis: (0.0, 1.0, 0.0))),";
    let text = with(
        TREE,
        hinge,
        &format!("{hinge}\n            (name: \"elbow\", parent: \"lower\", child: \"hand\", kind: Revolute(axis: (1.0, 0.0, 0.0))),"),
    );
    let text = with(
        &text,
        "(name: \"upper\"),",
        "(name: \"upper\"), (name: \"hand\", mass: 0.5, inertia: (0.001, 0.0, 0.0, 0.001, 0.0, 0.001)),",
    );
    let (line, column) = place(&text, "Tree(");
    expect(&text, line, column, &["skeleton: joint 'elbow' is defined twice"]);
    let text = with(TREE, "(name: \"upper\"),", "(name: \"upper\"), (name: \"upper\"),");
    expect(&text, line, column, &["skeleton: body 'upper' is defined twice"]);
}

#[test]
fn paths_naming_a_dof_body_or_obstacle_that_does_not_exist_name_what_exists() {
    arm_case(
        "{\"shoulder\": -0.04}",
        "{\"elbow\": -0.04}",
        "\"elbow\"",
        &["moment arm about `elbow`", "not a DOF of the skeleton (DOFs: shoulder)"],
    );
    let text = with(TREE, "(body: \"lower\", position", "(body: \"femur\", position");
    let e = error_of(&text);
    let (line, _) = place(&text, "ViaPoints");
    assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
    assert!(
        e.contains("body 'femur' is not in the skeleton (its bodies: upper, lower)"),
        "{e}"
    );
    let wrapped = with(
        TREE,
        "path: ViaPoints(points: [\n                (body: \"upper\", position: (0.02, 0.0, -0.05)),\n                (body: \"lower\", position: (0.02, 0.0, -0.05)),\n            ]),",
        "path: Wrapped(points: [(body: \"upper\", position: (0.02, 0.0, -0.05)), (body: \"lower\", position: (0.02, 0.0, -0.05))],\n                wraps: [(obstacle: \"knee\", range: (0, 1))]),",
    );
    let e = error_of(&wrapped);
    let (line, _) = place(&wrapped, "Wrapped");
    assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
    assert!(e.contains("wrap obstacle 'knee' is not defined"), "{e}");
    let obstacle = with(
        TREE,
        "obstacles: [],",
        "obstacles: [(name: \"knee\", body: \"tibia\", xyz: (0.0, 0.0, 0.0), rpy: (0.0, 0.0, 0.0), shape: Sphere(radius: 0.02))],",
    );
    let e = error_of(&obstacle);
    let (line, _) = place(&obstacle, "\"knee\"");
    assert!(e.starts_with(&format!("arm.ron:{line}:")), "{e}");
    assert!(e.contains("body 'tibia' is not in the skeleton"), "{e}");
}

#[test]
fn tree_bodies_with_impossible_mass_or_inertia_are_rejected() {
    let (line, column) = place(TREE, "Tree(");
    let text = with(TREE, "mass: 1.0", "mass: -1.0");
    expect(
        &text,
        line,
        column,
        &["body 'lower': mass -1 kg must be finite and >= 0"],
    );
    let text = with(TREE, "inertia: (0.01,", "inertia: (-0.01,");
    expect(&text, line, column, &["inertia principal moments", "are not physical"]);
    let text = with(
        TREE,
        ", mass: 1.0, com: (0.0, 0.0, -0.1), inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.001)",
        "",
    );
    expect(
        &text,
        line,
        column,
        &["moves only massless bodies", "give link 'lower'"],
    );
    let text = with(TREE, "axis: (0.0, 1.0, 0.0)", "axis: (0.0, 0.0, 0.0)");
    expect(&text, line, column, &["the axis is the zero vector"]);
}

#[test]
fn a_model_without_muscles_or_with_a_bad_criterion_is_rejected() {
    let start = ARM.find("    muscles: [").unwrap();
    let end = ARM.find("    // The paper's load").unwrap();
    let text = format!("{}    muscles: [],\n{}", &ARM[..start], &ARM[end..]);
    assert!(error_of(&text).contains("a model needs at least one muscle"));
    // at the field, not at the word in the comment above it
    arm_case(
        "power(p: 2.0",
        "power(p: -2.0",
        "criterion: power",
        &["p must be a number >= 1"],
    );
}

/// The paper's excitation and active-state stages on an OpenSim muscle (`activation:
/// Happee1994(...)` in a `Schutte1993` entry): a time constant that is not a positive number, an
/// unknown stage kind and an unknown field are errors at their place, naming what was expected.
#[test]
fn bad_activation_stages_of_an_opensim_muscle_are_errors_at_their_place() {
    let ws = "WintersStark(fmax: 500.0, force_velocity: Tangent(max_shortening_velocity: 1.0),\n                series_elastic: Exponential(stretch_at_fmax: 0.01))";
    let stages = "activation: Happee1994(excitation_time: 0.04, activation_time: 0.0144, deactivation_time: 0.0535)";
    let schutte = format!("Schutte1993(max_isometric_force: 118.0, optimal_fiber_length: 0.1446, {stages})");
    let base = with(TREE, ws, &schutte);
    Model::from_ron(&base, "arm.ron").unwrap();
    for (from, to) in [
        ("excitation_time: 0.04", "excitation_time: 0.0"),
        ("activation_time: 0.0144", "activation_time: -0.0144"),
        ("deactivation_time: 0.0535", "deactivation_time: inf"),
    ] {
        let text = with(&base, from, to);
        let value_at = text.find(to).unwrap() + to.find(": ").unwrap() + 2;
        let (line, column) = offset_place(&text, value_at);
        expect(&text, line, column, &[POSITIVE, "got"]);
    }
    let text = with(&base, "Happee1994(", "Happee1995(");
    let (line, column) = place(&text, "Happee1995");
    expect(
        &text,
        line,
        column,
        &["`Happee1995`", "expected either `OpenSim` or `Happee1994`"],
    );
    let text = with(&base, "excitation_time", "excitation_tim");
    let (line, column) = place(&text, "excitation_tim");
    expect(
        &text,
        line,
        column,
        &[
            "unknown field `excitation_tim` in `Happee1994`",
            "expected one of",
            "excitation_time, activation_time",
        ],
    );
}
