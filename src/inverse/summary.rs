//! The text summary of a solve that `myoinverse solve` prints: samples, residual, infeasible
//! samples, faults, the active-state search and the cost (paper eq. 5).

use std::fmt;

use super::Diagnostics;

/// A solve's summary, printable: its diagnostics over `samples` samples from `first` to `last`
/// (s). [`super::Solution`] prints as this; a streaming caller builds one from what
/// [`super::solve_into`] returned.
#[derive(Debug, Clone, Copy)]
pub struct Summary<'a> {
    /// The solve's diagnostics.
    pub diagnostics: &'a Diagnostics,
    /// Number of samples.
    pub samples: usize,
    /// First sample time (s).
    pub first: f64,
    /// Last sample time (s).
    pub last: f64,
}

impl fmt::Display for Summary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = self.diagnostics;
        let s = self.samples;
        let dt = if s > 1 {
            (self.last - self.first) / (s - 1) as f64
        } else {
            0.0
        };
        writeln!(
            f,
            "samples            {s} at DT = {:.4} s ({:.3} .. {:.3} s)",
            dt, self.first, self.last
        )?;
        writeln!(f, "max |residual|     {:.2e} N m on feasible samples", d.max_residual)?;
        if d.infeasible.is_empty() {
            writeln!(f, "infeasible         none")?;
        } else {
            let first: Vec<String> = d
                .infeasible
                .iter()
                .take(5)
                .map(|(j, t, dofs)| format!("#{j} t={t:.3}s ({})", dofs.join("+")))
                .collect();
            writeln!(
                f,
                "INFEASIBLE         {} sample(s) needed reserve torques: {}{}",
                d.infeasible.len(),
                first.join(", "),
                if d.infeasible.len() > 5 { ", ..." } else { "" }
            )?;
        }
        for (dof, report) in &d.smoothing {
            writeln!(f, "smoothed           {dof}: {report}")?;
        }
        if d.faults.is_empty() {
            writeln!(f, "faults             none")?;
        } else {
            let first: Vec<String> = d
                .faults
                .iter()
                .take(3)
                .map(|x| {
                    format!(
                        "#{} t={:.3}s {} ({:?}: {})",
                        x.sample, x.time, x.muscle, x.stage, x.message
                    )
                })
                .collect();
            writeln!(
                f,
                "FAULTS             {} muscle-sample(s) recovered: {}{}",
                d.faults.len(),
                first.join("; "),
                if d.faults.len() > 3 { "; ..." } else { "" }
            )?;
        }
        if d.inaccurate > 0 {
            writeln!(
                f,
                "INACCURATE         {} sample(s): the QP solver did not reach its tolerances",
                d.inaccurate
            )?;
        }
        writeln!(
            f,
            "active-state search {:.2} CE/SE simulations per search on average, {} at most ({} searches)",
            d.mean_search_iterations(),
            d.max_search_iterations,
            d.searches
        )?;
        write!(
            f,
            "cost               {} limb evaluations, {} CE/SE simulations, {} load-sharing solves ({} by the \
             exact active-set path, {} by clarabel)",
            d.limb_evaluations,
            d.muscle_simulations,
            d.load_sharing_solves,
            d.fast_path_solves,
            d.load_sharing_solves - d.fast_path_solves
        )
    }
}
