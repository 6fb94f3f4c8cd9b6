//! # Tutorial 13: the CE/SE stage by quadrature instead of time steps
//!
//! Most of a dynamic solve is spent simulating each muscle's contractile and series elastic
//! elements over one sample interval (the bounds at u = 0 and 1 and the active-state search).
//! For a Winters-Stark muscle without force-length relation or parallel element the CE
//! velocity depends on the series elastic stretch alone, so over an interval (musculotendon
//! length linear in time) the stretch obeys an autonomous equation that relaxes to a known
//! equilibrium. `ContractionMethod::StretchQuadrature` solves it through the time it takes,
//! with 16 evaluations of the curves instead of 45-80 Kutta-Merson steps of five
//! (docs/performance.md).
//!
//! This tutorial solves the planar arm's fast reach three ways (the paper's Kutta-Merson at
//! 1e-9, the quadrature, which is the default, and the reference Kutta-Merson at 1e-12) and prints the evaluations each
//! needed and how far each force is from the reference's.
//!
//! Run: `cargo run --release --example 13_stretch_quadrature`.

use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::muscle::ContractionMethod;
use myoinverse::{Model, Motion};

fn main() -> myoinverse::Result<()> {
    let model = Model::from_file("models/planar_arm/planar_arm.ron")?;
    let motion = Motion::minimum_jerk(model.dof_names(), &[0.2, 0.5], &[0.9, 1.4], 0.2, 0.5, 0.01, 0.9)?;
    let run = |contraction| {
        solve(
            &model,
            &motion,
            &InverseOptions {
                contraction,
                ..Default::default()
            },
        )
    };
    let reference = run(Some(ContractionMethod::Reference))?;
    let per_muscle_and_sample = (reference.samples() * model.muscles.len()) as f64;
    // a Kutta-Merson step evaluates the curves five times; the quadrature counts evaluations
    let report = |name: &str, s: &Solution, evaluations_per_step: f64| {
        let worst = s
            .force
            .iter()
            .zip(&reference.force)
            .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
            .fold(0.0, f64::max);
        println!(
            "{name:<20} simulations per muscle and sample {:.2}, evaluations {:>6.1}, worst force vs reference {worst:.1e}",
            s.diagnostics.muscle_simulations as f64 / per_muscle_and_sample,
            evaluations_per_step * s.diagnostics.muscle_integration_steps as f64 / per_muscle_and_sample,
        );
    };
    report("Kutta-Merson 1e-9", &run(Some(ContractionMethod::KuttaMerson))?, 5.0);
    report(
        "stretch quadrature",
        &run(Some(ContractionMethod::StretchQuadrature))?,
        1.0,
    );
    Ok(())
}
