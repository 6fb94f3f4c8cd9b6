//! A solution written by `-o`'s extension: SOLUTION.csv, or as `.sto` the whole solution plus
//! OpenSim's static optimisation layout beside it (`<stem>_force.sto`, `<stem>_activation.sto`).
//!
//! `solve` streams: [`SolutionWriter`] is the solve's [`SolutionSink`] and writes each row as
//! the solve finishes it, so the command's memory does not grow with the number of samples;
//! [`write_solution`] writes an in-memory [`Solution`] into the same bytes (the streamed files
//! are its files, tests/streamed_output.rs).

use std::path::{Path, PathBuf};

use myoinverse::inverse::{Diagnostics, Solution, SolutionLayout, SolutionRow, SolutionSink};
use myoinverse::io::{is_storage_path, push_csv_number, push_storage_number, Storage, StreamedFile, Table};
use myoinverse::{Error, Result};

/// Writes `solution` to `output` (CSV, or `.sto` with the two OpenSim files beside it), each
/// atomically; returns the paths written.
pub fn write_solution(solution: &Solution, output: &Path, static_mode: bool) -> Result<Vec<PathBuf>> {
    let table = solution.to_table();
    if !is_storage_path(output) {
        table.write(output)?;
        return Ok(vec![output.to_path_buf()]);
    }
    let muscles = &solution.muscle_names;
    let forces = per_muscle(&table, muscles, &["force"]);
    let activation = per_muscle(&table, muscles, &["activation", "active_state", "input"]);
    let [full, force_file, activation_file] =
        storage_files(static_mode, table.clone(), forces.0, activation.0, &activation.1);
    let (force_path, activation_path) = (beside(output, "force"), beside(output, "activation"));
    full.write(output)?;
    force_file.write(&force_path)?;
    activation_file.write(&activation_path)?;
    Ok(vec![output.to_path_buf(), force_path, activation_path])
}

/// `time` and one column per muscle named after the muscle: its first column `<muscle>.<field>`
/// of `fields` that the table has (NaN where it has none); with the field used per muscle.
fn per_muscle<'a>(table: &Table, muscles: &[String], fields: &[&'a str]) -> (Table, Vec<&'a str>) {
    let mut names = vec!["time".to_string()];
    names.extend(muscles.iter().cloned());
    let mut out = Table::with_names(&names);
    let rows = table.rows();
    out.columns[0] = table
        .column("time")
        .map_or_else(|| vec![f64::NAN; rows], <[f64]>::to_vec);
    let mut used = Vec::with_capacity(muscles.len());
    for (i, mu) in muscles.iter().enumerate() {
        let found = fields
            .iter()
            .find_map(|f| table.column(&format!("{mu}.{f}")).map(|c| (*f, c.to_vec())));
        let (field, values) = found.unwrap_or(("none", vec![f64::NAN; rows]));
        used.push(field);
        out.columns[i + 1] = values;
    }
    (out, used)
}

/// The method's name in the files' descriptions.
fn method(static_mode: bool) -> &'static str {
    if static_mode {
        "static mode (stationary muscle bounds)"
    } else {
        "inverse dynamic optimisation with muscle dynamics (Happee 1994)"
    }
}

/// The three `.sto` files of a solution: the whole solution, OpenSim's forces and its
/// activations (`which`: the column used per muscle), holding these tables.
fn storage_files(static_mode: bool, full: Table, forces: Table, activation: Table, which: &[&str]) -> [Storage; 3] {
    let method = method(static_mode);
    let mut which = which.to_vec();
    which.dedup();
    [
        Storage::new(
            "myoinverse solution",
            false,
            vec![format!(
                "The whole solution of myoinverse, {method}: the columns of SOLUTION.csv (docs/file-formats.md)."
            )],
            full,
        ),
        Storage::new(
            "Static Optimization",
            false,
            vec![
                format!("This file contains muscle forces (N) from myoinverse, {method}."),
                String::new(),
            ],
            forces,
        ),
        Storage::new(
            "Static Optimization",
            false,
            vec![
                format!(
                    "This file contains muscle activations from myoinverse, {method}: each muscle's `{}` column.",
                    which.join("` / `")
                ),
                String::new(),
            ],
            activation,
        ),
    ]
}

/// `<stem>_<suffix>.sto` beside `output`.
fn beside(output: &Path, suffix: &str) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    output.with_file_name(format!("{stem}_{suffix}.sto"))
}

/// One streamed file: where it goes, and which of the solution's columns it holds (`None`: a
/// column of NaN, a muscle without such a field).
struct Stream {
    path: PathBuf,
    file: StreamedFile,
    columns: Vec<Option<usize>>,
}

