//! Constraint elements in the load sharing: each against a hand-computed static equilibrium,
//! the fast path against clarabel alone, and the RON syntax with its errors.

use myoinverse::constraint::{ConstraintElement, ConstraintSet, ConstraintSpec, SampleConstraints};
use myoinverse::criterion::{CriterionSpec, MuscleTerms};
use myoinverse::geometry::{MusclePath, PathPoint, ViaPointPath};
use myoinverse::load_sharing::{LoadSharing, LoadSharingSettings, MomentArms, Sharing, SharingStatus};
use myoinverse::skeleton::{KinematicTree, Skeleton, TreeSpec};
use myoinverse::{Error, Model};

use nalgebra::{Point3, Vector3};

const G: f64 = 9.80665;

fn tree(text: &str) -> KinematicTree {
    ron::from_str::<TreeSpec>(text).unwrap().build().unwrap()
}

fn element(tree: &KinematicTree, text: &str) -> Box<dyn ConstraintElement> {
    ron::from_str::<ConstraintSpec>(text).unwrap().build(tree).unwrap()
}

/// A muscle straight from a point of one body to a point of another.
fn muscle(tree: &KinematicTree, from: (&str, [f64; 3]), to: (&str, [f64; 3])) -> ViaPointPath {
    let p = |(b, x): (&str, [f64; 3])| PathPoint::new(tree.body_index(b).unwrap(), Point3::from(x));
    ViaPointPath::new(tree, vec![p(from), p(to)]).unwrap()
}

/// The outcome of one static sample (q at rest, gravity only).
struct Shared {
    forces: Vec<f64>,
    unknowns: Vec<f64>,
    sample: SampleConstraints,
    /// The second solve of the same sample (the fast path's chance, warm from the first).
    second: Sharing,
}

