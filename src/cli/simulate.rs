//! The forward paths of the command line with constraint elements: `simulate`'s start pose,
//! tie lengths and prescribed forces, and `solve --round-trip`.

use std::path::Path;

use myoinverse::compare::{muscle_round_trip, round_trip_with, Ties};
use myoinverse::forward::{unknowns_without_law, LengthLimit, PrescribedForce, SimulationOptions};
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

/// The model's unknowns without a forward law (a ligament's unknown tension): held at their
/// length in `lengths` (a motion of the model, `--tie-lengths`), or prescribed from the column
/// `<element>.<action>.force` of a solution table (`solve`'s SOLUTION.csv, `--prescribe`); an
/// error that says what to give when the model has such unknowns and neither is given, or when
/// both are.
pub fn ties_from(
    table: Option<&Table>,
    lengths: Option<&Motion>,
    model: &Model,
) -> Result<(Vec<PrescribedForce>, Vec<LengthLimit>)> {
    let names = unknowns_without_law(model);
    if table.is_some() && lengths.is_some() {
        return Err(Error::invalid(
            "give --tie-lengths MOTION (the ties' lengths as limits, pose-aware) or --prescribe SOLUTION.csv (their \
             tensions over time, pose-blind), not both",
        ));
    }
    if names.is_empty() {
        return Ok((Vec::new(), Vec::new()));
    }
    if let Some(motion) = lengths {
        let limits = names
            .iter()
            .map(|name| LengthLimit::from_motion(model, name, motion))
            .collect::<Result<_>>()?;
        return Ok((Vec::new(), limits));
    }
    let Some(table) = table else {
        return Err(Error::invalid(format!(
            "the model's constraint element(s) {} have an unknown force with no law in the forward model: give \
             --tie-lengths MOTION (a motion of this model with q, q' and q'', e.g. the one solved: each tie's \
             length in it is its tension-only length limit) or --prescribe SOLUTION.csv (a solution of this \
             model, whose `<name>.force` columns are applied over time)",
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
        .collect::<Result<_>>()
        .map(|p| (p, Vec::new()))
}

/// `solve --round-trip FILE`: the inputs found simulated forward from the motion's start,
/// the ties treated as `ties` says, the simulation written to `path`, the errors printed.
pub fn write_round_trip(model: &Model, solution: &Solution, motion: &Motion, path: &Path, ties: Ties) -> Result<()> {
    let trip = round_trip_with(model, solution, motion, ties)?;
    trip.simulation.to_table().write(path)?;
    if let Some(why) = &trip.simulation.stopped {
        let reached = trip.simulation.motion.time.last().copied().unwrap_or(f64::NAN);
        println!("round trip: the simulation stopped after t = {reached} s ({why}); the errors below are up to there");
    }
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
            "  contacts and ties ({}): {} switch(es) between held and released",
            trip.simulation.contact_names.join(", "),
            trip.simulation.contact_switches
        );
    }
    Ok(())
}

/// `solve --muscle-round-trip FILE`: the inputs found driven through the muscles alone along
/// the motion, their forces written to `path` (`time`, `<muscle>.force`), the torque error per
/// DOF printed.
pub fn write_muscle_round_trip(model: &Model, solution: &Solution, motion: &Motion, path: &Path) -> Result<()> {
    let trip = muscle_round_trip(model, solution, motion)?;
    let sim = &trip.simulation;
    let mut names = vec!["time".to_string()];
    names.extend(model.muscle_names().iter().map(|m| format!("{m}.force")));
    let mut table = myoinverse::io::Table::with_names(&names);
    let n = model.muscles.len();
    for (j, &t) in sim.time.iter().enumerate() {
        let mut row = vec![t];
        row.extend_from_slice(&sim.force[j * n..(j + 1) * n]);
        table.push_row(&row);
    }
    table.write(path)?;
    println!(
        "muscle round trip: the muscles alone along the motion ({} samples compared), wrote {}",
        trip.samples,
        path.display()
    );
    for (k, dof) in model.dof_names().iter().enumerate() {
        let scale = trip.muscle_torque_rms[k];
        let share = |v: f64| {
            if scale > 0.0 {
                format!("{:.2} %", 100.0 * v / scale)
            } else {
                "-".into()
            }
        };
        println!(
            "  {dof}: torque error RMS {:.3e} ({}), bias {:+.3e} ({}), max {:.3e}; muscle torque RMS {scale:.3e}",
            trip.torque_rms[k],
            share(trip.torque_rms[k]),
            trip.torque_mean[k],
            share(trip.torque_mean[k].abs()),
            trip.torque_max[k]
        );
    }
    Ok(())
}
