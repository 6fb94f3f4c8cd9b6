//! Files in and out: CSV tables of inputs, motions and solutions, written atomically.

mod atomic;
mod table;
mod xml;

pub use atomic::{write_atomic, write_through_temporary};
pub use table::Table;
pub use xml::check_well_formed;
