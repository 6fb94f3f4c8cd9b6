//! `myoinverse demo`: the paper's experiment on the bundled arm.

use std::path::{Path, PathBuf};

use myoinverse::compare::{force_ratios, input_rms, round_trip};
use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::Table;
use myoinverse::plot::{plot_solution, PlotOptions};
use myoinverse::{Model, Result};

use super::create_dir;

/// The bundled neural inputs of the demo movement: the reference inputs found by dynamic
/// optimisation (`myoinverse optimise`, see models/README.md), as in the paper.
const DEMO_INPUTS: &str = include_str!("../../models/happee1994_arm.reference_inputs.csv");

/// Returns the solve's diagnostics (for the exit code).
pub(crate) fn run(out: &Path, dt: f64) -> Result<myoinverse::inverse::Diagnostics> {
    create_dir(out)?;
    let model = Model::happee1994_arm();
    let table = Table::parse(DEMO_INPUTS, Path::new("<bundled happee1994_arm.reference_inputs.csv>"))?;
    let inputs = Inputs::from_table(&table, &model.muscle_names())?;
    println!(
        "model      {} ({} DOF, {} muscles)",
        model.name,
        model.dof_names().len(),
        model.muscles.len()
    );
    println!(
        "movement   forward simulation of the bundled reference inputs (dynamic optimisation towards 1 rad), \
         0 .. 0.7 s at DT = {dt} s"
    );
    let sim = simulate(&model, &inputs, &SimulationOptions::new(1, dt, 0.7))?;
    let file = |name: &str| -> PathBuf { out.join(name) };
    inputs.to_table().write(&file("inputs.csv"))?;
    sim.to_table().write(&file("motion.csv"))?;
    let solution = solve(&model, &sim.motion, &InverseOptions::default())?;
    solution.to_table().write(&file("solution.csv"))?;
    let rms = input_rms(&solution, &inputs)?;
    let ratios = force_ratios(&solution, &sim.force)?;
    let trip = round_trip(&model, &solution, &sim.motion)?;
    trip.simulation.to_table().write(&file("roundtrip.csv"))?;
    println!("{solution}");
    println!("input RMS  {rms:.4} against the inputs used (each estimate at t_k + 1.5 DT)");
    for (name, (sum, peak)) in model.muscle_names().iter().zip(&ratios) {
        println!("force      {name}: summed inverse / reference {sum:.3}, peak {peak:.3}");
    }
    println!(
        "round trip {:.4} rad largest angle error, simulating the inputs found",
        trip.max_position_error
    );
    let options = PlotOptions::default().with_title(format!("{}: inverse solution at DT = {dt} s", model.name));
    let (solution_table, reference) = (solution.to_table(), sim.to_table());
    for figure in ["figure4.png", "figure4.svg"] {
        plot_solution(&solution_table, Some(&reference), &file(figure), &options)?;
    }
    println!(
        "wrote      {}/{{inputs,motion,solution,roundtrip}}.csv and figure4.{{png,svg}}",
        out.display()
    );
    Ok(solution.diagnostics)
}
