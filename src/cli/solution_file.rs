//! A solution written by `-o`'s extension: SOLUTION.csv, or as `.sto` the whole solution plus
//! OpenSim's static optimisation layout beside it (`<stem>_force.sto`, `<stem>_activation.sto`).

use std::path::{Path, PathBuf};

use myoinverse::inverse::Solution;
use myoinverse::io::{is_storage_path, Storage, Table};
use myoinverse::Result;

/// Writes `solution` to `output` (CSV, or `.sto` with the two OpenSim files beside it), each
/// atomically; returns the paths written.
pub fn write_solution(solution: &Solution, output: &Path, static_mode: bool) -> Result<Vec<PathBuf>> {
    let table = solution.to_table();
    if !is_storage_path(output) {
        table.write(output)?;
        return Ok(vec![output.to_path_buf()]);
    }
    let method = if static_mode {
        "static mode (stationary muscle bounds)"
    } else {
        "inverse dynamic optimisation with muscle dynamics (Happee 1994)"
    };
    let full = Storage::new(
        "myoinverse solution",
        false,
        vec![format!(
            "The whole solution of myoinverse, {method}: the columns of SOLUTION.csv (docs/file-formats.md)."
        )],
        table.clone(),
    );
    let muscles = &solution.muscle_names;
    let forces = per_muscle(&table, muscles, &["force"]);
    let activation = per_muscle(&table, muscles, &["activation", "active_state", "input"]);
    let mut which: Vec<&str> = activation.1.clone();
    which.dedup();
    let force_file = Storage::new(
        "Static Optimization",
        false,
        vec![
            format!("This file contains muscle forces (N) from myoinverse, {method}."),
            String::new(),
        ],
        forces.0,
    );
    let activation_file = Storage::new(
        "Static Optimization",
        false,
        vec![
            format!(
                "This file contains muscle activations from myoinverse, {method}: each muscle's `{}` column.",
                which.join("` / `")
            ),
            String::new(),
        ],
        activation.0,
    );
    let beside = |suffix: &str| -> PathBuf {
        let stem = output
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        output.with_file_name(format!("{stem}_{suffix}.sto"))
    };
    let (force_path, activation_path) = (beside("force"), beside("activation"));
    full.write(output)?;
    force_file.write(&force_path)?;
    activation_file.write(&activation_path)?;
    Ok(vec![output.to_path_buf(), force_path, activation_path])
}

/// `time` and one column per muscle named after the muscle: its first column `<muscle>.<field>`
/// of `fields` that the table has (NaN where it has none); with the field used per muscle.
fn per_muscle<'a>(table: &Table, muscles: &[String], fields: &[&'a str]) -> (Table, Vec<&'a str>) {
    let mut names = vec!["time".to_string()];
    names.extend(muscles.iter().cloned());
    let mut out = Table::with_names(&names);
    let rows = table.rows();
    out.columns[0] = table
        .column("time")
        .map_or_else(|| vec![f64::NAN; rows], <[f64]>::to_vec);
    let mut used = Vec::with_capacity(muscles.len());
    for (i, mu) in muscles.iter().enumerate() {
        let found = fields
            .iter()
            .find_map(|f| table.column(&format!("{mu}.{f}")).map(|c| (*f, c.to_vec())));
        let (field, values) = found.unwrap_or(("none", vec![f64::NAN; rows]));
        used.push(field);
        out.columns[i + 1] = values;
    }
    (out, used)
}