/// Shares the static load at pose `q` over `muscles` (force bounds [0, 1000] N) and `elements`
/// with `criterion`; the sample is solved twice so that the fast path may answer the second.
fn share(
    tree: &KinematicTree,
    muscles: &[ViaPointPath],
    elements: &[Box<dyn ConstraintElement>],
    q: &[f64],
    criterion: &str,
    fast_path: bool,
) -> Shared {
    let (n, m) = (muscles.len(), tree.dof_count());
    let mut data = tree.new_data();
    let zero = vec![0.0; m];
    let mut torque = vec![0.0; m];
    tree.inverse_dynamics(q, &zero, &zero, &zero, &mut data, &mut torque);
    let spans: Vec<&[usize]> = muscles.iter().map(|p| p.spanned_dofs()).collect();
    let mut arms = MomentArms::with_pattern(m, &spans);
    let mut polylines = vec![Vec::new(); n];
    let mut column = vec![0.0; m];
    for (i, p) in muscles.iter().enumerate() {
        p.evaluate(q, &data, &mut column);
        arms.set_column(i, &column);
        p.polyline(&data, &mut polylines[i]);
    }
    let set = ConstraintSet::new(elements, n, m).unwrap();
    let mut sample = set.new_sample();
    set.fill_sample(&data, &polylines, &mut sample).unwrap();
    let names: Vec<String> = (0..n).map(|i| format!("m{i}")).collect();
    let c = CriterionSpec::parse(criterion)
        .unwrap()
        .build(&names, tree.dof_names())
        .unwrap();
    let terms: Vec<MuscleTerms> = (0..n)
        .map(|_| MuscleTerms::stationary(1000.0, None, None, 0.0, 1000.0))
        .collect();
    let settings = LoadSharingSettings {
        fast_path,
        ..Default::default()
    };
    let mut sharing = LoadSharing::with_constraints(&arms, c.as_ref(), set.layout(), settings).unwrap();
    let (mut forces, mut unknowns, mut reserves) = (vec![0.0; n], vec![0.0; set.unknowns()], vec![0.0; m]);
    let mut second = None;
    for _ in 0..2 {
        let out = sharing
            .solve_constrained(
                &arms,
                &torque,
                &terms,
                c.as_ref(),
                &sample,
                &mut forces,
                &mut unknowns,
                &mut reserves,
            )
            .unwrap();
        assert_eq!(out.status, SharingStatus::Solved);
        second = Some(out);
    }
    // the equations of motion hold: R F + C lambda = T - tau_known
    let mut delivered = vec![0.0; m];
    arms.torque(&forces, &mut delivered);
    let mut at = 0;
    for (j, span) in set.layout().spans.iter().enumerate() {
        for &k in span {
            delivered[k] += sample.columns[at] * unknowns[j];
            at += 1;
        }
    }
    for k in 0..m {
        let residual = delivered[k] + sample.known[k] - torque[k];
        assert!(
            residual.abs() < 1e-9 * (1.0 + torque[k].abs()),
            "DOF {k}: residual {residual}"
        );
    }
    Shared {
        forces,
        unknowns,
        sample,
        second: second.unwrap(),
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// The fast path (when it answers) and clarabel alone give the same forces and unknowns.
fn same_with_and_without_fast_path(a: &Shared, b: &Shared, tol: f64) {
    assert!(!b.second.fast);
    for (x, y) in a
        .forces
        .iter()
        .chain(&a.unknowns)
        .zip(b.forces.iter().chain(&b.unknowns))
    {
        assert!(close(*x, *y, tol), "fast path {x} vs clarabel {y}");
    }
}

// A bar (2 kg, centre of mass 0.5 m from its joint) on a vertical slider ("lift", z) and a
// hinge ("tilt", about y), horizontal at q = 0.
const BAR: &str = r#"(
    bodies: [
        (name: "ground"),
        (name: "slider"),
        (name: "bar", mass: 2.0, com: (0.5, 0.0, 0.0), inertia: (0.001, 0.0, 0.0, 0.2, 0.0, 0.2)),
    ],
    joints: [
        (name: "lift", parent: "ground", child: "slider", kind: Prismatic(axis: (0.0, 0.0, 1.0))),
        (name: "tilt", parent: "slider", child: "bar", kind: Revolute(axis: (0.0, 1.0, 0.0))),
    ],
)"#;

#[test]
fn a_bar_resting_on_an_ellipsoid_with_one_muscle() {
    // The bar's point (0.8, 0, 0) rests on an ellipsoid fixed in the ground, radii (0.3, 0.2,
    // 0.1), at its surface point of parameter 60 degrees in the x-z plane: relative to the
    // centre (0.3 cos 60, 0, 0.1 sin 60) = (0.15, 0, 0.0866), so the centre is
    // (0.65, 0, -0.0866). The outward normal there is the gradient (x/a^2, z/c^2) normalised:
    // n ~ (1.667, 0, 8.660). One muscle pulls the bar's point (0.1, 0, 0) straight up.
    //
    // Statics (M g = 2 * 9.80665 N): lift (z forces):  F + lambda n_z = M g;
    // tilt (moments about y at the hinge, (p x f)_y = -p_x f_z for points on the x axis):
    //   -0.1 F - 0.8 lambda n_z = -0.5 M g.
    // So 0.7 lambda n_z = 0.4 M g: lambda = 4 M g / (7 n_z), F = 3 M g / 7. The problem is
    // square, so any criterion gives this.
    let t = tree(BAR);
    let s60 = 3f64.sqrt() / 2.0;
    let contact = format!(
        "Contact(name: \"rest\", point: (body: \"bar\", position: (0.8, 0.0, 0.0)), \
         surface: (body: \"ground\", xyz: (0.65, 0.0, {}), radii: (0.3, 0.2, 0.1)), weight: 1e-4)",
        -0.1 * s60
    );
    let elements = vec![element(&t, &contact)];
    let muscles = vec![muscle(&t, ("ground", [0.1, 0.0, 0.5]), ("bar", [0.1, 0.0, 0.0]))];
    let normal = Vector3::new(0.15 / 0.09, 0.0, 0.1 * s60 / 0.01).normalize();
    let mg = 2.0 * G;
    let lambda = 4.0 * mg / (7.0 * normal.z);
    let force = 3.0 * mg / 7.0;
    let fast = share(&t, &muscles, &elements, &[0.0, 0.0], "power(p: 2.0)", true);
    assert!((fast.sample.actions[0].direction - normal).norm() < 1e-12);
    assert!(
        close(fast.unknowns[0], lambda, 1e-8),
        "{} vs {lambda}",
        fast.unknowns[0]
    );
    assert!(close(fast.forces[0], force, 1e-8), "{} vs {force}", fast.forces[0]);
    assert!(
        fast.second.fast,
        "the quadratic programme with a bounded unknown has a fast path"
    );
    let slow = share(&t, &muscles, &elements, &[0.0, 0.0], "power(p: 2.0)", false);
    same_with_and_without_fast_path(&fast, &slow, 1e-8);
    // a smooth non-quadratic criterion: same square problem, fast path by Newton
    let cubic = share(&t, &muscles, &elements, &[0.0, 0.0], "power(p: 3.0)", true);
    assert!(close(cubic.unknowns[0], lambda, 1e-8) && close(cubic.forces[0], force, 1e-8));
    assert!(cubic.second.fast);
    // The other way round: a point of the ground under an ellipsoid fixed in the bar, centre
    // (0.65, 0, +0.0866), touching at its parameter -60 degrees. Its outward normal points down,
    // n' = (1.667, 0, -8.660)/|.|; the bar gets the reaction -lambda n', whose z part is the
    // same lambda n_z: the same forces, now through the ellipsoid's (moving) body.
    let mirrored = format!(
        "Contact(name: \"rest\", point: (body: \"ground\", position: (0.8, 0.0, 0.0)), \
         surface: (body: \"bar\", xyz: (0.65, 0.0, {}), radii: (0.3, 0.2, 0.1)), weight: 1e-4)",
        0.1 * s60
    );
    let under = share(
        &t,
        &muscles,
        &[element(&t, &mirrored)],
        &[0.0, 0.0],
        "power(p: 2.0)",
        true,
    );
    let down = Vector3::new(normal.x, 0.0, -normal.z);
    assert!((under.sample.actions[0].direction - down).norm() < 1e-12);
    assert!(close(under.unknowns[0], lambda, 1e-8) && close(under.forces[0], force, 1e-8));
}

// An arm (1.5 kg, centre of mass 0.4 m out) on a hinge about y, horizontal at q = 0; gravity
// given per test.
fn arm(gravity_z: f64, mass: f64, com: f64) -> KinematicTree {
    tree(&format!(
        r#"(
        gravity: (0.0, 0.0, {gravity_z}),
        bodies: [
            (name: "ground"),
            (name: "arm", mass: {mass}, com: ({com}, 0.0, 0.0), inertia: (0.001, 0.0, 0.0, 0.05, 0.0, 0.05)),
        ],
        joints: [(name: "hinge", parent: "ground", child: "arm", kind: Revolute(axis: (0.0, 1.0, 0.0)))],
    )"#
    ))
}

