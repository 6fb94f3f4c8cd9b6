//! The moment-arm matrix: sparse, muscles x DOFs, with a pattern fixed by the model.

/// Moment arms r_ki (m) of every muscle i about the DOFs k it spans, stored by muscle
/// (compressed columns of the DOFs x muscles matrix R, so that `R F` is the muscles' torque).
#[derive(Debug, Clone, PartialEq)]
pub struct MomentArms {
    dofs: usize,
    /// Start of muscle i's entries in `rows`/`values` (dim muscles + 1).
    column_start: Vec<usize>,
    /// DOF index of each entry.
    rows: Vec<usize>,
    /// Moment arm of each entry (m).
    pub values: Vec<f64>,
}

impl MomentArms {
    /// A matrix for `dofs` DOFs whose muscle i spans the DOFs `spans[i]` (values zero).
    pub fn with_pattern(dofs: usize, spans: &[&[usize]]) -> Self {
        let mut column_start = vec![0];
        let mut rows = Vec::new();
        for span in spans {
            let mut s: Vec<usize> = span.to_vec();
            s.sort_unstable();
            s.dedup();
            rows.extend(s);
            column_start.push(rows.len());
        }
        let values = vec![0.0; rows.len()];
        Self {
            dofs,
            column_start,
            rows,
            values,
        }
    }

    /// Number of DOFs (rows of R).
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// Number of muscles (columns of R).
    pub fn muscles(&self) -> usize {
        self.column_start.len() - 1
    }

    /// Muscle i's entries: (DOF index, moment arm in m).
    pub fn column(&self, muscle: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.column_start[muscle]..self.column_start[muscle + 1];
        self.rows[range.clone()]
            .iter()
            .copied()
            .zip(self.values[range].iter().copied())
    }

    /// Overwrites muscle i's moment arms from a dense vector over all DOFs (dim dofs).
    pub fn set_column(&mut self, muscle: usize, dense: &[f64]) {
        let range = self.column_start[muscle]..self.column_start[muscle + 1];
        for j in range {
            self.values[j] = dense[self.rows[j]];
        }
    }

    /// The DOF indices of the stored entries, in storage order.
    pub fn row_indices(&self) -> &[usize] {
        &self.rows
    }

    /// Column starts (dim muscles + 1), in storage order.
    pub fn column_starts(&self) -> &[usize] {
        &self.column_start
    }

    /// `torque = R F` (N m), dim dofs.
    pub fn torque(&self, forces: &[f64], torque: &mut [f64]) {
        torque.iter_mut().for_each(|t| *t = 0.0);
        for (i, &f) in forces.iter().enumerate() {
            for (k, r) in self.column(i) {
                torque[k] += r * f;
            }
        }
    }

    /// `out = R^T lambda` (dim muscles).
    pub fn transpose_times(&self, lambda: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.column(i).map(|(k, r)| r * lambda[k]).sum();
        }
    }
}
