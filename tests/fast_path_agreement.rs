//! The load sharing's fast path (no clarabel: the exact active set from the previous sample
//! for p = 2, the simplex from the previous sample's basis for p = 1, the active set in (F, t)
//! for min/max) against clarabel on every
//! sample of the bundled motions: the paper's arm on the demo's movement, the planar arm and
//! its 138-muscle copy on the fast reach and on flexion-extension. Printed: the share of the
//! samples the fast path answered.

mod common;

use common::synergists;
use myoinverse::criterion::CriterionSpec;
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::load_sharing::LoadSharingSettings;
use myoinverse::{Model, Motion};

fn solve_with(model: &Model, motion: &Motion, fast_path: bool, polish: bool, static_mode: bool) -> Solution {
    let load_sharing = LoadSharingSettings {
        fast_path,
        polish,
        ..Default::default()
    };
    let options = InverseOptions {
        load_sharing,
        static_mode,
        ..Default::default()
    };
    solve(model, motion, &options).unwrap()
}

/// The worst force difference over every sample and muscle, relative to max(|F|, 1 N).
fn worst(a: &Solution, b: &Solution) -> f64 {
    a.force
        .iter()
        .zip(&b.force)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// The bundled cases: (name, model, motion, static mode).
fn cases() -> Vec<(String, Model, Motion, bool)> {
    let arm = Model::happee1994_arm();
    let arm_motion = common::demo_movement(&arm, 0.01).motion;
    let planar = || Model::from_file("models/planar_arm/planar_arm.ron").unwrap();
    let p = planar();
    let (reach, slow) = (synergists::fast_reach(&p), synergists::slow_flexion_extension(&p));
    let many = synergists::planar_arm_copies(23, 0.003, 11);
    let many_reach = synergists::fast_reach(&many);
    let many2 = synergists::planar_arm_copies(23, 0.003, 11);
    let many_slow = synergists::slow_flexion_extension(&many2);
    vec![
        ("paper arm".into(), arm, arm_motion, false),
        ("planar arm, fast reach".into(), p, reach, false),
        ("planar arm, flexion-extension".into(), planar(), slow, false),
        ("138 muscles, fast reach".into(), many, many_reach, false),
        ("138 muscles, flexion-extension, static".into(), many2, many_slow, true),
    ]
}

/// Fast path and clarabel (with its exact polish) agree to 1e-8 on every sample; the fast path
/// answers at least `share` of the samples.
fn agree(criterion: &str, share: f64) {
    for (name, model, motion, static_mode) in cases() {
        let model = model.with_criterion(CriterionSpec::parse(criterion).unwrap()).unwrap();
        let fast = solve_with(&model, &motion, true, true, static_mode);
        let clarabel = solve_with(&model, &motion, false, true, static_mode);
        assert_eq!(clarabel.diagnostics.fast_path_solves, 0);
        let d = &fast.diagnostics;
        let answered = d.fast_path_solves as f64 / d.load_sharing_solves as f64;
        let difference = worst(&fast, &clarabel);
        println!(
            "{criterion}, {name}: fast path {}/{} samples ({:.1} %), worst difference {difference:.1e}",
            d.fast_path_solves,
            d.load_sharing_solves,
            100.0 * answered
        );
        assert!(
            fast.diagnostics.infeasible.is_empty() && fast.diagnostics.faults.is_empty(),
            "{name}"
        );
        assert!(
            difference <= 1e-8,
            "{criterion}, {name}: the fast path and clarabel differ by {difference:.1e}"
        );
        assert!(
            answered >= share,
            "{criterion}, {name}: the fast path answered {:.1} %",
            100.0 * answered
        );
    }
}

#[test]
fn p2_fast_path_and_clarabel_agree_on_every_sample() {
    agree("power(p: 2.0, normalise: fmax)", 0.9);
}

#[test]
fn p1_simplex_fast_path_and_clarabel_agree_on_every_sample() {
    agree("power(p: 1.0, normalise: fmax)", 0.9);
}

/// The simplex's vertex against clarabel's own answer without any polish: the same optimum to
/// clarabel's tolerance (criterion values), and the same forces where the vertex is clear.
#[test]
fn p1_simplex_meets_unpolished_clarabel() {
    for (name, model, motion, static_mode) in cases() {
        let model = model
            .with_criterion(CriterionSpec::parse("power(p: 1.0, normalise: fmax)").unwrap())
            .unwrap();
        let fast = solve_with(&model, &motion, true, true, static_mode);
        let raw = solve_with(&model, &motion, false, false, static_mode);
        let difference = worst(&fast, &raw);
        println!("p = 1, {name}: simplex against unpolished clarabel, worst force difference {difference:.1e}");
        assert!(difference <= 1e-5, "{name}: {difference:.1e}");
    }
}

/// Min/max with its default secondary term (eps = 1e-3, strictly convex: the optimum is unique,
/// the non-maximal muscles included): the active set in (F, t) from the previous sample against
/// clarabel polished by the same exact solve from its own answer.
#[test]
fn min_max_fast_path_and_clarabel_agree_on_every_sample() {
    agree("min_max(normalise: fmax)", 0.9);
    agree("min_max(normalise: activation)", 0.9);
}

/// The exact min/max answer against clarabel's own without any polish: the same optimum to
/// clarabel's tolerance, which leaves the muscles below the maximum (fixed only by the
/// secondary term, eps = 1e-3 of the criterion) loose: measured 1e-9 (paper arm) to 5.4e-4
/// (138 near-copies, with dynamics and static alike).
#[test]
fn min_max_exact_meets_unpolished_clarabel() {
    for (name, model, motion, static_mode) in cases() {
        let model = model
            .with_criterion(CriterionSpec::parse("min_max(normalise: fmax)").unwrap())
            .unwrap();
        let fast = solve_with(&model, &motion, true, true, static_mode);
        let raw = solve_with(&model, &motion, false, false, static_mode);
        let difference = worst(&fast, &raw);
        println!("min/max, {name}: exact against unpolished clarabel, worst force difference {difference:.1e}");
        assert!(difference <= 1e-3, "{name}: {difference:.1e}");
    }
}

/// The shoulder's bundled motions (DAS3 with its contacts, the conoid and the GH cone; the
/// model's own criterion), static mode and with muscle dynamics: the fast path (the exact
/// active set where the cone is not at its rim) against clarabel alone on every sample. Found
/// 3.1e-5 N apart on one sample (abduction, static, pronator teres 1 on its bound against just
/// above it) before the active set's bound test took the free value's 1e-9 N as well; and 1e-4
/// apart from the abduction's 98th sample on (dynamic) once the fast path took the samples with
/// fixed elements, where clarabel's answer had stayed unpolished (the refinement from it needed
/// more changes than it was allowed).
#[test]
fn the_shoulder_fast_path_and_clarabel_agree_on_every_sample() {
    use myoinverse::shoulder;
    let model = shoulder::shoulder().unwrap();
    for (name, text) in [
        ("anteflexion", shoulder::ANTEFLEXION_MOT),
        ("abduction", shoulder::ABDUCTION_MOT),
    ] {
        let motion = shoulder::motion_from_storage(&model, text, name, shoulder::MOTION_LAMBDA).unwrap();
        for static_mode in [true, false] {
            let fast = solve_with(&model, &motion, true, true, static_mode);
            let clarabel = solve_with(&model, &motion, false, true, static_mode);
            let d = &fast.diagnostics;
            let difference = worst(&fast, &clarabel);
            println!(
                "shoulder {name}, static {static_mode}: fast path {}/{} samples, worst difference {difference:.1e}",
                d.fast_path_solves, d.load_sharing_solves
            );
            assert!(d.infeasible.is_empty(), "{name}");
            assert!(difference <= 1e-8, "shoulder {name}: {difference:.1e}");
            // with dynamics some elements' tendons stay slack at u = 0 and 1 (both bounds 0 N),
            // which the activation-normalised criterion gives no curvature: fixed, they must not
            // keep the sample from the exact active set (39-41 of 101 samples before)
            assert!(
                d.fast_path_solves * 100 >= 95 * d.load_sharing_solves,
                "shoulder {name}, static {static_mode}: fast path {}/{}",
                d.fast_path_solves,
                d.load_sharing_solves
            );
        }
    }
}
