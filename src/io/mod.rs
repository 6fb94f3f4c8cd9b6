//! Files in and out: CSV tables of inputs, motions and solutions.

mod table;

pub use table::Table;