#[test]
fn a_ligament_takes_load_only_in_tension() {
    // Moment arms about y for vertical pulls at x on the arm: (p x f)_y = -x f_z. The lifter
    // pulls up at 0.2 m (r1 = -0.2 m), the depressor down at 0.3 m (r2 = +0.3 m), the ligament
    // up at 0.6 m (c = -0.6 m). Gravity down: T = -0.4 M g. With min F1^2 + F2^2 + w lambda^2,
    // w = 1: the depressor stays at 0 (its unconstrained share is negative), and
    // 2 F1 = mu r1, 2 w lambda = mu c with r1 F1 + c lambda = T give mu = 2 T / (r1^2 + c^2)
    // = -2 M g: F1 = 0.2 M g, lambda = 0.6 M g.
    let mg = 1.5 * G;
    let lifter = |t: &KinematicTree| muscle(t, ("ground", [0.2, 0.0, 0.3]), ("arm", [0.2, 0.0, 0.0]));
    let depressor = |t: &KinematicTree| muscle(t, ("ground", [0.3, 0.0, -0.3]), ("arm", [0.3, 0.0, 0.0]));
    let ligament = |tension: &str| {
        format!(
            "Ligament(name: \"lig\", from: (body: \"arm\", position: (0.6, 0.0, 0.0)), \
             to: (body: \"ground\", position: (0.6, 0.0, 0.4)), tension: {tension})"
        )
    };
    let t = arm(-G, 1.5, 0.4);
    let muscles = vec![lifter(&t), depressor(&t)];
    let unknown = vec![element(&t, &ligament("Unknown(weight: 1.0)"))];
    let fast = share(&t, &muscles, &unknown, &[0.0], "power(p: 2.0)", true);
    assert!(close(fast.unknowns[0], 0.6 * mg, 1e-8), "{:?}", fast.unknowns);
    assert!(
        close(fast.forces[0], 0.2 * mg, 1e-8) && fast.forces[1] == 0.0,
        "{:?}",
        fast.forces
    );
    assert!(fast.second.fast);
    same_with_and_without_fast_path(
        &fast,
        &share(&t, &muscles, &unknown, &[0.0], "power(p: 2.0)", false),
        1e-8,
    );

    // Gravity up: T = +0.4 M g. Pushing would help, but a ligament only pulls: lambda = 0 and
    // F1 = 0, the depressor alone: F2 = T / r2 = 4 M g / 3 (KKT: mu = 2 F2 / r2 > 0, and the
    // slopes -mu r1 and -mu c of the two at their lower bound are > 0).
    let up = arm(G, 1.5, 0.4);
    let muscles_up = vec![lifter(&up), depressor(&up)];
    let unknown_up = vec![element(&up, &ligament("Unknown(weight: 1.0)"))];
    let pushed = share(&up, &muscles_up, &unknown_up, &[0.0], "power(p: 2.0)", true);
    assert_eq!(pushed.unknowns[0], 0.0);
    assert_eq!(pushed.forces[0], 0.0);
    assert!(close(pushed.forces[1], 4.0 * mg / 3.0, 1e-8), "{:?}", pushed.forces);
    same_with_and_without_fast_path(
        &pushed,
        &share(&up, &muscles_up, &unknown_up, &[0.0], "power(p: 2.0)", false),
        1e-8,
    );

    // Passive, slack (length 0.4 m < 0.5 m): no force; the lifter alone, F1 = T / r1 = 2 M g.
    let slack = vec![element(&t, &ligament("Passive(slack_length: 0.5, stiffness: 100.0)"))];
    let s = share(&t, &muscles, &slack, &[0.0], "power(p: 2.0)", true);
    assert!(s.unknowns.is_empty() && s.sample.known == [0.0]);
    assert!(close(s.forces[0], 2.0 * mg, 1e-10));
    // Passive, stretched by 0.05 m at 100 N/m: 5 N at c = -0.6 m, a known -3 N m; the lifter
    // gives the rest, F1 = (0.4 M g - 3) / 0.2.
    let taut = vec![element(&t, &ligament("Passive(slack_length: 0.35, stiffness: 100.0)"))];
    let s = share(&t, &muscles, &taut, &[0.0], "power(p: 2.0)", true);
    assert!(close(s.sample.known[0], -3.0, 1e-12), "{:?}", s.sample.known);
    assert!(close(s.forces[0], (0.4 * mg - 3.0) / 0.2, 1e-10));
}

