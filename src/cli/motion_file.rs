//! A motion file of either format, picked by its extension: CSV (MOTION.csv), or OpenSim's
//! `.mot` / `.sto` (degrees converted for the model's angular DOFs, coordinate paths renamed).

use std::path::Path;

use myoinverse::io::{is_storage_path, Storage, Table};
use myoinverse::{Error, Model, Result};

/// The motion table of `path` for `model` (angles in rad, myoinverse's column names).
pub fn read_motion(path: &Path, model: &Model) -> Result<Table> {
    if !is_storage_path(path) {
        return Table::read(path);
    }
    let storage = Storage::read(path)?;
    warn_if_units_assumed(path, &storage);
    storage.motion_table(model.dof_names(), &model.angular_dofs())
}

/// The table of `path` without a model: a CSV file, or a storage file in radians (a storage in
/// degrees needs the model to tell angles from translations).
pub fn read_table_without_model(path: &Path) -> Result<Table> {
    if !is_storage_path(path) {
        return Table::read(path);
    }
    let storage = Storage::read(path)?;
    if storage.degrees() {
        return Err(Error::invalid(format!(
            "{}: the file is in degrees ({}): give --model MODEL so that its angles can be told from its translations",
            path.display(),
            if storage.in_degrees.is_some() {
                "inDegrees=yes"
            } else {
                "no inDegrees line"
            }
        )));
    }
    Ok(storage.table)
}

fn warn_if_units_assumed(path: &Path, storage: &Storage) {
    if storage.in_degrees.is_none() {
        eprintln!(
            "note: {}: no `inDegrees` line in the header: angles read as degrees (OpenSim's motion files); \
             add `inDegrees=no` if they are radians",
            path.display()
        );
    }
}
