//! The DAS3 shoulder's constraint elements (docs/shoulder.md): on a reduced shoulder (ten DAS3
//! elements, the scapulothoracic contacts, the conoid and the glenohumeral cone, made from the
//! bundled model's spec) the solution is checked against equilibria computed here by hand, and
//! the bundled shoulder solves the start of the bundled anteflexion feasibly. In the forward
//! model: the contact Jacobian against finite differences of the gap, a reduced shoulder's
//! forward run against inverse dynamics, and the round trip of the anteflexion's start, with the
//! paper's discrete analogue and the path one.

use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::model::spec::{ActivationSpec, DynamicsSpec, SkeletonSpec};
use myoinverse::shoulder::{self, cone_reading, half_angles};
use myoinverse::skeleton::KinematicTree;
use myoinverse::{Model, Motion};
use nalgebra::{Point3, Vector3};

const REDUCED: [&str; 10] = [
    "delt_scap_4",
    "delt_clav_2",
    "supra_2",
    "infra_3",
    "subscap_5",
    "serr_ant_8",
    "trap_scap_6",
    "rhomboid_3",
    "lev_scap_1",
    "pect_min_2",
];

const THORAX_CENTRE: [f64; 3] = [0.0, -0.1486, 0.0591];
const THORAX_RADII: [f64; 3] = [0.147, 0.2079, 0.0944];

/// A motion that holds pose `q` for three samples 10 ms apart (no velocity, no acceleration).
fn held(model: &Model, q: &[f64]) -> Motion {
    let n = q.len();
    Motion {
        dof_names: model.dof_names().to_vec(),
        time: vec![0.0, 0.01, 0.02],
        position: q.repeat(3),
        velocity: vec![0.0; 3 * n],
        acceleration: vec![0.0; 3 * n],
        external: vec![0.0; 3 * n],
    }
}

fn tree_of(spec: &myoinverse::model::ModelSpec) -> KinematicTree {
    match &spec.skeleton {
        SkeletonSpec::Tree(t) => t.build().unwrap(),
        _ => panic!("DAS3 has a tree skeleton"),
    }
}

/// World position of `p` (body frame, m) of body `b` at pose q.
fn world(model: &Model, q: &[f64], b: usize, p: [f64; 3]) -> Point3<f64> {
    let mut data = model.skeleton.new_data();
    model.skeleton.kinematics(q, &mut data);
    data.body_poses[b] * Point3::from(p)
}

