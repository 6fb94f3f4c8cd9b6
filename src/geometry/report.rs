//! Lengths and moment arms of every muscle over a motion, as a table: how a model's geometry is
//! checked against another tool's.

use crate::io::Table;
use crate::{Model, Motion};

/// Per frame: `time`, then per muscle `<muscle>.length` (m) and `<muscle>.moment_arm.<dof>` (m)
/// for every DOF of the model (zero where the muscle does not span the DOF). Only the
/// coordinates of `motion` are used.
pub fn geometry_table(model: &Model, motion: &Motion) -> Table {
    let dofs = model.dof_names();
    let mut names = vec!["time".to_string()];
    for muscle in &model.muscles {
        names.push(format!("{}.length", muscle.name));
        names.extend(dofs.iter().map(|d| format!("{}.moment_arm.{d}", muscle.name)));
    }
    let mut table = Table::with_names(&names);
    let mut data = model.skeleton.new_data();
    let mut arms = vec![0.0; dofs.len()];
    let mut row = Vec::with_capacity(names.len());
    for j in 0..motion.samples() {
        let q = motion.q(j);
        model.skeleton.kinematics(q, &mut data);
        row.clear();
        row.push(motion.time[j]);
        for muscle in &model.muscles {
            row.push(muscle.path.evaluate(q, &data, &mut arms));
            row.extend_from_slice(&arms);
        }
        table.push_row(&row);
    }
    table
}