/// The solve's sink of `myoinverse solve`: each finished row straight to the output files, as
/// [`write_solution`] would write them (CSV, or the three `.sto` files), committed atomically
/// by [`SolutionWriter::commit`]. Holds one row, whatever the number of samples.
pub struct SolutionWriter {
    output: PathBuf,
    static_mode: bool,
    storage: bool,
    streams: Vec<Stream>,
    layout: Option<SolutionLayout>,
    values: Vec<f64>,
    line: String,
    rows: usize,
    first: f64,
    last: f64,
}

impl SolutionWriter {
    /// A writer of `output` (CSV, or `.sto` by the extension) for a solve in `static_mode`.
    pub fn new(output: &Path, static_mode: bool) -> Self {
        Self {
            output: output.to_path_buf(),
            static_mode,
            storage: is_storage_path(output),
            streams: Vec::new(),
            layout: None,
            values: Vec::new(),
            line: String::new(),
            rows: 0,
            first: f64::NAN,
            last: f64::NAN,
        }
    }

    /// Rows written, and the first and last sample times (s).
    pub fn extent(&self) -> (usize, f64, f64) {
        (self.rows, self.first, self.last)
    }

    /// Renames every file over its target; returns the paths written.
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        let mut written = Vec::with_capacity(self.streams.len());
        for stream in self.streams {
            stream.file.commit()?;
            written.push(stream.path);
        }
        Ok(written)
    }
}

/// `time` and per muscle the index of its first column `<muscle>.<field>` of `fields` in
/// `names`, with the field used (what [`per_muscle`] reads from a whole table).
fn per_muscle_columns<'a>(
    names: &[String],
    muscles: &[String],
    fields: &[&'a str],
) -> (Vec<Option<usize>>, Vec<&'a str>) {
    let find = |name: &str| names.iter().position(|n| n == name);
    let mut columns = vec![find("time")];
    let mut used = Vec::with_capacity(muscles.len());
    for mu in muscles {
        let found = fields.iter().find_map(|f| find(&format!("{mu}.{f}")).map(|c| (*f, c)));
        used.push(found.map_or("none", |(f, _)| f));
        columns.push(found.map(|(_, c)| c));
    }
    (columns, used)
}

impl SolutionSink for SolutionWriter {
    fn begin(&mut self, layout: &SolutionLayout) -> Result<()> {
        let names = layout.column_names();
        let all: Vec<Option<usize>> = (0..names.len()).map(Some).collect();
        if !self.storage {
            let mut file = StreamedFile::create(&self.output)?;
            file.write(&(names.join(",") + "\n"))?;
            self.streams.push(Stream {
                path: self.output.clone(),
                file,
                columns: all,
            });
        } else {
            let mut outputs = vec!["time".to_string()];
            outputs.extend(layout.muscle_names.iter().cloned());
            let (force, _) = per_muscle_columns(&names, &layout.muscle_names, &["force"]);
            let (activation, which) =
                per_muscle_columns(&names, &layout.muscle_names, &["activation", "active_state", "input"]);
            let files = storage_files(
                self.static_mode,
                Table::with_names(&names),
                Table::with_names(&outputs),
                Table::with_names(&outputs),
                &which,
            );
            let paths = [
                self.output.clone(),
                beside(&self.output, "force"),
                beside(&self.output, "activation"),
            ];
            let columns = [all, force, activation];
            for ((storage, path), columns) in files.iter().zip(paths).zip(columns) {
                let mut file = StreamedFile::create(&path)?;
                file.write(&storage.header_text(layout.samples))?;
                self.streams.push(Stream { path, file, columns });
            }
        }
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn row(&mut self, row: &SolutionRow<'_>) -> Result<()> {
        let Some(layout) = &self.layout else {
            return Err(Error::invalid("a solution row before its layout"));
        };
        self.values.clear();
        layout.row_values(row, &mut self.values);
        let status = layout.status_text(row.status);
        let separator = if self.storage { '\t' } else { ',' };
        for stream in &mut self.streams {
            self.line.clear();
            for (k, column) in stream.columns.iter().enumerate() {
                if k > 0 {
                    self.line.push(separator);
                }
                // the values skip `status`, the text column second in the file
                let value = match column {
                    Some(1) => {
                        self.line.push_str(&status);
                        continue;
                    }
                    Some(0) => self.values[0],
                    Some(c) => self.values[c - 1],
                    None => f64::NAN,
                };
                if self.storage {
                    push_storage_number(&mut self.line, value);
                } else {
                    push_csv_number(&mut self.line, value);
                }
            }
            self.line.push('\n');
            stream.file.write(&self.line)?;
        }
        if self.rows == 0 {
            self.first = row.time;
        }
        self.last = row.time;
        self.rows += 1;
        Ok(())
    }

    fn finish(&mut self, _diagnostics: &Diagnostics) -> Result<()> {
        Ok(())
    }
}
