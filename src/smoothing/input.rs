//! Measured positions read from a table (time plus one column per DOF), with short gaps
//! filled, and the smoothed result as a motion or a table.

use super::checks::fill_gaps;
use super::{Smoothed, Smoother};
use crate::io::Table;
use crate::{Error, Location, Motion, Result};

/// Measured positions of several DOFs at common times.
#[derive(Debug, Clone, PartialEq)]
pub struct Positions {
    /// Column (DOF) names.
    pub names: Vec<String>,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Positions per column (rad or m).
    pub values: Vec<Vec<f64>>,
    /// Values filled by interpolation, over all columns.
    pub filled: usize,
}

impl Positions {
    /// The position columns of a table without a model: every column but `time` and the
    /// `.vel`, `.acc` and `.torque_ext` columns of a motion.
    pub fn columns_of(table: &Table) -> Vec<String> {
        table
            .names
            .iter()
            .filter(|n| *n != "time" && ![".vel", ".acc", ".torque_ext"].iter().any(|s| n.ends_with(s)))
            .cloned()
            .collect()
    }

    /// Reads `columns` of `table`. Empty or NaN cells are an error at their line and column
    /// unless `max_gap` (s) is given; then runs of them spanning at most `max_gap` are filled
    /// by cubic interpolation ([`fill_gaps`]).
    pub fn from_table(table: &Table, columns: &[String], max_gap: Option<f64>) -> Result<Self> {
        let time = table.require_time()?.to_vec();
        if columns.is_empty() {
            return Err(Error::Data {
                location: Location::new(&table.source, 1, 0),
                message: "no position column besides `time` to smooth".into(),
            });
        }
        let mut values = Vec::with_capacity(columns.len());
        let mut filled = 0;
        for name in columns {
            let c = table.index(name).ok_or_else(|| Error::Data {
                location: Location::new(&table.source, 1, 0),
                message: format!(
                    "the motion has no column for the DOF `{name}` (the header has: {})",
                    table.names.join(", ")
                ),
            })?;
            let mut v = table.columns[c].clone();
            if let Some(text) = &table.text[c] {
                if let Some(row) = text.iter().position(|s| !s.is_empty() && s.parse::<f64>().is_err()) {
                    return Err(Error::Data {
                        location: table.location(row, c),
                        message: format!("`{}` in column `{name}` is not a number", text[row]),
                    });
                }
            }
            if let Some(row) = v.iter().position(|x| x.is_infinite()) {
                return Err(Error::Data {
                    location: table.location(row, c),
                    message: format!("column `{name}` has an infinite value"),
                });
            }
            if let Some(row) = v.iter().position(|x| x.is_nan()) {
                match max_gap {
                    None => {
                        return Err(Error::Data {
                            location: table.location(row, c),
                            message: format!(
                                "column `{name}` has a missing value at t = {} s; fill short gaps by cubic \
                                 interpolation with `--fill-gaps MAX_S` (e.g. --fill-gaps 0.05)",
                                time[row]
                            ),
                        })
                    }
                    Some(gap) => {
                        filled += fill_gaps(&time, &mut v, gap).map_err(|e| Error::Data {
                            location: table.location(row, c),
                            message: format!("column `{name}`: {e}"),
                        })?;
                    }
                }
            }
            values.push(v);
        }
        Ok(Self {
            names: columns.to_vec(),
            time,
            values,
            filled,
        })
    }

    /// Smooths every column with `smoother`; errors name the column.
    pub fn smooth(&self, smoother: &dyn Smoother) -> Result<Vec<Smoothed>> {
        self.names
            .iter()
            .zip(&self.values)
            .map(|(name, v)| {
                smoother.smooth(&self.time, v).map_err(|e| match e {
                    Error::Invalid(m) => Error::Invalid(format!("`{name}`: {m}")),
                    other => other,
                })
            })
            .collect()
    }

    /// The smooth motion of these columns (the model's DOFs, in its order), with external
    /// forces from the table's `<dof>.torque_ext` columns where present.
    pub fn motion(&self, smoothed: &[Smoothed], table: &Table) -> Result<Motion> {
        let (n, m) = (self.time.len(), self.names.len());
        let mut motion = Motion {
            dof_names: self.names.clone(),
            time: self.time.clone(),
            position: vec![0.0; n * m],
            velocity: vec![0.0; n * m],
            acceleration: vec![0.0; n * m],
            external: vec![0.0; n * m],
        };
        for (k, s) in smoothed.iter().enumerate() {
            let ext_name = format!("{}.torque_ext", self.names[k]);
            let ext = match table.index(&ext_name) {
                Some(_) => Some(table.require_numbers(&ext_name, "")?),
                None => None,
            };
            for j in 0..n {
                motion.position[j * m + k] = s.position[j];
                motion.velocity[j * m + k] = s.velocity[j];
                motion.acceleration[j * m + k] = s.acceleration[j];
                motion.external[j * m + k] = ext.map_or(0.0, |e| e[j]);
            }
        }
        Ok(motion)
    }

    /// The smooth positions as a table: `time`, then per column `<dof>`, `<dof>.vel`,
    /// `<dof>.acc`, `<dof>.measured` (the data, gaps filled).
    pub fn smoothed_table(&self, smoothed: &[Smoothed]) -> Table {
        let mut names = vec!["time".to_string()];
        for d in &self.names {
            names.extend([
                d.clone(),
                format!("{d}.vel"),
                format!("{d}.acc"),
                format!("{d}.measured"),
            ]);
        }
        let mut table = Table::with_names(&names);
        for j in 0..self.time.len() {
            let mut row = vec![self.time[j]];
            for (k, s) in smoothed.iter().enumerate() {
                row.extend([s.position[j], s.velocity[j], s.acceleration[j], self.values[k][j]]);
            }
            table.push_row(&row);
        }
        table
    }
}
