//! The forward paths of the command line with constraint elements: `simulate`'s start pose and
//! prescribed forces, and `solve --round-trip`.

use std::path::Path;

use myoinverse::compare::round_trip;
use myoinverse::forward::{unknowns_without_law, PrescribedForce, SimulationOptions};
use myoinverse::inverse::Solution;
use myoinverse::io::Table;
use myoinverse::{Error, Model, Motion, Result};

/// The start of `options` from the first row of a motion table: q from the `<dof>` columns
/// (every DOF needed), q' from `<dof>.vel` where present (else 0); `start` is its time.
pub fn initial_from(table: &Table, model: &Model, options: &mut SimulationOptions) -> Result<()> {
    let time = table.require_time()?;
    for (k, dof) in model.dof_names().iter().enumerate() {
        let q = table.require_numbers(dof, "(the start position: a DOF of the model)")?;
        options.initial_position[k] = q[0];
        options.initial_velocity[k] = table.column(&format!("{dof}.vel")).map_or(0.0, |v| v[0]);
    }
    options.start = time[0];
    Ok(())
}

/// The model's unknowns without a forward law (a ligament's unknown tension), each from the
/// column `<element>.<action>.force` of a solution table (`solve`'s SOLUTION.csv); an error
/// that says what to give when the model has such unknowns and no table is given.
pub fn prescribed_from(table: Option<&Table>, model: &Model) -> Result<Vec<PrescribedForce>> {
    let names = unknowns_without_law(model);
    if names.is_empty() {
        return Ok(Vec::new());
    }
    let Some(table) = table else {
        return Err(Error::invalid(format!(
            "the model's constraint element(s) {} have an unknown force with no law in the forward model: give \
             --prescribe SOLUTION.csv (a solution of this model, whose `<name>.force` columns are applied over \
             time)",
            names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        )));
    };
    let time = table.require_time()?;
    names
        .into_iter()
        .map(|name| {
            let column = format!("{name}.force");
            let values = table.require_numbers(&column, "(an unknown force to prescribe, from a solution)")?;
            PrescribedForce::new(name, time, values)
        })
        .collect()
}

/// `solve --round-trip FILE`: the inputs found simulated forward from the motion's start,
/// the simulation written to `path`, the errors printed.
pub fn write_round_trip(model: &Model, solution: &Solution, motion: &Motion, path: &Path) -> Result<()> {
    let trip = round_trip(model, solution, motion)?;
    trip.simulation.to_table().write(path)?;
    println!(
        "round trip: largest position error {:.3e} (rad or m), wrote {}",
        trip.max_position_error,
        path.display()
    );
    for (k, dof) in model.dof_names().iter().enumerate() {
        println!(
            "  {dof}: RMS {:.3e}, max {:.3e}",
            trip.dof_rms_error[k], trip.dof_max_error[k]
        );
    }
    for (name, rms) in solution.constraint_names.iter().zip(&trip.constraint_rms) {
        println!("  {name}: forward - inverse RMS {rms:.3} N");
    }
    if !trip.simulation.contact_names.is_empty() {
        println!(
            "  contacts: {} switch(es) between pressing and released",
            trip.simulation.contact_switches
        );
    }
    Ok(())
}
