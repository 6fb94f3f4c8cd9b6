//! # Tutorial 1: reproduce the paper's Figure 4
//!
//! Happee (1994) tested the inverse method on a movement made by forward simulation, so that the
//! "true" forces and neural inputs are known. This example does the same with the bundled
//! two-muscle arm (models/happee1994_arm.ron, the paper's Table 2):
//!
//! 1. **Forward simulation.** Neural inputs u(t) of the anteflexor and the retroflexor, linear
//!    between the rows of an INPUTS file, drive the continuous model: excitation E, active
//!    state A, contractile element and series elastic element of each muscle, and the joint
//!    J θ'' = −B θ' + Σ r F. The result is a motion θ, θ', θ'' — the "measured" movement.
//! 2. **The inverse.** From the motion alone, `inverse::solve` computes the net torque by
//!    inverse dynamics, then at each sample (DT = 10 ms) the dynamic bounds of each muscle's
//!    force from its current states, shares the torque over the muscles by minimising
//!    Σ F² within those bounds, and inverts the muscle model in three stages to get A, E and u.
//! 3. **Comparison.** Net torque delivered (residual), forces against the true forces (the
//!    inverse forces come out slightly lower: it optimises its own criterion), inputs against
//!    the true inputs (each estimate u_k belongs at t_k + 1.5 DT), and the round trip: the inputs
//!    found, simulated forward, must reproduce the movement; and the muscle round trip
//!    (`compare::muscle_round_trip`): the same inputs through the muscles alone along the
//!    motion, whose torque error shows the inverse's own error without the skeleton's open
//!    loop (a zero-mean error within a sample integrates to little; a bias would drift).
//! 4. **The figure**: joint angle, torque, forces with their [F_lb, F_ub] bands, inputs.
//!
//! Run: `cargo run --release --example 01_reproduce_figure4 -- [INPUTS.csv] [OUT_DIR]`
//! (default: models/happee1994_arm.reference_inputs.csv, found by dynamic optimisation as in
//! the paper, and out/tutorial1). Next: tutorial 2 makes the inputs by dynamic
//! optimisation, as the paper did.

use std::path::PathBuf;

use myoinverse::compare::{force_ratios, input_rms, muscle_round_trip, round_trip};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::plot::{plot_solution, PlotOptions};
use myoinverse::Model;

fn main() -> myoinverse::Result<()> {
    let mut args = std::env::args().skip(1);
    let inputs_file = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "models/happee1994_arm.reference_inputs.csv".into()),
    );
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out/tutorial1".into()));
    std::fs::create_dir_all(&out).map_err(|e| myoinverse::Error::io(&out, e))?;

    // The model is read and validated once; a solve never changes it.
    let model = Model::from_file("models/happee1994_arm.ron")?;
    let inputs = Inputs::from_table(&Table::read(&inputs_file)?, &model.muscle_names())?;

    // 1. the "measured" movement, sampled at the inverse's DT
    let dt = 0.01;
    let reference = simulate(&model, &inputs, &SimulationOptions::new(1, dt, 0.7))?;

    // 2. the inverse, from the motion alone
    let solution = solve(&model, &reference.motion, &InverseOptions::default())?;
    println!("{solution}\n");

    // 3. the paper's three claims, and the round trip
    println!("net torque delivered to {:.1e} N m", solution.diagnostics.max_residual);
    for (name, (sum, peak)) in model
        .muscle_names()
        .iter()
        .zip(force_ratios(&solution, &reference.force)?)
    {
        println!("{name:12} inverse / true force: {sum:.3} summed over time, {peak:.3} at the peak");
    }
    println!(
        "inputs against the true inputs: RMS {:.4}",
        input_rms(&solution, &inputs)?
    );
    let trip = round_trip(&model, &solution, &reference.motion)?;
    println!(
        "round trip: the inputs found reproduce the angle to {:.4} rad",
        trip.max_position_error
    );
    // the same inputs through the muscles alone, the arm held on the motion: the torque error
    // is timing within a sample (its RMS) with almost no bias (its mean), and the skeleton
    // integrates the bias: why the round trip above stays small
    let muscles = muscle_round_trip(&model, &solution, &reference.motion)?;
    println!(
        "muscles alone along the motion: torque error RMS {:.2} N m, bias {:+.4} N m (of a muscle torque RMS {:.1} N m)",
        muscles.torque_rms[0], muscles.torque_mean[0], muscles.muscle_torque_rms[0]
    );

    // 4. files and the figure
    solution.to_table().write(&out.join("solution.csv"))?;
    reference.to_table().write(&out.join("motion.csv"))?;
    let figure = out.join("figure4.png");
    plot_solution(
        &solution.to_table(),
        Some(&reference.to_table()),
        &figure,
        &PlotOptions::default(),
    )?;
    println!("\nwrote {}/solution.csv, motion.csv and figure4.png", out.display());
    Ok(())
}
