//! # Dynamic optimisation: neural inputs that make a movement
//!
//! The inverse method of Happee (1994) goes from a movement to the neural inputs that made it.
//! To test it, the paper needed a movement whose inputs are known and plausible, so it made one
//! the classical way, by *dynamic optimisation* (optimal control): search the inputs for which a
//! forward simulation of the whole model does what is asked, at the least effort. This example
//! runs that search on the bundled arm and then hands the movement to the inverse method.
//!
//! ## The problem
//!
//! * **Parameters.** The input u_i(t) of every muscle i at nodal times t_k (the paper: 0.21,
//!   0.22, ..., 0.45 s; 25 nodes x 2 muscles = 50 numbers), linear between nodes, ramping to
//!   zero over one node spacing outside them ([`NodalInputs`]). Each lies in [0, 1].
//! * **Criterion.** `J = sum_k sum_i u_ik^2 + weight * sum_j (theta(t_j) - target)^2`: effort
//!   plus a position error sampled every 10 ms over a window (here 0.40-0.70 s, weight 1e5,
//!   target 1.0 rad). The effort term picks one of the many input patterns that reach the
//!   target; the window makes the arm *stay* there, which needs a braking burst of the
//!   antagonist and a final co-contraction.
//! * **Model.** theta(t) comes from [`myoinverse::forward::simulate`]: the continuous model
//!   (limb plus Winters-Stark muscles), from rest, integrated adaptively (Kutta-Merson).
//!
//! ## The solver
//!
//! J is a sum of squares of residuals r = [u ; sqrt(weight) (theta_j - target)], so
//! Gauss-Newton applies: linearise r around the current inputs, r(u + d) ~ r + J d, and solve
//! for the step. The Jacobian J = dr/du is taken by forward differences, one simulation per
//! parameter (50 per iteration, run in parallel); a Levenberg-Marquardt term lambda D keeps the
//! step short where the linearisation is poor and is relaxed as the fit improves. Bounds are
//! part of the step: it minimises the damped linear model *within* the box [0, 1]
//! ([`myoinverse::optimise::box_qp`]), so inputs that want to go negative sit at zero instead
//! of being cut after the fact. [`Termination`] says why the run stopped.
//!
//! ## The price
//!
//! Every criterion evaluation is a simulation of the whole movement: one limb and N muscle
//! simulations. An iteration costs N NT + 1 = 51 of them (paper eq. 6). The inverse method needs
//! about one of each (eq. 5) for the same movement; `benches/inverse_vs_dynamic_optimisation.rs`
//! measures both.
//!
//! Run: `cargo run --release --example 02_dynamic_optimisation` (a few seconds). The same from
//! the command line: `myoinverse optimise happee1994_arm --target shoulder=1.0 -o inputs.csv`.
//!
//! [`NodalInputs`]: myoinverse::optimise::NodalInputs
//! [`Termination`]: myoinverse::optimise::Termination

use std::time::Instant;

use myoinverse::compare::input_rms;
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::optimise::{optimise, DynamicOptimisation};
use myoinverse::{Model, Result};

fn main() -> Result<()> {
    let model = Model::happee1994_arm();
    // the paper's settings: nodes 0.21:0.45:0.01 s, error every 10 ms over 0.40-0.70 s, weight 1e5
    let spec = DynamicOptimisation::paper("shoulder", 1.0);
    println!(
        "{:>4} {:>14} {:>10} {:>14} {:>11}",
        "iter", "cost", "step", "|theta - 1|", "simulations"
    );
    let start = Instant::now();
    let report = optimise(&model, &spec, |p| {
        // called at the start and after every accepted step; return false to stop early
        println!(
            "{:>4} {:>14.6} {:>10.3e} {:>14.3e} {:>11}",
            p.iteration, p.cost, p.step, p.position_error, p.simulations
        );
        true
    })?;
    let wall = start.elapsed().as_secs_f64();
    println!(
        "\n{} after {} iterations, {wall:.1} s",
        report.termination, report.iterations
    );
    println!(
        "cost {:.4} = {:.4} effort + {:.4} position",
        report.cost, report.input_cost, report.position_cost
    );
    println!(
        "largest |theta - 1| over 0.40-0.70 s: {:.2} mrad",
        report.max_position_error * 1e3
    );
    for (name, peak) in model.muscle_names().iter().zip(report.simulation.peak_forces()) {
        println!("peak force of the {name}: {peak:.0} N");
    }
    println!(
        "{} simulations of the whole movement ({} limb + {} muscle simulations)",
        report.simulations, report.limb_simulations, report.muscle_simulations
    );

    // The loop the paper closes: the inverse method on the optimised movement gets the inputs back.
    let start = Instant::now();
    let solution = solve(&model, &report.simulation.motion, &InverseOptions::default())?;
    let inverse_wall = start.elapsed().as_secs_f64();
    println!(
        "\ninverse method on the same movement: input RMS {:.4} against the optimised inputs, {:.1} ms \
         ({:.0} times less wall time)",
        input_rms(&solution, &report.inputs)?,
        inverse_wall * 1e3,
        wall / inverse_wall
    );
    Ok(())
}
