//! The CE/SE integrators against the reference (Kutta-Merson at 1e-12,
//! `ContractionMethod::Reference`) on the bundled motions: every force and bound of the solves.
//! The exponential Rosenbrock method must agree to 1e-8 relative (plus the search's
//! resolution); the paper's Kutta-Merson at 1e-9 (the default before the quadrature, and still
//! for muscles it does not apply to) is only reported (it is off by up to 2e-5).

mod common;

use common::synergists;
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::muscle::ContractionMethod;
use myoinverse::{Model, Motion};

/// The exponential method's solve, the stretch quadrature's and the reference's; Kutta-Merson
/// at 1e-9's worst relative force difference from the reference is printed.
fn all(model: &Model, motion: &Motion) -> (Solution, Solution, Solution) {
    let run = |contraction: Option<ContractionMethod>| {
        solve(
            model,
            motion,
            &InverseOptions {
                contraction,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let reference = run(Some(ContractionMethod::Reference));
    let default = run(Some(ContractionMethod::KuttaMerson));
    let (e, _) = worst(&default.force, &reference.force, 1.0);
    let samples = default.samples() as f64 * model.muscles.len() as f64;
    eprintln!(
        "Kutta-Merson 1e-9 (the paper's): force worst relative {e:.2e}; simulations per muscle and sample {:.2}, \
         integration steps {:.1}",
        default.diagnostics.muscle_simulations as f64 / samples,
        default.diagnostics.muscle_integration_steps as f64 / samples
    );
    (
        run(Some(ContractionMethod::ExponentialRosenbrock)),
        run(Some(ContractionMethod::StretchQuadrature)),
        reference,
    )
}

/// Largest |fast - reference| / max(|reference|, floor) over a column set, with where.
fn worst(fast: &[f64], reference: &[f64], floor: f64) -> (f64, usize) {
    fast.iter()
        .zip(reference)
        .enumerate()
        .filter(|(_, (a, b))| a.is_finite() || b.is_finite())
        .map(|(k, (a, b))| ((a - b).abs() / b.abs().max(floor), k))
        .fold((0.0, 0), |best, x| if x.0 > best.0 { x } else { best })
}

/// The fast solve's forces and bounds within 1e-8 relative of the reference's, plus the
/// resolution of the active-state search: it finds A to 1e-10 (either integrator), which moves
/// the next samples' forces by up to dF/dA x 1e-10 ~ 1e-10 Fmax, so each difference is allowed
/// 1e-8 |F| + 1e-9 Fmax (N). Returns the largest difference over that allowance.
fn agreement(name: &str, model: &Model, fast: &Solution, reference: &Solution) -> f64 {
    report(name, model, fast, reference);
    let n = model.muscles.len();
    let mut worst: f64 = 0.0;
    for (a, b) in [
        (&fast.force, &reference.force),
        (&fast.force_lb, &reference.force_lb),
        (&fast.force_ub, &reference.force_ub),
    ] {
        for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
            let fmax = model.muscles[k % n].dynamics.max_isometric_force();
            assert!(
                x.is_finite() && y.is_finite(),
                "{name}: sample {} muscle {}",
                k / n,
                k % n
            );
            worst = worst.max((x - y).abs() / (1e-8 * y.abs() + 1e-9 * fmax));
        }
    }
    // the option takes effect: the two integrators do not give the same bits
    assert_ne!(
        fast.force_lb, reference.force_lb,
        "{name}: the reference mode changed nothing"
    );
    assert_eq!(fast.status, reference.status, "{name}");
    worst
}

fn report(name: &str, model: &Model, fast: &Solution, reference: &Solution) {
    let n = model.muscles.len();
    let samples = fast.samples() as f64 * n as f64;
    let (f, r) = (&fast.diagnostics, &reference.diagnostics);
    eprintln!(
        "{name}: simulations per muscle and sample {:.2} fast, {:.2} reference; integration steps {:.1}, {:.1}",
        f.muscle_simulations as f64 / samples,
        r.muscle_simulations as f64 / samples,
        f.muscle_integration_steps as f64 / samples,
        r.muscle_integration_steps as f64 / samples
    );
    for (what, a, b) in [
        ("force", &fast.force, &reference.force),
        ("force_lb", &fast.force_lb, &reference.force_lb),
        ("force_ub", &fast.force_ub, &reference.force_ub),
    ] {
        let (e, k) = worst(a, b, 1.0);
        eprintln!(
            "{name}: {what} worst relative {e:.2e} at sample {} muscle {} ({} N, Fmax {} N)",
            k / n,
            k % n,
            b[k],
            model.muscles[k % n].dynamics.max_isometric_force()
        );
    }
}

#[test]
fn fast_and_reference_forces_agree_on_the_paper_arm() {
    let model = Model::happee1994_arm();
    let (_, motion, _) = common::reference_movement();
    let (fast, quadrature, reference) = all(&model, &motion);
    let worst = agreement("paper arm", &model, &fast, &reference);
    assert!(worst <= 1.0, "paper arm: {worst} of the allowance");
    let worst = agreement("paper arm, quadrature", &model, &quadrature, &reference);
    assert!(worst <= 1.0, "paper arm, quadrature: {worst} of the allowance");
}

#[test]
fn fast_and_reference_forces_agree_on_the_planar_arm_and_its_138_synergists() {
    for copies in [1, 23] {
        let model = synergists::planar_arm_copies(copies, 0.003, 11);
        let motion = synergists::fast_reach(&model);
        let (fast, quadrature, reference) = all(&model, &motion);
        let name = format!("planar arm x{copies}");
        let worst = agreement(&name, &model, &fast, &reference);
        assert!(worst <= 1.0, "{name}: {worst} of the allowance");
        let name = format!("planar arm x{copies}, quadrature");
        let worst = agreement(&name, &model, &quadrature, &reference);
        assert!(worst <= 1.0, "{name}: {worst} of the allowance");
    }
}

/// DAS3's 138 Schutte1993 elements over the first samples of the bundled anteflexion. They
/// have no stretch equation, so the quadrature method integrates them as the default
/// Kutta-Merson does, bit for bit; the default's, the exponential method's and the implicit
/// SDIRK4's differences from the reference are printed (measured: Kutta-Merson 1.75e-3
/// relative, the exponential method 1.8e-6, SDIRK4 at 1e-11 m 4.8e-7 with 4,400 evaluations
/// per muscle and sample against Kutta-Merson's 330: docs/performance.md, "An implicit
/// integrator for OpenSim's fibres, tried"). The implicit method keeps the solve's statuses.
/// Verner's 6(5) pair with the zero fibre velocity located (`ContractionMethod::Verner`) keeps
/// them and meets the reference's forces within the allowance of `agreement` (measured:
/// relative 1.4e-10 at worst, against Kutta-Merson's 5.6e-6).
#[test]
fn the_quadrature_leaves_das3_to_the_default_integrator() {
    use myoinverse::shoulder;
    let model = shoulder::shoulder().unwrap();
    let motion = shoulder::anteflexion(&model).unwrap();
    let motion = motion.window(Some(0.0), Some(0.05)).unwrap();
    let (fast, quadrature, reference) = all(&model, &motion);
    let run = |contraction| {
        solve(
            &model,
            &motion,
            &InverseOptions {
                contraction: Some(contraction),
                ..Default::default()
            },
        )
        .unwrap()
    };
    let default = run(ContractionMethod::KuttaMerson);
    assert_eq!(default.force, quadrature.force, "DAS3");
    assert_eq!(default.force_lb, quadrature.force_lb, "DAS3");
    report("DAS3, Kutta-Merson", &model, &default, &reference);
    report("DAS3, exponential", &model, &fast, &reference);
    // the option reaches OpenSim's muscles: the reference differs from the default
    assert_ne!(default.force_lb, reference.force_lb);
    let implicit = run(ContractionMethod::Sdirk);
    report("DAS3, SDIRK4", &model, &implicit, &reference);
    assert_eq!(implicit.status, reference.status, "DAS3, SDIRK4");
    assert!(implicit.force.iter().all(|f| f.is_finite()), "DAS3, SDIRK4");
    // Verner's 6(5) pair with the zero fibre velocity located meets the reference's forces
    // (its bounds are reported, not asserted: docs/performance.md, "Verner's 6(5) pair with
    // the kink located")
    let verner = run(ContractionMethod::Verner);
    report("DAS3, Verner", &model, &verner, &reference);
    assert_eq!(verner.status, reference.status, "DAS3, Verner");
    let n = model.muscles.len();
    let worst = verner
        .force
        .iter()
        .zip(&reference.force)
        .enumerate()
        .map(|(k, (x, y))| {
            (x - y).abs() / (1e-8 * y.abs() + 1e-9 * model.muscles[k % n].dynamics.max_isometric_force())
        })
        .fold(0.0f64, f64::max);
    eprintln!("DAS3, Verner: forces within {worst:.2e} of the allowance 1e-8 |F| + 1e-9 Fmax");
    assert!(worst <= 1.0, "DAS3, Verner: {worst} of the allowance");
}