/// The outward unit normal of the thorax ellipsoid at the surface point nearest to x (world =
/// thorax frame), by bisection on t in y_i = r_i^2 x_i / (r_i^2 + t).
fn thorax_normal(x: &Point3<f64>) -> Vector3<f64> {
    let rel: Vec<f64> = (0..3).map(|i| x[i] - THORAX_CENTRE[i]).collect();
    let g = |t: f64| -> f64 {
        (0..3)
            .map(|i| (THORAX_RADII[i] * rel[i] / (THORAX_RADII[i].powi(2) + t)).powi(2))
            .sum::<f64>()
            - 1.0
    };
    let rmin = THORAX_RADII.iter().cloned().fold(f64::INFINITY, f64::min);
    let (mut lo, mut hi) = (-rmin * rmin + 1e-15, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    let y: Vec<f64> = (0..3)
        .map(|i| THORAX_RADII[i].powi(2) * rel[i] / (THORAX_RADII[i].powi(2) + t))
        .collect();
    Vector3::new(
        y[0] / THORAX_RADII[0].powi(2),
        y[1] / THORAX_RADII[1].powi(2),
        y[2] / THORAX_RADII[2].powi(2),
    )
    .normalize()
}

#[test]
fn reduced_shoulder_balances_by_hand_with_contacts_conoid_and_cone() {
    let mut spec = shoulder::shoulder_spec().unwrap();
    spec.muscles.retain(|m| REDUCED.contains(&m.name.as_str()));
    // no muscle of the ten crosses the elbow or the forearm: a forearm and hand of 1 mg (the
    // tree needs some mass there) leave those DOFs almost without load (~1e-8 N m)
    if let SkeletonSpec::Tree(t) = &mut spec.skeleton {
        for b in t
            .bodies
            .iter_mut()
            .filter(|b| ["ulna_r", "radius_r", "hand_r"].contains(&b.name.as_str()))
        {
            b.mass = 1e-6;
            b.com = [0.0; 3];
            b.inertia = [1e-9, 0.0, 0.0, 1e-9, 0.0, 1e-9];
        }
    }
    assert_eq!(spec.muscles.len(), REDUCED.len());
    let tree = tree_of(&spec);
    let alphas = half_angles(&spec, "GH").unwrap();
    let model = Model::from_spec(spec, "<reduced shoulder>").unwrap();
    // the anteflexion's pose at 60 deg elevation (its middle sample)
    let bundled = shoulder::shoulder().unwrap();
    let motion = shoulder::anteflexion(&bundled).unwrap();
    let q: Vec<f64> = motion.q(50).to_vec();
    let options = InverseOptions {
        static_mode: true,
        ..InverseOptions::default()
    };
    let solution = solve(&model, &held(&model, &q), &options).unwrap();
    let names = &solution.constraint_names;
    assert_eq!(names, &["TS.normal", "AI.normal", "conoid.tension"]);
    let (n, m) = (model.muscles.len(), q.len());
    let j = 2;
    let lambda = &solution.constraint_force[j * 3..j * 3 + 3];
    assert!(
        lambda.iter().all(|&l| l >= 0.0),
        "contact forces and tension >= 0: {lambda:?}"
    );
    assert!(
        lambda[0] + lambda[1] > 1.0,
        "the thorax carries part of the load: {lambda:?}"
    );

    // 1. the equations of motion by hand: T - R F - sum_c lambda_c d_c . dP_c/dq = residual
    // (ten elements cannot balance the shoulder girdle: reserves take the rest there, and the
    // residual is that reserve),
    // every derivative by central differences of positions and lengths (h = 1e-6 rad)
    let (scapula, clavicle) = (
        tree.body_index("scapula_r").unwrap(),
        tree.body_index("clavicle_r").unwrap(),
    );
    let mut data = model.skeleton.new_data();
    let mut torque = vec![0.0; m];
    let zeros = vec![0.0; m];
    model
        .skeleton
        .inverse_dynamics(&q, &zeros, &zeros, &zeros, &mut data, &mut torque);
    let ts = [-0.1274, -0.0228, -0.0346];
    let ai = [-0.1257, -0.1223, -0.0275];
    let (co, ci) = ([0.1365, 0.0206, 0.0136], [-0.0536, -0.0009, -0.0266]);
    let n_ts = thorax_normal(&world(&model, &q, scapula, ts));
    let n_ai = thorax_normal(&world(&model, &q, scapula, ai));
    let length = |q: &[f64]| (world(&model, q, scapula, ci) - world(&model, q, clavicle, co)).norm();
    // the muscles' moment arms are the model's (OpenSim's method for wrapping paths, which
    // differs from -dl/dq by up to 0.4 % for serratus over the thorax ellipsoid): the elements
    // are what is checked here
    model.skeleton.kinematics(&q, &mut data);
    let arms: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut r = vec![0.0; m];
            model.muscles[i].path.evaluate(&q, &data, &mut r);
            r
        })
        .collect();
    let h = 1e-6;
    let mut worst = 0.0f64;
    for k in 0..m {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[k] += h;
        qm[k] -= h;
        let dp = |p: [f64; 3]| (world(&model, &qp, scapula, p) - world(&model, &qm, scapula, p)) / (2.0 * h);
        let mut delivered = lambda[0] * n_ts.dot(&dp(ts)) + lambda[1] * n_ai.dot(&dp(ai));
        delivered += lambda[2] * -(length(&qp) - length(&qm)) / (2.0 * h);
        for i in 0..n {
            delivered += solution.at(&solution.force, j, i) * arms[i][k];
        }
        let residual = solution.residual[j * m + k];
        let miss = (torque[k] - delivered - residual).abs();
        worst = worst.max(miss);
        assert!(
            miss < 1e-6 * (1.0 + torque[k].abs()),
            "DOF {k}: T {} delivered {delivered} residual {residual}",
            torque[k]
        );
    }
    eprintln!("largest miss of the hand-computed equations of motion: {worst:.2e} N m");

    // 2. the GH reaction on the scapula by hand: at rest the humerus-forearm subtree is held
    // by the scapula, gravity and the muscles' pulls: reaction on the scapula = m g + sum F p
    let subtree: Vec<usize> = ["humerus_1", "humerus_2", "humerus_r", "ulna_r", "radius_r", "hand_r"]
        .iter()
        .map(|b| tree.body_index(b).unwrap())
        .collect();
    let mass: f64 = subtree.iter().map(|&b| tree.bodies()[b].mass).sum();
    let mut reaction = mass * tree.gravity();
    model.skeleton.kinematics(&q, &mut data);
    let mut polyline = Vec::new();
    for i in 0..n {
        model.muscles[i].path.polyline(&data, &mut polyline);
        let f = solution.at(&solution.force, j, i);
        for w in polyline.windows(2) {
            let (a, b) = (subtree.contains(&w[0].body), subtree.contains(&w[1].body));
            if a != b {
                // the force on the subtree's end points along the segment, away from it
                let (inside, outside) = if a { (&w[0], &w[1]) } else { (&w[1], &w[0]) };
                reaction += f * (outside.position - inside.position).normalize();
            }
        }
    }
    let pose = data.body_poses[scapula].rotation;
    let axis = (pose * Vector3::new(-0.982, 0.118, 0.150)).normalize();
    let reading = cone_reading(solution.cone(j, 0), alphas).unwrap();
    assert!(
        (reading.axial - reaction.dot(&axis)).abs() < 1e-6 * reaction.norm(),
        "axial part: recorded {} by hand {}",
        reading.axial,
        reaction.dot(&axis)
    );
    assert!((reading.magnitude - reaction.norm()).abs() < 1e-6 * reaction.norm());
    assert!(
        reading.usage <= 1.0 + 1e-6,
        "the reaction inside its cone: usage {}",
        reading.usage
    );
}

