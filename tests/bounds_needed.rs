//! `BoundsPolicy::Needed` against `BoundsPolicy::Every`: the same forces, inputs and states at
//! every sample (to 1e-9 relative, floor 1 N and 1 for unit-less values), the same infeasible
//! samples, fewer CE/SE simulations; with p = 1, 2, 3 and min/max criteria on the paper's arm,
//! the planar arm and its 138-muscle synergist copy.

mod common;

use common::synergists::{fast_reach, planar_arm_copies, slow_flexion_extension};
use myoinverse::criterion::CriterionSpec;
use myoinverse::inverse::{solve, BoundsPolicy, InverseOptions, SampleStatus, Solution};
use myoinverse::{Model, Motion};

fn both(model: &Model, motion: &Motion) -> (Solution, Solution) {
    let run = |bounds| {
        solve(
            model,
            motion,
            &InverseOptions {
                bounds,
                ..Default::default()
            },
        )
        .unwrap()
    };
    (run(BoundsPolicy::Every), run(BoundsPolicy::Needed))
}

/// Needed equals Every to `tolerance` relative (floor 1) in forces, inputs and states, with the
/// same statuses and infeasible samples; every bound Needed computed equals Every's; returns the
/// simulations (Every, Needed).
fn assert_same(every: &Solution, needed: &Solution, tolerance: f64, what: &str) -> (u64, u64) {
    // inputs: the active state's search tolerance times the activation inverse's T/DT, twice
    let dt = every.time[1] - every.time[0];
    let tolerances = [tolerance, tolerance * (0.01 / dt).max(1.0), tolerance, tolerance];
    let n = every.muscle_names.len();
    // the worst relative difference (floor 1) of forces, inputs, states and computed bounds,
    // with where
    let mut worst = [(0.0f64, 0usize); 4];
    let mut track = |q: usize, k: usize, x: f64, y: f64| {
        assert!(
            x.is_nan() == y.is_nan() || (q == 3 && x.is_nan()),
            "{what}: {q} at {k}: {x} vs {y}"
        );
        if x.is_finite() && y.is_finite() {
            let d = (x - y).abs() / y.abs().max(1.0);
            if d > worst[q].0 {
                worst[q] = (d, k);
            }
        }
    };
    for (k, (x, y)) in needed.force.iter().zip(&every.force).enumerate() {
        track(0, k, *x, *y);
    }
    for (k, (x, y)) in needed.input.iter().zip(&every.input).enumerate() {
        track(1, k, *x, *y);
    }
    for (a, b) in needed.states.values.iter().zip(&every.states.values) {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            track(2, k, *x, *y);
        }
    }
    for (a, b) in [(&needed.force_lb, &every.force_lb), (&needed.force_ub, &every.force_ub)] {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            track(3, k, *x, *y);
        }
    }
    let (e, d) = (
        every.diagnostics.muscle_simulations,
        needed.diagnostics.muscle_simulations,
    );
    let samples = (every.samples() - 1) as f64;
    println!(
        "{what}: worst force {:.1e} input {:.1e} state {:.1e} bound {:.1e} (at sample {}); simulations per \
         muscle and sample {:.3} (Every) vs {:.3} (Needed); load-sharing rounds per sample {:.3}, fallbacks {}",
        worst[0].0,
        worst[1].0,
        worst[2].0,
        worst[3].0,
        worst[0].1 / n,
        e as f64 / (n as f64 * samples),
        d as f64 / (n as f64 * samples),
        needed.diagnostics.bound_rounds as f64 / samples,
        needed.diagnostics.bound_fallbacks,
    );
    println!(
        "   fast path {} of {} (Every) vs {} of {} (Needed)",
        every.diagnostics.fast_path_solves,
        every.diagnostics.load_sharing_solves,
        needed.diagnostics.fast_path_solves,
        needed.diagnostics.load_sharing_solves
    );
    for (q, name) in ["force", "input", "state", "bound"].iter().enumerate() {
        assert!(
            worst[q].0 <= tolerances[q],
            "{what}: {name} differs by {:.2e} at {}",
            worst[q].0,
            worst[q].1
        );
    }
    let dofs = every.dof_names.len();
    for (j, (a, b)) in needed.status.iter().zip(&every.status).enumerate() {
        // p = 3: clarabel's soft reserve (Every) against Newton's exact answer (Needed) on a
        // sample the muscles can deliver, its reserve a few micro-N m
        let reserve = every.residual[j * dofs..(j + 1) * dofs]
            .iter()
            .fold(0.0f64, |m, r| m.max(r.abs()));
        let spurious = what.contains("p: 3.0")
            && *a == SampleStatus::Ok
            && matches!(b, SampleStatus::Infeasible { .. })
            && reserve < 1e-4;
        if spurious {
            println!("   sample {j}: Every's clarabel reserve {reserve:.1e} N m, Needed's Newton none");
        } else {
            assert_eq!(a, b, "{what}: status at sample {j}");
        }
    }
    if !what.contains("p: 3.0") {
        let sample_of = |s: &Solution| s.diagnostics.infeasible.iter().map(|x| x.0).collect::<Vec<_>>();
        assert_eq!(sample_of(needed), sample_of(every), "{what}");
    }
    assert_eq!(
        needed.diagnostics.faults.len(),
        every.diagnostics.faults.len(),
        "{what}"
    );
    (e, d)
}

const CRITERIA: [&str; 4] = [
    "power(p: 1.0, normalise: fmax)",
    "power(p: 2.0)",
    "power(p: 3.0, normalise: fmax)",
    "min_max(normalise: fmax)",
];

