//! The benchmarks' solution sink.

use std::hint::black_box;

use myoinverse::inverse::{SolutionLayout, SolutionRow, SolutionSink};

/// A sink that keeps nothing: the solve without the cost of holding or writing its rows (each
/// row's forces passed through `black_box`, so the solve is not optimised away).
pub struct Discard;

impl SolutionSink for Discard {
    fn begin(&mut self, _: &SolutionLayout) -> myoinverse::Result<()> {
        Ok(())
    }

    fn row(&mut self, row: &SolutionRow<'_>) -> myoinverse::Result<()> {
        black_box(row.force);
        Ok(())
    }
}