/// The reaction cone's margin `a.g - |(d1.g / tan alpha1, d2.g / tan alpha2)|` (N) for the
/// force g, with d1 = y and d2 = a x y.
fn margin(axis: &Vector3<f64>, half_angles: (f64, f64), g: &Vector3<f64>) -> f64 {
    let d1 = Vector3::y();
    let d2 = axis.cross(&d1);
    axis.dot(g) - ((d1.dot(g) / half_angles.0.tan()).powi(2) + (d2.dot(g) / half_angles.1.tan()).powi(2)).sqrt()
}

#[test]
fn a_joint_reaction_cone_active_and_inactive() {
    // The arm (2 kg, centre of mass 0.3 m out, horizontal) is held by two lifters: m1 from the
    // ground's (0, 0, 0.3) to the arm's (0.2, 0, 0), m2 from (0.4, 0, 0.2) to (0.1, 0, 0).
    // Their directions on the arm u1 = (-0.2, 0, 0.3)/sqrt(0.13), u2 = (0.3, 0, 0.2)/sqrt(0.13),
    // moment arms about y r_i = -x_i u_iz, and T = -0.3 M g. The forces that hold it form the
    // 1-D family F2 = (T - r1 F1) / r2; min F1^2 + F2^2 gives F_i = r_i T / (r1^2 + r2^2).
    // The hinge's reaction on the ground is g = F1 u1 + F2 u2 - (0, 0, M g) (the arm needs
    // (0, 0, M g) from outside; the muscles give part, the hinge the rest, and the ground
    // feels the opposite).
    let mg = 2.0 * G;
    let t = arm(-G, 2.0, 0.3);
    let muscles = vec![
        muscle(&t, ("ground", [0.0, 0.0, 0.3]), ("arm", [0.2, 0.0, 0.0])),
        muscle(&t, ("ground", [0.4, 0.0, 0.2]), ("arm", [0.1, 0.0, 0.0])),
    ];
    let s = 0.13f64.sqrt();
    let (u1, u2) = (Vector3::new(-0.2, 0.0, 0.3) / s, Vector3::new(0.3, 0.0, 0.2) / s);
    let (r1, r2, torque) = (-0.2 * u1.z, -0.1 * u2.z, -0.3 * mg);
    let f2 = |f1: f64| (torque - r1 * f1) / r2;
    let g = |f1: f64| f1 * u1 + f2(f1) * u2 - Vector3::new(0.0, 0.0, mg);
    let free = r1 * torque / (r1 * r1 + r2 * r2);
    let cost = |f1: f64| f1 * f1 + f2(f1).powi(2);
    let cone = |body: &str, axis: Vector3<f64>, half_angles: (f64, f64)| {
        format!(
            "JointReaction(name: \"rim\", joint: \"hinge\", body: \"{body}\", axis: ({}, {}, {}), \
             reference: (0.0, 1.0, 0.0), half_angles: ({}, {}))",
            axis.x, axis.y, axis.z, half_angles.0, half_angles.1
        )
    };
    let none = share(&t, &muscles, &[], &[0.0], "power(p: 2.0)", true);
    assert!(close(none.forces[0], free, 1e-10) && close(none.forces[1], f2(free), 1e-10));

    // Active: the axis points along the reaction at F1 = free / 2, and the in-plane half-angle
    // is half the angle to the free optimum's reaction, so that the free optimum is outside.
    // The constrained optimum is where the family leaves the cone between the two (the cost is
    // convex along the family): found by bisection on the margin.
    let axis = g(0.5 * free).normalize();
    let angle = axis.dot(&g(free).normalize()).acos();
    let half_angles = (0.3, 0.5 * angle);
    assert!(margin(&axis, half_angles, &g(free)) < 0.0 && margin(&axis, half_angles, &g(0.5 * free)) > 0.0);
    let (mut lo, mut hi) = (0.5 * free, free);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if margin(&axis, half_angles, &g(mid)) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let on_cone = 0.5 * (lo + hi);
    for (body, cone_axis) in [("ground", axis), ("arm", -axis)] {
        // on the ground the reaction is g; on the arm -g, so the axis turns round
        let elements = vec![element(&t, &cone(body, cone_axis, half_angles))];
        let fast = share(&t, &muscles, &elements, &[0.0], "power(p: 2.0)", true);
        assert!(!fast.second.fast, "an active cone goes to clarabel");
        let (f1, f2_lib) = (fast.forces[0], fast.forces[1]);
        assert!(close(f1, on_cone, 1e-7), "{body}: F1 = {f1} N, on the cone {on_cone} N");
        assert!(
            close(f2_lib, f2(on_cone), 1e-7),
            "{body}: F2 = {f2_lib} N vs {}",
            f2(on_cone)
        );
        // on the cone's surface, by the cone inequality written out, and in the library's map
        let m = margin(&axis, half_angles, &g(f1));
        assert!(m.abs() < 1e-7 * mg, "{body}: margin {m} N");
        let (lib_margin, scale) = fast.sample.cones[0].margin(&fast.forces);
        assert!((lib_margin - m).abs() < 1e-9 * scale, "{body}: {lib_margin} vs {m}");
        // no feasible member of the family on a fine grid costs less
        let top = torque / r1;
        for k in 0..=20000 {
            let x = top * k as f64 / 20000.0;
            if margin(&axis, half_angles, &g(x)) >= 0.0 {
                assert!(
                    cost(x) >= cost(f1) * (1.0 - 1e-9),
                    "{body}: F1 = {x} N is feasible and cheaper"
                );
            }
        }
        same_with_and_without_fast_path(
            &fast,
            &share(&t, &muscles, &elements, &[0.0], "power(p: 2.0)", false),
            1e-8,
        );
    }

    // Inactive: a wide cone about the free optimum's reaction changes nothing, and the fast
    // path answers (its optimum lies inside the cone), as clarabel does.
    let wide = vec![element(&t, &cone("ground", g(free).normalize(), (0.4, 0.4)))];
    let fast = share(&t, &muscles, &wide, &[0.0], "power(p: 2.0)", true);
    assert!(fast.second.fast);
    assert!(close(fast.forces[0], free, 1e-10) && close(fast.forces[1], f2(free), 1e-10));
    assert!(fast.sample.cones[0].margin(&fast.forces).0 > 0.0);
    let slow = share(&t, &muscles, &wide, &[0.0], "power(p: 2.0)", false);
    same_with_and_without_fast_path(&fast, &slow, 1e-8);
}

