//! # Tutorial 5: a two-joint arm from URDF, with via points, wrapping and biarticular muscles
//!
//! The paper's arm has one joint and two muscles, so one of them always sits on a bound. Real
//! models have more muscles than joints, muscles that span two joints, and paths that bend
//! around bones. This tutorial uses the bundled planar arm:
//!
//! - **Skeleton from URDF** (models/planar_arm/planar_arm.urdf): links thorax, humerus,
//!   forearm; revolute joints `shoulder_flexion` and `elbow_flexion`; gravity along −z, so the
//!   arm hangs down at q = 0. Inverse dynamics is the recursive Newton-Euler algorithm.
//! - **Muscle paths** (models/planar_arm/planar_arm.ron): points fixed in bodies, named by the
//!   URDF's link names; the triceps wrap over a cylinder behind the elbow when the elbow flexes
//!   far. Moment arms are r = −dl/dq, computed analytically from the joint axes.
//! - **Six muscles**: deltoid anterior/posterior (shoulder), brachialis and triceps lateral
//!   (elbow), biceps and triceps long (both joints).
//!
//! Steps: (1) look at the geometry over the movement (what `myoinverse geometry` writes);
//! (2) build a smooth reach (minimum jerk, exact derivatives) and solve the inverse with
//! muscle dynamics; (3) see the load sharing recruit several synergists strictly inside their
//! dynamic bounds; (4) check the round trip and draw the figure.
//!
//! Run: `cargo run --release --example 05_planar_arm` (writes out/tutorial5/: motion, geometry, solution, figure).

use std::path::PathBuf;

use myoinverse::compare::round_trip;
use myoinverse::geometry::geometry_table;
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::plot::{plot_solution, PlotOptions};
use myoinverse::{Model, Motion};

fn main() -> myoinverse::Result<()> {
    let out = PathBuf::from("out/tutorial5");
    std::fs::create_dir_all(&out).map_err(|e| myoinverse::Error::io(&out, e))?;
    let model = Model::from_file("models/planar_arm/planar_arm.ron")?;
    println!(
        "{}: DOFs {:?}, {} muscles",
        model.name,
        model.dof_names(),
        model.muscles.len()
    );

    // (2) a reach: shoulder 0.2 -> 0.9 rad, elbow 0.5 -> 1.4 rad in 0.5 s, still before and after
    let dt = 0.01;
    let motion = Motion::minimum_jerk(model.dof_names(), &[0.2, 0.5], &[0.9, 1.4], 0.2, 0.5, dt, 0.9)?;

    // (1) geometry along the reach: lengths and moment arms of every muscle about every DOF
    motion.to_table().write(&out.join("motion.csv"))?;
    let geometry = geometry_table(&model, &motion);
    geometry.write(&out.join("geometry.csv"))?;
    let j = motion.samples() / 2;
    println!("\nmoment arms at t = {:.2} s (m; + flexes):", motion.time[j]);
    for muscle in model.muscle_names() {
        let r = |dof: &str| {
            geometry
                .column(&format!("{muscle}.moment_arm.{dof}"))
                .map_or(f64::NAN, |c| c[j])
        };
        println!(
            "  {muscle:18} shoulder {:+.4}  elbow {:+.4}",
            r("shoulder_flexion"),
            r("elbow_flexion")
        );
    }

    // the inverse with muscle dynamics
    let solution = solve(&model, &motion, &InverseOptions::default())?;
    println!("\n{solution}");

    // (3) load sharing with more muscles than DOFs: who is strictly inside its bounds?
    println!("\nforces at the peak of the reach (N): lb <= F <= ub");
    let k = (0.35 / dt) as usize;
    for (i, name) in model.muscle_names().iter().enumerate() {
        let (f, lb, ub) = (
            solution.at(&solution.force, k, i),
            solution.at(&solution.force_lb, k, i),
            solution.at(&solution.force_ub, k, i),
        );
        let place = if f <= lb {
            "on its lower bound"
        } else if f >= ub {
            "on its upper bound"
        } else {
            "inside"
        };
        println!("  {name:18} {lb:7.1} <= {f:7.1} <= {ub:7.1}   {place}");
    }

    // (4) the round trip and the figure
    let trip = round_trip(&model, &solution, &motion)?;
    println!(
        "\nround trip: the inputs found reproduce the reach to {:.4} rad",
        trip.max_position_error
    );
    solution.to_table().write(&out.join("solution.csv"))?;
    let figure = out.join("planar_arm.png");
    let options = PlotOptions::default().with_title("planar arm: a two-joint reach");
    plot_solution(&solution.to_table(), Some(&motion.to_table()), &figure, &options)?;
    println!(
        "wrote {}/motion.csv, geometry.csv, solution.csv, planar_arm.png",
        out.display()
    );
    Ok(())
}