#[test]
fn the_cone_axis_points_from_the_humeral_head_into_the_glenoid() {
    // the humeral head centre (the GH joint's origin in the scapula frame) lies lateral of the
    // scapula's medial border (TS, AI): the glenoid's normal (0.982, -0.118, -0.150) points from
    // the glenoid towards the head, and the cone's axis (the head's push on the scapula) is its
    // opposite
    let spec = shoulder::shoulder_spec().unwrap();
    let tree = tree_of(&spec);
    let gh = match &spec.skeleton {
        SkeletonSpec::Tree(t) => t.joints.iter().find(|j| j.name == "gh1").unwrap().xyz,
        _ => unreachable!(),
    };
    let medial = Vector3::new(-0.1274 - 0.1257, -0.0228 - 0.1223, -0.0346 - 0.0275) / 2.0;
    let outwards = Vector3::from(gh) - medial;
    let normal = Vector3::new(0.982, -0.118, -0.150);
    assert!(outwards.normalize().dot(&normal) > 0.8);
    let axis = spec
        .constraints
        .iter()
        .find_map(|c| match c {
            myoinverse::constraint::ConstraintSpec::JointReaction { axis, body, .. } => {
                assert_eq!(tree.body_index(body), tree.body_index("scapula_r"));
                Some(Vector3::from(*axis))
            }
            _ => None,
        })
        .unwrap();
    assert!((axis.normalize() + normal.normalize()).norm() < 1e-12);
}

#[test]
fn bundled_shoulder_solves_the_start_of_the_anteflexion_feasibly() {
    let model = shoulder::shoulder().unwrap();
    let spec = shoulder::shoulder_spec().unwrap();
    let alphas = half_angles(&spec, "GH").unwrap();
    let motion = shoulder::anteflexion(&model).unwrap();
    let motion = motion.window(Some(0.0), Some(0.05)).unwrap();
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let d = &solution.diagnostics;
    // clarabel may stop just short of its tight tolerances (`inaccurate(AlmostSolved)`, the
    // first sample here); the answer must still meet the equations, the bounds and the cone
    assert!(d.infeasible.is_empty() && d.faults.is_empty(), "{solution}");
    let worst = solution.residual.iter().fold(0.0f64, |w, r| w.max(r.abs()));
    assert!(worst < 1e-6, "residual {worst}");
    for j in 0..solution.samples() {
        let u = solution.constraint_names.len();
        let lambda = &solution.constraint_force[j * u..(j + 1) * u];
        assert!(lambda.iter().all(|&l| l >= -1e-9), "sample {j}: {lambda:?}");
        let r = cone_reading(solution.cone(j, 0), alphas).unwrap();
        assert!(r.axial > 0.0 && r.usage <= 1.0 + 1e-6, "sample {j}: {r:?}");
    }
    let table = solution.to_table();
    for r in 0..3 {
        let column = table.column(&format!("GH.cone_s{r}")).unwrap();
        for (j, v) in column.iter().enumerate() {
            assert_eq!(*v, solution.cone(j, 0)[r]);
        }
    }
}