const MODEL: &str = r#"(
    name: "bar_on_a_cushion",
    skeleton: Tree(
        bodies: [
            (name: "ground"),
            (name: "arm", mass: 2.0, com: (0.3, 0.0, 0.0), inertia: (0.001, 0.0, 0.0, 0.05, 0.0, 0.05)),
        ],
        joints: [(name: "hinge", parent: "ground", child: "arm", kind: Revolute(axis: (0.0, 1.0, 0.0)))],
    ),
    muscles: [
        (
            name: "lifter",
            path: ViaPoints(points: [(body: "ground", position: (0.0, 0.0, 0.3)), (body: "arm", position: (0.2, 0.0, 0.0))]),
            dynamics: WintersStark(
                fmax: 1000.0,
                force_velocity: Tangent(max_shortening_velocity: 1.0),
                series_elastic: Exponential(stretch_at_fmax: 0.02),
            ),
        ),
    ],
    constraints: [
        Contact(
            name: "cushion",
            point: (body: "arm", position: (0.8, 0.0, 0.0)),
            surface: (body: "ground", xyz: (0.8, 0.0, -0.1), radii: (0.3, 0.2, 0.1)),
        ),
        Ligament(
            name: "strap",
            from: (body: "arm", position: (0.6, 0.0, 0.0)),
            to: (body: "ground", position: (0.6, 0.0, 0.4)),
            tension: Passive(slack_length: 0.5, stiffness: 100.0),
        ),
        Ligament(
            name: "cord",
            from: (body: "arm", position: (0.5, 0.0, 0.0)),
            to: (body: "ground", position: (0.5, 0.0, 0.4)),
        ),
        JointReaction(
            name: "rim",
            joint: "hinge",
            body: "ground",
            axis: (0.0, 0.0, -1.0),
            reference: (1.0, 0.0, 0.0),
            half_angles: (0.5, 0.4),
        ),
    ],
)"#;

