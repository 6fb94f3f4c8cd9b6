//! The constraint elements' part of the clarabel programme: the unknowns' columns (their
//! generalised forces, bound rows and cone entries), their bounds, and the element cones, dense
//! in [F; lambda] and scaled per sample by the size of their offset.

use crate::constraint::{ConstraintLayout, SampleConstraints};

/// Where the elements sit in the programme, and the per-sample scales of their cones.
pub(crate) struct ElementRows {
    pub layout: ConstraintLayout,
    /// Number of lower-bound rows; the upper-bound rows follow them.
    lower_rows: usize,
    /// All bound rows of the unknowns.
    pub bound_rows: usize,
    /// All rows of the element cones.
    pub cone_rows: usize,
    cone_scale: Vec<f64>,
}

impl ElementRows {
    pub fn new(layout: &ConstraintLayout) -> Self {
        let lower_rows = layout.has_lower.iter().filter(|&&b| b).count();
        Self {
            layout: layout.clone(),
            lower_rows,
            bound_rows: lower_rows + layout.has_upper.iter().filter(|&&b| b).count(),
            cone_rows: layout.cone_dims.iter().sum(),
            cone_scale: vec![1.0; layout.cone_dims.len()],
        }
    }

    /// Structure: the unknowns' columns, with their bound rows from `bound_row0` and the cone
    /// rows `cones` (all of them).
    pub fn columns(
        &self,
        bound_row0: usize,
        cones: std::ops::Range<usize>,
        rowval: &mut Vec<usize>,
        colptr: &mut Vec<usize>,
    ) {
        let (mut lower, mut upper) = (bound_row0, bound_row0 + self.lower_rows);
        for j in 0..self.layout.unknowns() {
            rowval.extend(self.layout.spans[j].iter().copied());
            if self.layout.has_lower[j] {
                rowval.push(lower);
                lower += 1;
            }
            if self.layout.has_upper[j] {
                rowval.push(upper);
                upper += 1;
            }
            rowval.extend(cones.clone());
            colptr.push(rowval.len());
        }
    }

    /// Unknown j's scale (N): its largest finite bound, else `force_scale`.
    pub fn unknown_scale(sample: &SampleConstraints, j: usize, force_scale: f64) -> f64 {
        let f = [sample.lower[j], sample.upper[j]]
            .iter()
            .filter(|b| b.is_finite())
            .fold(0.0, |a: f64, b| a.max(b.abs()));
        if f > 0.0 {
            f
        } else {
            force_scale
        }
    }

    /// Numbers: the bounds of the unknowns into `b` from `bound_row0`, and the cones' offsets
    /// (scaled) into `cones` (their rows of b). `lower`, `upper`: the muscles' bounds (N).
    #[allow(clippy::too_many_arguments)]
    pub fn write_b(
        &mut self,
        sample: &SampleConstraints,
        lower: &[f64],
        upper: &[f64],
        force_scale: f64,
        bound_b: &mut [f64],
        cone_b: &mut [f64],
    ) {
        let (mut lo, mut up) = (0, self.lower_rows);
        for v in 0..self.layout.unknowns() {
            if self.layout.has_lower[v] {
                bound_b[lo] = -sample.lower[v];
                lo += 1;
            }
            if self.layout.has_upper[v] {
                bound_b[up] = sample.upper[v];
                up += 1;
            }
        }
        // each cone divided by the size of its offset, the reaction the skeleton needs (it is
        // homogeneous); by its largest term over the variables' ranges where that is zero
        let n = lower.len();
        let nv = self.layout.variables();
        let mut row = 0;
        for (c, cone) in sample.cones.iter().enumerate() {
            let mut z = cone.offset.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
            if z == 0.0 {
                for r in 0..cone.dim {
                    for v in 0..nv {
                        let scale = if v < n {
                            lower[v].abs().max(upper[v].abs())
                        } else {
                            Self::unknown_scale(sample, v - n, force_scale)
                        };
                        z = z.max(cone.matrix[r * nv + v].abs() * scale);
                    }
                }
            }
            self.cone_scale[c] = if z > 0.0 && z.is_finite() { z } else { 1.0 };
            for r in 0..cone.dim {
                cone_b[row + r] = cone.offset[r] / self.cone_scale[c];
            }
            row += cone.dim;
        }
    }

    /// Numbers: variable v's entries in the cone rows (after [`ElementRows::write_b`]); returns
    /// how many were written.
    pub fn cone_entries(&self, sample: &SampleConstraints, v: usize, nz: &mut [f64]) -> usize {
        let nv = self.layout.variables();
        let mut j = 0;
        for (c, cone) in sample.cones.iter().enumerate() {
            for r in 0..cone.dim {
                nz[j] = cone.matrix[r * nv + v] / self.cone_scale[c];
                j += 1;
            }
        }
        j
    }

    /// Numbers: the unknowns' columns of A, in storage order; returns how many were written.
    pub fn unknown_entries(&self, sample: &SampleConstraints, nz: &mut [f64]) -> usize {
        let n = self.layout.muscles;
        let (mut j, mut column) = (0, 0);
        for v in 0..self.layout.unknowns() {
            let span = self.layout.spans[v].len();
            nz[j..j + span].copy_from_slice(&sample.columns[column..column + span]);
            column += span;
            j += span;
            if self.layout.has_lower[v] {
                nz[j] = -1.0;
                j += 1;
            }
            if self.layout.has_upper[v] {
                nz[j] = 1.0;
                j += 1;
            }
            j += self.cone_entries(sample, n + v, &mut nz[j..]);
        }
        j
    }
}