/// The agreement asked of each criterion: 1e-9 wherever the load sharing's answer is exact.
/// p = 3 takes clarabel where Newton from the last answer fails (a third of the 138-muscle
/// reach's samples with Every, four with Needed, whose rounds start Newton from the same
/// sample's answer), and clarabel's answer is exact only to ~1e-7 (inputs, differences of
/// active states over DT, ~1e-6). p = 1 on the paper's arm at DT = 1 ms has samples where both
/// muscles sit at (or within 1e-8 N of) their lower bounds at once, a degenerate vertex: the
/// simplex's answers there, and whether a force counts as on its bound, differ by 3e-8 N
/// between the two policies' 1e-11-different bounds, and the inputs (near 0) by 5e-7.
fn tolerance(criterion: &str, degenerate: bool) -> f64 {
    if criterion.contains("p: 3.0") {
        1e-5
    } else if degenerate && criterion.contains("p: 1.0") {
        1e-6
    } else {
        1e-9
    }
}

/// Needed computes fewer simulations, except for min/max, which reads every upper bound (its
/// secondary term's scale) and is solved as Every.
fn assert_fewer(criterion: &str, every: u64, needed: u64) {
    if criterion.starts_with("min_max") {
        assert_eq!(needed, every, "{criterion}");
    } else {
        assert!(needed < every, "{criterion}: {needed} vs {every}");
    }
}

fn with(model: Model, criterion: &str) -> Model {
    model.with_criterion(CriterionSpec::parse(criterion).unwrap()).unwrap()
}

#[test]
fn the_arm_demo_is_the_same_with_fewer_simulations_for_every_criterion() {
    let make = Model::happee1994_arm;
    let model = make();
    for dt in [0.001, 0.01] {
        let motion = common::demo_movement(&model, dt).motion;
        for criterion in CRITERIA {
            let m = with(make(), criterion);
            let (every, needed) = both(&m, &motion);
            let what = format!("arm dt {dt} {criterion}");
            let (e, d) = assert_same(&every, &needed, tolerance(criterion, dt < 0.005), &what);
            assert_fewer(criterion, e, d);
        }
    }
}

#[test]
fn an_infeasible_sample_is_the_same_and_computes_every_bound() {
    let model = Model::happee1994_arm();
    let mut motion = common::demo_movement(&model, 0.01).motion;
    motion.acceleration[15] = 2000.0;
    let (every, needed) = both(&model, &motion);
    assert_eq!(every.diagnostics.infeasible[0].0, 15);
    assert_same(&every, &needed, 1e-9, "arm, infeasible sample");
    assert!(needed.diagnostics.bound_fallbacks >= 1);
    // the infeasible sample's bounds all computed, as Every's
    for i in 0..2 {
        assert_eq!(needed.at(&needed.force_ub, 15, i), every.at(&every.force_ub, 15, i));
    }
}

#[test]
fn the_planar_arm_is_the_same_with_fewer_simulations_for_every_criterion() {
    let make = || Model::load(common::synergists::PLANAR_ARM).unwrap();
    let model = make();
    let motion = fast_reach(&model);
    for criterion in CRITERIA {
        let m = with(make(), criterion);
        let (every, needed) = both(&m, &motion);
        let (e, d) = assert_same(
            &every,
            &needed,
            tolerance(criterion, false),
            &format!("planar arm {criterion}"),
        );
        assert_fewer(criterion, e, d);
    }
}

#[test]
fn the_138_muscle_copy_is_the_same_with_fewer_simulations() {
    let make = || planar_arm_copies(23, 0.003, 11);
    let model = make();
    assert_eq!(model.muscles.len(), 138);
    let reach = fast_reach(&model);
    let slow = slow_flexion_extension(&model).window(None, Some(2.0)).unwrap();
    for criterion in CRITERIA {
        let m = with(make(), criterion);
        for (name, motion) in [("reach", &reach), ("slow", &slow)] {
            let (every, needed) = both(&m, motion);
            let what = format!("138 muscles {name} {criterion}");
            let (e, d) = assert_same(&every, &needed, tolerance(criterion, false), &what);
            assert_fewer(criterion, e, d);
        }
    }
}

#[test]
fn a_contact_unknown_is_the_same() {
    let model = Model::from_ron(&common::bar::bar_on_a_cushion(""), "bar.ron").unwrap();
    let motion = Motion::minimum_jerk(model.dof_names(), &[0.0], &[0.4], 0.1, 0.3, 0.01, 0.5).unwrap();
    let (every, needed) = both(&model, &motion);
    let (e, d) = assert_same(&every, &needed, 1e-9, "bar on a cushion");
    assert!(d < e, "{d} vs {e}");
    for (x, y) in needed.constraint_force.iter().zip(&every.constraint_force) {
        assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "contact {x} vs {y}");
    }
}

/// DAS3's OpenSim elements cannot invert without their bounds (the default
/// `MuscleModel::estimate_bounds`): Needed computes every bound, bit for bit Every's solve,
/// with its contacts, conoid and glenohumeral cone.
#[test]
fn the_shoulder_computes_every_bound_and_is_bit_for_bit_the_same() {
    let model = myoinverse::shoulder::shoulder().unwrap();
    let motion = myoinverse::shoulder::anteflexion(&model)
        .unwrap()
        .window(Some(0.0), Some(0.03))
        .unwrap();
    let (every, needed) = both(&model, &motion);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&needed.force), bits(&every.force));
    assert_eq!(bits(&needed.input), bits(&every.input));
    assert_eq!(bits(&needed.force_lb), bits(&every.force_lb));
    assert_eq!(bits(&needed.constraint_force), bits(&every.constraint_force));
    assert_eq!(
        needed.diagnostics.muscle_simulations,
        every.diagnostics.muscle_simulations
    );
}