/// The model text with `from` replaced by `to`, parsed: the error and its line.
fn model_error(from: &str, to: &str) -> (String, usize) {
    assert!(MODEL.contains(from), "{from}");
    match Model::from_ron(&MODEL.replacen(from, to, 1), "cushion.ron") {
        Err(Error::ModelSyntax { location, message }) => (message, location.line),
        other => panic!("expected a located error, got {other:?}"),
    }
}

fn line_of(needle: &str) -> usize {
    MODEL[..MODEL.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn constraints_in_the_model_file_and_their_errors() {
    let model = Model::from_ron(MODEL, "cushion.ron").unwrap();
    let names: Vec<&str> = model.constraints.iter().map(|c| c.name()).collect();
    assert_eq!(names, ["cushion", "strap", "cord", "rim"]);
    let set = ConstraintSet::new(&model.constraints, 1, 1).unwrap();
    // the contact's normal force and the cord's tension are unknowns; the strap is passive
    assert_eq!(set.unknown_names(), ["cushion.normal", "cord.tension"]);
    assert_eq!(set.layout().cone_dims, [3]);
    assert_eq!(set.layout().has_upper, [false, false]);
    // the model without constraints still reads (the field defaults to none)
    let start = MODEL.find("    constraints: [").unwrap();
    let plain = format!("{}\n)", &MODEL[..start]);
    assert!(Model::from_ron(&plain, "plain.ron").unwrap().constraints.is_empty());

    let (message, line) = model_error("surface: (body: \"ground\"", "surface: (body: \"thorax\"");
    assert!(message.contains("body `thorax` is not in the skeleton"), "{message}");
    assert_eq!(line, line_of("surface: (body"));
    let (message, line) = model_error("radii: (0.3, 0.2, 0.1)", "radii: (0.3, -0.2, 0.1)");
    assert!(message.contains("greater than zero, got -0.2"), "{message}");
    assert_eq!(line, line_of("radii"));
    let (message, line) = model_error("half_angles: (0.5, 0.4)", "half_angles: (0.5, 1.6)");
    assert!(message.contains("(0, pi/2)") && message.contains("1.6"), "{message}");
    assert_eq!(line, line_of("half_angles"));
    let (message, line) = model_error("joint: \"hinge\"", "joint: \"elbow\"");
    assert!(message.contains("joint `elbow` is not in the skeleton"), "{message}");
    assert_eq!(line, line_of("joint: \"hinge\""));
    let (message, _) = model_error("slack_length: 0.5", "slack_lenght: 0.5");
    assert!(message.contains("unknown field `slack_lenght`"), "{message}");
    let (message, line) = model_error("name: \"cord\"", "name: \"strap\"");
    assert!(message.contains("`strap` is used twice"), "{message}");
    assert_eq!(line, line_of("name: \"cord\""));
    let (message, _) = model_error("axis: (0.0, 0.0, -1.0)", "axis: (1.0, 0.0, 0.0)");
    assert!(message.contains("parallel to the axis"), "{message}");
}

#[test]
fn constraints_need_a_kinematic_tree() {
    let single = r#"(
    name: "one_joint",
    skeleton: SingleJoint(dof: "elbow", inertia: 0.1),
    muscles: [(
        name: "flexor",
        path: ConstantMomentArms(length_at_zero: 0.3, moment_arms: {"elbow": 0.04}),
        dynamics: WintersStark(
            fmax: 1000.0,
            force_velocity: Tangent(max_shortening_velocity: 1.0),
            series_elastic: Exponential(stretch_at_fmax: 0.02),
        ),
    )],
    constraints: [Ligament(name: "cord", from: (body: "a", position: (0.0, 0.0, 0.0)), to: (body: "b", position: (0.0, 0.0, 0.1)))],
)"#;
    match Model::from_ron(single, "one.ron") {
        Err(Error::ModelSyntax { location, message }) => {
            assert!(message.contains("needs a kinematic tree"), "{message}");
            assert_eq!(location.line, 13, "the line of the constraint");
        }
        other => panic!("expected a located error, got {other:?}"),
    }
}

/// Forces and unknowns at each of `poses`, solved in sequence by one load sharing (so the fast
/// path starts from the previous sample), with the number of fast answers.
fn sweep(
    tree: &KinematicTree,
    muscles: &[ViaPointPath],
    elements: &[Box<dyn ConstraintElement>],
    poses: &[f64],
    fast_path: bool,
) -> (Vec<Vec<f64>>, usize, Vec<Vector3<f64>>) {
    let (n, m) = (muscles.len(), tree.dof_count());
    let set = ConstraintSet::new(elements, n, m).unwrap();
    let mut sample = set.new_sample();
    let spans: Vec<&[usize]> = muscles.iter().map(|p| p.spanned_dofs()).collect();
    let mut arms = MomentArms::with_pattern(m, &spans);
    let names: Vec<String> = (0..n).map(|i| format!("m{i}")).collect();
    let c = CriterionSpec::parse("power(p: 2.0)")
        .unwrap()
        .build(&names, tree.dof_names())
        .unwrap();
    let settings = LoadSharingSettings {
        fast_path,
        ..Default::default()
    };
    let mut sharing = LoadSharing::with_constraints(&arms, c.as_ref(), set.layout(), settings).unwrap();
    let terms: Vec<MuscleTerms> = (0..n)
        .map(|_| MuscleTerms::stationary(1000.0, None, None, 0.0, 1000.0))
        .collect();
    let mut data = tree.new_data();
    let (mut torque, mut column, mut polylines) = (vec![0.0; m], vec![0.0; m], vec![Vec::new(); n]);
    let (mut forces, mut unknowns, mut reserves) = (vec![0.0; n], vec![0.0; set.unknowns()], vec![0.0; m]);
    let (mut out, mut fast, mut reactions) = (Vec::new(), 0, Vec::new());
    for &q in poses {
        // a moving arm: q' = 1 rad/s, q'' = -2 rad/s^2
        tree.inverse_dynamics(&[q], &[1.0], &[-2.0], &[0.0], &mut data, &mut torque);
        for (i, p) in muscles.iter().enumerate() {
            p.evaluate(&[q], &data, &mut column);
            arms.set_column(i, &column);
            p.polyline(&data, &mut polylines[i]);
        }
        set.fill_sample(&data, &polylines, &mut sample).unwrap();
        let s = sharing
            .solve_constrained(
                &arms,
                &torque,
                &terms,
                c.as_ref(),
                &sample,
                &mut forces,
                &mut unknowns,
                &mut reserves,
            )
            .unwrap();
        assert_eq!(s.status, SharingStatus::Solved, "q = {q}");
        for cone in &sample.cones {
            let x: Vec<f64> = forces.iter().chain(&unknowns).copied().collect();
            let (margin, scale) = cone.margin(&x);
            assert!(margin >= -1e-9 * scale, "q = {q}: outside the cone by {margin}");
        }
        fast += usize::from(s.fast);
        // the hinge's reaction on the ground, -(f_RNEA - muscle pulls - ligament pull), written
        // out from RNEA's transmitted force and the paths (the ligament is the first action)
        let in_arm = |b: usize| b == 1;
        let mut f = data.transmitted_force(1).unwrap().force;
        for i in 0..n {
            f -= forces[i] * myoinverse::geometry::pull_on(&polylines[i], in_arm).0;
        }
        if let Some(&lambda) = unknowns.first() {
            f -= lambda * sample.actions[0].direction;
        }
        reactions.push(-f);
        out.push(forces.iter().chain(&unknowns).copied().collect());
    }
    (out, fast, reactions)
}

#[test]
fn over_a_movement_the_fast_path_agrees_with_clarabel() {
    // the arm of the ligament test moving through 0.6 rad, with a ligament that pulls and a
    // reaction cone on the ground that binds over part of the movement
    let t = arm(-G, 1.5, 0.4);
    let muscles = vec![
        muscle(&t, ("ground", [0.2, 0.0, 0.3]), ("arm", [0.2, 0.0, 0.0])),
        muscle(&t, ("ground", [0.45, 0.0, 0.25]), ("arm", [0.1, 0.0, 0.0])),
        muscle(&t, ("ground", [0.3, 0.0, -0.3]), ("arm", [0.3, 0.0, 0.0])),
    ];
    let ligament = || {
        element(
            &t,
            "Ligament(name: \"lig\", from: (body: \"arm\", position: (0.6, 0.0, 0.0)), \
             to: (body: \"ground\", position: (0.6, 0.0, 0.4)), tension: Unknown(weight: 1.0))",
        )
    };
    let poses: Vec<f64> = (0..30).map(|k| -0.3 + 0.02 * k as f64).collect();
    // without the cone: the reaction turns with the pose; the cone is put about the reaction
    // at the middle of the movement, with the in-plane half-angle 0.3 of the reaction's turn,
    // so that it binds at both ends
    let (_, _, free) = sweep(&t, &muscles, &[ligament()], &poses, true);
    let axis = free[15].normalize();
    let turn = |g: &Vector3<f64>| axis.dot(&g.normalize()).acos();
    let half = 0.3 * turn(&free[0]).max(turn(&free[29]));
    let cone = format!(
        "JointReaction(name: \"rim\", joint: \"hinge\", body: \"ground\", axis: ({}, {}, {}), \
         reference: (0.0, 1.0, 0.0), half_angles: (0.3, {half}))",
        axis.x, axis.y, axis.z
    );
    let elements = vec![ligament(), element(&t, &cone)];
    let (fast, answered, reactions) = sweep(&t, &muscles, &elements, &poses, true);
    let (slow, none, _) = sweep(&t, &muscles, &elements, &poses, false);
    assert_eq!(none, 0);
    assert!(
        answered > 5 && answered < poses.len() - 5,
        "the fast path answered {answered} of {}",
        poses.len()
    );
    // the cone holds on the reaction written out, on its surface where the free one was outside
    for (k, g) in reactions.iter().enumerate() {
        let m = margin(&axis, (0.3, half), g);
        assert!(m >= -1e-7 * g.norm(), "sample {k}: margin {m}");
        if margin(&axis, (0.3, half), &free[k]) < 0.0 {
            // on the surface to clarabel's tolerance (measured: below 1e-7 relative)
            assert!(m.abs() < 1e-6 * g.norm(), "sample {k}: margin {m} of an active cone");
        }
    }
    for (k, (a, b)) in fast.iter().zip(&slow).enumerate() {
        for (x, y) in a.iter().zip(b) {
            assert!(close(*x, *y, 1e-8), "sample {k}: fast {x} vs clarabel {y}");
        }
    }
}