#[test]
fn series_figures_are_written_and_bad_series_are_errors() {
    use myoinverse::plot::{plot_series, PlotOptions, SeriesPanel};
    let dir = std::env::temp_dir().join(format!("myoinverse-shoulder-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let time = [0.0, 0.01, 0.02];
    let good = [SeriesPanel {
        y_label: "force (N)".into(),
        series: (0..8)
            .map(|k| (format!("s{k}"), vec![k as f64, 1.0, f64::NAN]))
            .collect(),
    }];
    let out = dir.join("series.svg");
    plot_series(&time, &good, &out, &PlotOptions::default()).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("s7") && text.contains("force (N)"));
    let short = [SeriesPanel {
        y_label: "x".into(),
        series: vec![("short".into(), vec![1.0])],
    }];
    assert!(plot_series(&time, &short, &dir.join("bad.svg"), &PlotOptions::default()).is_err());
    assert!(plot_series(&time, &[], &dir.join("none.svg"), &PlotOptions::default()).is_err());
    assert!(plot_series(&time, &good, &dir.join("bad.txt"), &PlotOptions::default()).is_err());
    assert!(!dir.join("bad.svg").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The bundled shoulder's anteflexion motion.
fn anteflexion(model: &Model) -> Motion {
    shoulder::anteflexion(model).unwrap()
}

#[test]
fn the_contact_jacobian_is_the_gradient_of_the_gap() {
    // the forward model holds TS and AI by J q'' = -J' q' - ..., with J the contact's
    // generalised-force column: it must be d gap / dq, checked by central differences at
    // three poses of the anteflexion
    use myoinverse::constraint::ConstraintSet;
    let model = shoulder::shoulder().unwrap();
    let motion = anteflexion(&model);
    let m = model.dof_names().len();
    let contacts = &model.constraints[..2];
    assert_eq!(contacts.iter().map(|c| c.name()).collect::<Vec<_>>(), ["TS", "AI"]);
    let set = ConstraintSet::new(contacts, model.muscles.len(), m).unwrap();
    let mut sample = set.new_sample();
    let mut data = model.skeleton.new_data();
    let gap = |q: &[f64], c: usize, data: &mut myoinverse::skeleton::SkeletonData| {
        model.skeleton.kinematics(q, data);
        contacts[c].gap(data, 0).unwrap()
    };
    let mut worst = 0.0f64;
    for j in [0, 50, 100] {
        let q = motion.q(j).to_vec();
        model.skeleton.kinematics(&q, &mut data);
        set.fill_sample(&data, &[], &mut sample).unwrap();
        let mut column = 0;
        for c in 0..2 {
            let mut dense = vec![0.0; m];
            for &k in &set.layout().spans[c] {
                dense[k] = sample.columns[column];
                column += 1;
            }
            for k in 0..m {
                let h = 1e-6;
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let fd = (gap(&qp, c, &mut data) - gap(&qm, c, &mut data)) / (2.0 * h);
                worst = worst.max((fd - dense[k]).abs());
                assert!(
                    (fd - dense[k]).abs() < 1e-8,
                    "sample {j}, contact {c}, DOF {k}: column {} finite difference {fd}",
                    dense[k]
                );
            }
            // the motion keeps the points on the thorax (to 0.5 mm, the fit of the rhythm)
            assert!(gap(&q, c, &mut data).abs() < 5e-4);
        }
    }
    eprintln!("largest |J - d gap/dq|: {worst:.2e} m/rad");
}

#[test]
fn a_reduced_shoulder_moves_forward_with_its_contacts_held_by_the_equations_of_motion() {
    // ten DAS3 elements at the anteflexion's 60 deg pose, at rest, inputs 0.2, the conoid's
    // tension prescribed at 20 N: the arm sinks and the girdle slides on the thorax; at every
    // output sample the forward q'' with its multipliers must satisfy inverse dynamics,
    // ID(q, q', q'') = R F + J_TS^T lambda_TS + J_AI^T lambda_AI - T dl_conoid/dq, with the J
    // and dl/dq by central differences of the gap and the length
    use myoinverse::forward::{simulate, Inputs, PrescribedForce, SimulationOptions};
    let mut spec = shoulder::shoulder_spec().unwrap();
    spec.muscles.retain(|m| REDUCED.contains(&m.name.as_str()));
    let tree = tree_of(&spec);
    let model = Model::from_spec(spec, "<reduced shoulder>").unwrap();
    let (n, m) = (model.muscles.len(), model.dof_names().len());
    let bundled = shoulder::shoulder().unwrap();
    let q0 = anteflexion(&bundled).q(50).to_vec();
    let inputs = Inputs {
        muscle_names: model.muscle_names(),
        time: vec![0.0],
        values: vec![0.2; n],
    };
    let mut options = SimulationOptions::new(m, 0.005, 0.05);
    options.initial_position = q0;
    options.prescribed = vec![PrescribedForce::new("conoid.tension", &[0.0], &[20.0]).unwrap()];
    let sim = simulate(&model, &inputs, &options).unwrap();
    assert_eq!(sim.constraint_names, ["TS.normal", "AI.normal", "conoid.tension"]);
    assert_eq!(sim.cone_names, ["GH"]);
    let (scapula, clavicle) = (
        tree.body_index("scapula_r").unwrap(),
        tree.body_index("clavicle_r").unwrap(),
    );
    let (co, ci) = ([0.1365, 0.0206, 0.0136], [-0.0536, -0.0009, -0.0266]);
    let length = |q: &[f64]| (world(&model, q, scapula, ci) - world(&model, q, clavicle, co)).norm();
    let mut data = model.skeleton.new_data();
    let gap = |q: &[f64], c: usize, data: &mut myoinverse::skeleton::SkeletonData| {
        model.skeleton.kinematics(q, data);
        model.constraints[c].gap(data, 0).unwrap()
    };
    let mut worst = 0.0f64;
    for j in 0..sim.motion.samples() {
        let (q, qd, qdd) = (
            sim.motion.q(j),
            sim.motion.qd(j),
            &sim.motion.acceleration[j * m..(j + 1) * m],
        );
        let lambda = &sim.constraint_force[j * 3..j * 3 + 3];
        assert!(lambda.iter().all(|&l| l >= 0.0), "sample {j}: {lambda:?}");
        assert_eq!(lambda[2], 20.0);
        for c in 0..2 {
            if sim.contact_active[j * 2 + c] {
                assert!(sim.contact_gap[j * 2 + c].abs() < 1e-3, "sample {j}");
            } else {
                assert_eq!(lambda[c], 0.0);
            }
        }
        let mut tau = vec![0.0; m];
        model
            .skeleton
            .inverse_dynamics(q, qd, qdd, &vec![0.0; m], &mut data, &mut tau);
        let h = 1e-6;
        for k in 0..m {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[k] += h;
            qm[k] -= h;
            let mut delivered = sim.torque[j * m + k];
            for c in 0..2 {
                delivered += lambda[c] * (gap(&qp, c, &mut data) - gap(&qm, c, &mut data)) / (2.0 * h);
            }
            delivered -= lambda[2] * (length(&qp) - length(&qm)) / (2.0 * h);
            let miss = (tau[k] - delivered).abs();
            worst = worst.max(miss);
            assert!(
                miss < 1e-6 * (1.0 + tau[k].abs()),
                "sample {j}, DOF {k}: ID {} delivered {delivered}",
                tau[k]
            );
        }
        // the GH reaction is read along the way (a check, not a constraint)
        assert!(sim.cone(j, 0)[0].is_finite());
    }
    assert!(
        sim.motion.q(sim.motion.samples() - 1) != sim.motion.q(0),
        "nothing moved"
    );
    eprintln!(
        "largest miss of the equations of motion: {worst:.2e} N m; {} contact switches",
        sim.contact_switches
    );
}

#[test]
fn the_round_trip_of_the_start_of_the_anteflexion_reproduces_it() {
    // the bundled shoulder (138 elements): the inverse of the first 0.08 s with muscle
    // dynamics, then its inputs simulated forward with TS and AI as unilateral contacts and
    // the conoid as a tie at its length in the motion; the longer runs are in
    // examples/09_shoulder.rs's study
    use myoinverse::compare::round_trip;
    let model = shoulder::shoulder().unwrap();
    let spec = shoulder::shoulder_spec().unwrap();
    let alphas = half_angles(&spec, "GH").unwrap();
    let motion = anteflexion(&model).window(Some(0.0), Some(0.08)).unwrap();
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    assert!(solution.diagnostics.infeasible.is_empty());
    let trip = round_trip(&model, &solution, &motion).unwrap();
    let sim = &trip.simulation;
    // measured: a start transient in the first 10 ms (the inverse's first sample has other
    // contact and conoid forces than the next: TS 40 -> 20 N, conoid 23 -> 44 N) turns the
    // clavicle about its axis (SC_x) by 0.5 deg; after it the error grows slowly
    assert!(
        trip.max_position_error < 2e-2,
        "largest angle error {} rad",
        trip.max_position_error
    );
    let m = model.dof_names().len();
    let error = |j: usize| -> Vec<f64> { (0..m).map(|k| sim.motion.q(j)[k] - motion.q(j)[k]).collect() };
    let (first, last) = (error(1), error(motion.samples() - 1));
    let growth = first
        .iter()
        .zip(&last)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    assert!(growth < 5e-3, "the error grew by {growth} rad after the first 10 ms");
    // the contact forces forward against the inverse's (N): within a few N of 20-40 N
    assert!(
        trip.constraint_rms[..2].iter().all(|&r| r < 2.0),
        "{:?}",
        trip.constraint_rms
    );
    // the conoid, a tie at its length in the motion, carries what the inverse found (23-44 N)
    assert_eq!(sim.contact_names, ["TS", "AI", "conoid"]);
    assert!(trip.constraint_rms[2] < 2.0, "conoid: {:?}", trip.constraint_rms);
    // AI pressed and the conoid taut throughout; TS, which the inverse unloads to about 0 N
    // from 0.02 s, may lift off where the inverse's force is small
    let u = solution.constraint_names.len();
    for j in 0..sim.motion.samples() {
        let active = &sim.contact_active[j * 3..j * 3 + 3];
        assert!(active[1] && active[2], "sample {j}: AI released or the conoid slack");
        let ts = solution.constraint_force[j * u];
        assert!(
            active[0] || ts < 2.0,
            "sample {j}: TS released where the inverse has {ts} N"
        );
    }
    // the motion's start is within 0.5 mm of the thorax; the stabilisation takes it onto it
    assert!(sim.contact_gap.iter().all(|g| g.abs() < 5e-4));
    for j in 0..sim.motion.samples() {
        let r = cone_reading(sim.cone(j, 0), alphas).unwrap();
        assert!(r.axial > 0.0 && r.usage < 1.0, "sample {j}: {r:?}");
    }
    eprintln!(
        "round trip of 0.08 s: largest angle error {:.2e} rad (growth after 10 ms {growth:.2e}), contact force \
         RMS {:?} N, {} evaluations",
        trip.max_position_error, trip.constraint_rms, sim.evaluations
    );
}

/// The bundled motions are smooth fits of the source rhythm (models/das3/make_motions.py): the
/// scapula's TS and AI must still lie on the thorax ellipsoid, within 0.5 mm of it along the
/// ellipsoid's radius (|F| = |sum ((x - c) / r)^2 - 1| below 2 x 0.5 mm / 94 mm, the smallest
/// radius), on every sample (measured: |F| <= 3.6e-3, about 0.17 mm).
#[test]
fn bundled_motions_keep_the_scapula_on_the_thorax() {
    let model = shoulder::shoulder().unwrap();
    let scapula = tree_of(&shoulder::shoulder_spec().unwrap())
        .body_index("scapula_r")
        .unwrap();
    let points = [[-0.1274, -0.0228, -0.0346], [-0.1257, -0.1223, -0.0275]];
    for (name, text) in [
        ("anteflexion", shoulder::ANTEFLEXION_MOT),
        ("abduction", shoulder::ABDUCTION_MOT),
    ] {
        let motion = shoulder::motion_from_storage(&model, text, name, shoulder::MOTION_LAMBDA).unwrap();
        let n = motion.dof_names.len();
        let mut worst = 0.0f64;
        for j in 0..motion.samples() {
            let q = &motion.position[j * n..(j + 1) * n];
            for p in points {
                let x = world(&model, q, scapula, p);
                let f: f64 = (0..3)
                    .map(|i| ((x[i] - THORAX_CENTRE[i]) / THORAX_RADII[i]).powi(2))
                    .sum();
                worst = worst.max((f - 1.0).abs());
            }
        }
        assert!(worst < 2.0 * 0.0005 / 0.0944, "{name}: |F| up to {worst}");
    }
}

/// Both bundled motions with muscle dynamics, whole: every sample feasible without reserves
/// (the issue asks for 95 %), torque residual below 1e-6 N m, contact and conoid forces >= 0,
/// the GH reaction inside its cone; every one of the 138 elements with the paper's excitation
/// and active-state stages (E at lag 2, A at lag 1, the fibre length at lag 0, the input three
/// samples behind the force) and DAS3's activation time constants.
#[test]
fn bundled_shoulder_solves_both_motions_with_muscle_dynamics() {
    let model = shoulder::shoulder().unwrap();
    assert_eq!(model.muscles.len(), 138);
    for muscle in &model.muscles {
        let layout = muscle.dynamics.layout();
        let states: Vec<_> = layout.states.iter().map(|s| (s.name, s.lag)).collect();
        assert_eq!(
            states,
            [("excitation", 2), ("active_state", 1), ("fiber_length", 0)],
            "{}",
            muscle.name
        );
        assert_eq!((layout.input_lag, layout.input_time), (3, 1.5), "{}", muscle.name);
    }
    let spec = shoulder::shoulder_spec().unwrap();
    let staged = spec
        .muscles
        .iter()
        .filter(|m| match &m.dynamics {
            DynamicsSpec::Schutte1993(s) => match s.activation {
                ActivationSpec::Happee1994(h) => {
                    h.excitation_time.0 == 0.04
                        && (0.006..=0.027).contains(&h.activation_time.0)
                        && (0.032..=0.084).contains(&h.deactivation_time.0)
                }
                ActivationSpec::OpenSim => false,
            },
            _ => false,
        })
        .count();
    assert_eq!(staged, 138, "DAS3's tact 6.1-26.4 ms, tdeact 32.7-83.5 ms, T_ne 40 ms");
    let spec = shoulder::shoulder_spec().unwrap();
    let alphas = half_angles(&spec, "GH").unwrap();
    for (name, text) in [
        ("anteflexion", shoulder::ANTEFLEXION_MOT),
        ("abduction", shoulder::ABDUCTION_MOT),
    ] {
        let motion = shoulder::motion_from_storage(&model, text, name, shoulder::MOTION_LAMBDA).unwrap();
        let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
        let d = &solution.diagnostics;
        assert!(d.infeasible.is_empty(), "{name}: {:?}", d.infeasible);
        assert!(d.max_residual < 1e-6, "{name}: residual {}", d.max_residual);
        let u = solution.constraint_names.len();
        for j in 0..solution.samples() {
            let lambda = &solution.constraint_force[j * u..(j + 1) * u];
            assert!(lambda.iter().all(|&l| l >= -1e-9), "{name} sample {j}: {lambda:?}");
            let r = cone_reading(solution.cone(j, 0), alphas).unwrap();
            assert!(r.axial > 0.0 && r.usage <= 1.0 + 1e-6, "{name} sample {j}: {r:?}");
        }
        // a fault is a recovered inversion (force moved to its bound); at most a few in 13,938
        assert!(d.faults.len() <= 3, "{name}: {} faults", d.faults.len());
    }
}

/// The round trip of a part of the abduction where the prescribed conoid tension let the girdle
/// drift (0.5-0.6 s, 60-75 deg of elevation), solved by itself: with the conoid as a tie at its
/// length in the motion the inputs reproduce the motion. The bound, 3e-2 rad, is about twice
/// the error measured with the paper's stages in the muscles (1.7e-2 rad: the start transient of
/// a window solved from stationary muscle states, whose first two samples need reserves, and the
/// open loop's bias; 5.3e-3 with the one-stage activation) and a third of what the conoid's
/// tension prescribed gives over the same window (9.3e-2 rad; docs/shoulder.md, "The round
/// trip"): the test tells the two treatments apart.
#[test]
fn the_round_trip_of_the_abduction_with_the_conoid_as_a_tie_reproduces_it() {
    use myoinverse::compare::{round_trip_with, Ties};
    let model = shoulder::shoulder().unwrap();
    let spec = shoulder::shoulder_spec().unwrap();
    let alphas = half_angles(&spec, "GH").unwrap();
    let whole = shoulder::abduction(&model).unwrap();
    let motion = whole.window(Some(0.5), Some(0.6)).unwrap();
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    // the window starts from stationary muscle states, and the paper's stages put the input
    // three samples behind the force: the first two forces after the start can barely move,
    // and the girdle's torques change faster there (the whole motion, started in its hold,
    // has no such sample)
    assert!(
        solution.diagnostics.infeasible.iter().all(|(_, t, _)| *t < 0.5 + 0.025),
        "{:?}",
        solution.diagnostics.infeasible
    );
    let trip = round_trip_with(&model, &solution, &motion, Ties::Length).unwrap();
    let sim = &trip.simulation;
    assert_eq!(sim.contact_names, ["TS", "AI", "conoid"]);
    let rms = trip.dof_rms_error.iter().cloned().fold(0.0f64, f64::max);
    eprintln!(
        "abduction 0.5-0.6 s, conoid as a tie: largest angle error {:.2e} rad, largest RMS {rms:.2e} rad, forces \
         RMS {:?} N, {} switches, {} evaluations",
        trip.max_position_error, trip.constraint_rms, sim.contact_switches, sim.evaluations
    );
    assert!(
        trip.max_position_error < 3e-2,
        "largest angle error {} rad",
        trip.max_position_error
    );
    // TS, AI and the conoid carry about 50, 120 and 170-250 N here; forward within 60 N RMS
    // of the inverse's (measured 13.6, 20.8 and 49.6 N, mostly the window's start, where the
    // inverse needed reserves; 4.4, 2.6 and 4.6 N with the one-stage activation)
    assert!(
        trip.constraint_rms.iter().all(|&r| r < 60.0),
        "{:?}",
        trip.constraint_rms
    );
    assert!(sim.constraint_force.iter().all(|&l| l >= 0.0));
    assert!(
        sim.contact_active.iter().all(|&a| a),
        "a contact released or the conoid slack"
    );
    for j in 0..sim.motion.samples() {
        let r = cone_reading(sim.cone(j, 0), alphas).unwrap();
        assert!(r.axial > 0.0 && r.usage < 1.0, "sample {j}: {r:?}");
    }
}

/// The first 0.3 s of the anteflexion with the paper's discrete analogue and with the path one
/// (`discrete: path` in every element's stages): the path's inputs simulated forward stay
/// closer to the motion (measured 0.21 deg against 0.62 deg with the bundled stress criterion;
/// 0.47 against 1.29 with squared activations; docs/shoulder.md), since holding A over the
/// fibre's interval biases the paper analogue's inputs along the lightly held forearm; both
/// solve every sample without a fault.
#[test]
fn the_path_analogues_round_trip_of_the_anteflexion_stays_closer_than_the_papers() {
    use myoinverse::compare::round_trip;
    use myoinverse::muscle::DiscreteAnalogue;
    let trip = |analogue| {
        let model = Model::load_with_discrete("models/das3/das3_shoulder.ron", analogue).unwrap();
        let motion = anteflexion(&model).window(Some(0.0), Some(0.3)).unwrap();
        let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
        let d = &solution.diagnostics;
        assert!(d.infeasible.is_empty() && d.faults.is_empty(), "{}", analogue.name());
        round_trip(&model, &solution, &motion)
            .unwrap()
            .max_position_error
            .to_degrees()
    };
    let (paper, path) = (trip(DiscreteAnalogue::Paper), trip(DiscreteAnalogue::Path));
    println!("largest angle error over 0.3 s: paper {paper:.2} deg, path {path:.2} deg");
    assert!(path < 0.6 * paper && path < 0.8, "paper {paper} deg, path {path} deg");
}

/// Input spikes (an input more than 0.15 above or below both neighbours) of a solution.
fn spikes(solution: &myoinverse::inverse::Solution) -> usize {
    let n = solution.muscle_names.len();
    let u = |j: usize, i: usize| solution.input[j * n + i];
    (1..solution.samples().saturating_sub(1))
        .flat_map(|j| (0..n).map(move |i| (j, i)))
        .filter(|&(j, i)| {
            let (a, b, c) = (u(j - 1, i), u(j, i), u(j + 1, i));
            a.is_finite() && c.is_finite() && ((b - a > 0.15 && b - c > 0.15) || (a - b > 0.15 && c - b > 0.15))
        })
        .count()
}

/// Why the bundled shoulder shares by squared stresses and not by the import's squared
/// activations: with muscle dynamics an element's activation (F - F_lb) / (F_ub - F_lb) is
/// measured from its dynamic bounds, so the sharing among synergists follows their states
/// and the inputs ring. On the anteflexion: 138 spikes against 13 (measured), and the round
/// trip's forearm 10.8 deg against 3.8 deg (docs/shoulder.md, "The round trip").
#[test]
fn squared_activations_make_the_shoulders_inputs_ring_where_squared_stresses_do_not() {
    use myoinverse::criterion::CriterionSpec;
    let stress = shoulder::shoulder().unwrap();
    let activation = shoulder::shoulder()
        .unwrap()
        .with_criterion(CriterionSpec::parse("power(p: 2.0, normalise: activation)").unwrap())
        .unwrap();
    let count = |model: &Model| {
        let solution = solve(model, &anteflexion(model), &InverseOptions::default()).unwrap();
        assert!(solution.diagnostics.infeasible.is_empty());
        spikes(&solution)
    };
    let (s, a) = (count(&stress), count(&activation));
    println!("input spikes over the anteflexion: squared stresses {s}, squared activations {a}");
    assert!(a > 5 * s.max(1) && s < 30, "stress {s}, activation {a}");
}

/// The round trip of the whole bundled anteflexion (1 s, the conoid as a tie): the inputs found
/// reproduce the motion, the girdle and the humerus within 0.5 deg (0.28 measured), the largest
/// error on the forearm within 5 deg (3.76 deg measured, the pronation at 1 s: the open loop's
/// drift on a DOF no constraint holds, from a torque bias of 0.12 % of its muscle torque), the
/// contact and conoid forces within 2 N RMS of the inverse's (0.70, 0.67, 1.09 N measured).
/// With squared activations the forearm reached 10.8 deg, with the paper's analogue 31.6. The
/// slowest test here (about 300 000 evaluations of the model, 1.5 min).
#[test]
fn the_round_trip_of_the_whole_anteflexion_reproduces_it() {
    use myoinverse::compare::round_trip;
    let model = shoulder::shoulder().unwrap();
    let motion = anteflexion(&model);
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let trip = round_trip(&model, &solution, &motion).unwrap();
    let dofs = model.dof_names();
    let errors: Vec<String> = dofs
        .iter()
        .zip(&trip.dof_max_error)
        .map(|(d, e)| format!("{d} {:.2}", e.to_degrees()))
        .collect();
    println!(
        "largest error per DOF (deg): {}; forces RMS {:?} N",
        errors.join(", "),
        trip.constraint_rms
    );
    assert!(trip.simulation.stopped.is_none(), "{:?}", trip.simulation.stopped);
    for (d, e) in dofs.iter().zip(&trip.dof_max_error) {
        let bound = if d.starts_with("EL") || d.starts_with("PS") {
            5.0
        } else {
            0.5
        };
        assert!(e.to_degrees() < bound, "{d}: {} deg", e.to_degrees());
    }
    assert!(
        trip.constraint_rms.iter().all(|&r| r < 2.0),
        "{:?}",
        trip.constraint_rms
    );
}
