//! Neural inputs over time: piecewise linear between rows, per muscle.

use crate::io::Table;
use crate::{Error, Location, Result};

/// Neural inputs u(t) (-) of every muscle, linear between the given times and held at the
/// first and last values outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// Muscle names, in the model's order.
    pub muscle_names: Vec<String>,
    /// Breakpoint times (s), strictly increasing.
    pub time: Vec<f64>,
    /// Inputs per breakpoint and muscle (row-major).
    pub values: Vec<f64>,
}

impl Inputs {
    /// Inputs for `muscles` from a table with `time` and one column per muscle name.
    /// Values must lie in [0, 1].
    pub fn from_table(table: &Table, muscles: &[String]) -> Result<Self> {
        let time = table.require_time()?.to_vec();
        let n = muscles.len();
        let mut values = vec![0.0; time.len() * n];
        for (i, name) in muscles.iter().enumerate() {
            let column = table.require_numbers(name, "(the neural input of this muscle of the model)")?;
            let c = table.index(name).unwrap_or(0);
            for (j, &u) in column.iter().enumerate() {
                if !(0.0..=1.0).contains(&u) {
                    return Err(Error::Data {
                        location: table.location(j, c),
                        message: format!("the input of `{name}` is {u}: neural inputs lie in [0, 1]"),
                    });
                }
                values[j * n + i] = u;
            }
        }
        if let Some(extra) = table.names.iter().find(|c| *c != "time" && !muscles.contains(c)) {
            return Err(Error::Data {
                location: Location::new(&table.source, 1, table.index(extra).map_or(0, |c| c + 1)),
                message: format!(
                    "column `{extra}` is not a muscle of the model (muscles: {})",
                    muscles.join(", ")
                ),
            });
        }
        Ok(Self {
            muscle_names: muscles.to_vec(),
            time,
            values,
        })
    }

    /// Zero inputs for `muscles` over [t0, t1].
    pub fn zero(muscles: &[String], t0: f64, t1: f64) -> Self {
        Self {
            muscle_names: muscles.to_vec(),
            time: vec![t0, t1],
            values: vec![0.0; 2 * muscles.len()],
        }
    }

    /// u(t) of every muscle, written into `out` (dim muscles).
    pub fn at(&self, t: f64, out: &mut [f64]) {
        let n = self.muscle_names.len();
        let last = self.time.len() - 1;
        if t <= self.time[0] || last == 0 {
            out.copy_from_slice(&self.values[..n]);
            return;
        }
        if t >= self.time[last] {
            out.copy_from_slice(&self.values[last * n..]);
            return;
        }
        let j = self.time.partition_point(|&x| x <= t) - 1;
        let w = (t - self.time[j]) / (self.time[j + 1] - self.time[j]);
        for i in 0..n {
            out[i] = (1.0 - w) * self.values[j * n + i] + w * self.values[(j + 1) * n + i];
        }
    }

    /// The inputs as a table (`time`, one column per muscle).
    pub fn to_table(&self) -> Table {
        let mut names = vec!["time".to_string()];
        names.extend(self.muscle_names.iter().cloned());
        let mut t = Table::with_names(&names);
        let n = self.muscle_names.len();
        for (j, &time) in self.time.iter().enumerate() {
            let mut row = vec![time];
            row.extend_from_slice(&self.values[j * n..(j + 1) * n]);
            t.push_row(&row);
        }
        t
    }
}
