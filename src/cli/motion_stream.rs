//! A motion CSV read a block of samples at a time, for `solve` on a long trial: the file's
//! rows are counted first (the `.sto` output's header needs the number), then each block of
//! [`BLOCK`] rows is parsed as a CSV table of its own (the same parser as the whole file's) into
//! a [`Motion`], so that the motion never sits in memory whole.
//!
//! Errors: a block that does not parse (a bad cell, a missing column) is an error here; `solve`
//! then reads the whole file the usual way, whose error names the line of the file.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use myoinverse::inverse::ChunkedMotion;
use myoinverse::io::Table;
use myoinverse::{Error, Model, Motion, Result};

/// Rows parsed at a time.
pub const BLOCK: usize = 1024;

/// The header of a CSV file and its number of rows (the non-empty lines after the header).
pub struct CsvMotion {
    path: PathBuf,
    header: String,
    rows: usize,
    reader: BufReader<File>,
    dofs: Vec<String>,
}

impl CsvMotion {
    /// Opens `path` for `model`: reads its header and counts its rows.
    pub fn open(path: &Path, model: &Model) -> Result<Self> {
        let open = || File::open(path).map(BufReader::new).map_err(|e| Error::io(path, e));
        let mut reader = open()?;
        let header = next_line(&mut reader, path)?.unwrap_or_default();
        let mut rows = 0;
        while next_line(&mut reader, path)?.is_some() {
            rows += 1;
        }
        let mut reader = open()?;
        next_line(&mut reader, path)?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            rows,
            reader,
            dofs: model.dof_names().to_vec(),
        })
    }

    /// The header's column names (for the warning about columns the model ignores).
    pub fn names(&self) -> Table {
        let names: Vec<String> = self.header.split(',').map(|s| s.trim().to_string()).collect();
        Table::with_names(&names)
    }

    /// The motion as a source for the solve, read block by block.
    pub fn into_source(mut self) -> ChunkedMotion<impl FnMut() -> Result<Option<Motion>>> {
        let (dofs, rows) = (self.dofs.clone(), self.rows);
        let mut text = String::new();
        ChunkedMotion::new(dofs, rows, move || {
            text.clear();
            text.push_str(&self.header);
            text.push('\n');
            let mut read = 0;
            while read < BLOCK {
                match next_line(&mut self.reader, &self.path)? {
                    Some(line) => {
                        text.push_str(&line);
                        text.push('\n');
                        read += 1;
                    }
                    None => break,
                }
            }
            if read == 0 {
                return Ok(None);
            }
            let table = Table::parse(&text, &self.path)?;
            Motion::from_table(&table, &self.dofs).map(Some)
        })
    }
}

/// The next non-empty line (without its line break; a byte-order mark dropped), `None` at the
/// end of the file.
fn next_line(reader: &mut BufReader<File>, path: &Path) -> Result<Option<String>> {
    let mut line = String::new();
    loop {
        line.clear();
        if reader.read_line(&mut line).map_err(|e| Error::io(path, e))? == 0 {
            return Ok(None);
        }
        let trimmed = line.trim_end_matches(['\n', '\r']);
        let trimmed = trimmed.strip_prefix('\u{feff}').unwrap_or(trimmed);
        if !trimmed.trim().is_empty() {
            return Ok(Some(trimmed.to_string()));
        }
    }
}
