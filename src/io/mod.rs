//! Files in and out: CSV tables of inputs, motions and solutions, and OpenSim's `.mot` / `.sto`
//! storage files, written atomically.

mod atomic;
mod storage;
mod streamed_file;
mod table;
mod xml;

pub use atomic::{write_atomic, write_through_temporary};
pub use storage::{is_storage_path, push_storage_number, Storage};
pub use streamed_file::StreamedFile;
pub use table::{push_csv_number, Table};
pub use xml::check_well_formed;
