//! OpenSim's motion (`.mot`) and storage (`.sto`) files, read into and written from a [`Table`].
//!
//! The layout (OpenSim 3 and 4, and SIMM's `.mot`): a header of free lines ending in a line
//! `endheader`; its first line is the file's name, and lines `version=1`, `nRows=N`,
//! `nColumns=M` (time included) and `inDegrees=yes|no` are read; other lines are kept as its
//! description. Then one line of column names, the first `time`, and one row per line. Cells are
//! separated by tabs when the names line holds a tab, else by spaces. Column names are coordinate
//! names (`r_elbow_flex`), OpenSim 4 component paths (`/jointset/r_elbow/r_elbow_flex/value`,
//! `.../speed`) or OpenSim 3 state names (`r_elbow_flex_u` for the speed):
//! [`Storage::motion_table`] maps them to myoinverse's `<dof>`, `<dof>.vel` and converts
//! degrees to radians for the model's angular DOFs only.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use super::Table;
use crate::{Error, Location, Result};

/// An OpenSim storage or motion file: its header and its table of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Storage {
    /// The first header line (OpenSim's name of the storage, e.g. `Static Optimization`).
    pub name: String,
    /// `version=` (1 in OpenSim 3 and 4), if given.
    pub version: Option<u32>,
    /// `inDegrees=yes` (true) or `no` (false), if given; see [`Storage::degrees`].
    pub in_degrees: Option<bool>,
    /// The other header lines, as written (free text; SIMM's `# ...`, `datacolumns 12`).
    pub description: Vec<String>,
    /// The columns, `time` first, with [`Table::header_line`] on the names line.
    pub table: Table,
}

/// True when `path` ends in `.mot` or `.sto` (any case): an OpenSim storage file.
pub fn is_storage_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("mot") || e.eq_ignore_ascii_case("sto"))
}

fn at(source: &Path, line: usize, column: usize, message: String) -> Error {
    Error::Data {
        location: Location::new(source, line, column),
        message,
    }
}

impl Storage {
    /// A storage named `name` holding `table` (values in rad where `in_degrees` is false), with
    /// `description` lines in its header and `version=1`.
    pub fn new(name: impl Into<String>, in_degrees: bool, description: Vec<String>, table: Table) -> Self {
        Self {
            name: name.into(),
            version: Some(1),
            in_degrees: Some(in_degrees),
            description,
            table,
        }
    }

    /// Whether angles are in degrees: `inDegrees=yes`, or no `inDegrees` line at all (as in
    /// OpenSim's older motion files, such as its arm26 inverse kinematics, written in degrees).
    pub fn degrees(&self) -> bool {
        self.in_degrees.unwrap_or(true)
    }

    /// Reads a `.mot` or `.sto` file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses storage text; `source` names it in messages (`file:line:column`).
    ///
    /// Errors: no `endheader` line, a bad `version`, `nRows`, `nColumns` or `inDegrees` value,
    /// no or empty or repeated column names, a row with too few or too many cells (at its first
    /// missing or extra cell), an empty line between rows, and `nColumns` or `nRows` that
    /// disagree with the names line or the rows. Non-numeric cells make a text column, as in a
    /// CSV table; reading a motion from it is then an error at that cell.
    pub fn parse(text: &str, source: &Path) -> Result<Self> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines: Vec<&str> = text.lines().collect();
        let Some(end) = lines.iter().position(|l| l.trim() == "endheader") else {
            return Err(at(
                source,
                lines.len().max(1),
                0,
                format!(
                    "no `endheader` line in {} line(s): an OpenSim storage file's header ends with a line `endheader`",
                    lines.len()
                ),
            ));
        };
        let mut storage = Storage {
            name: String::new(),
            version: None,
            in_degrees: None,
            description: Vec::new(),
            table: Table::default(),
        };
        let mut rows_line: Option<(usize, usize)> = None; // (value, line)
        let mut columns_line: Option<(usize, usize)> = None;
        for (i, raw) in lines[..end].iter().enumerate() {
            let line = raw.trim();
            let number = i + 1;
            let keyed = line.split_once('=').map(|(k, v)| (k.trim(), v.trim()));
            let value_column = raw.find('=').map_or(1, |p| p + 2);
            let count = |what: &str, value: &str| -> Result<usize> {
                value.parse::<usize>().map_err(|_| {
                    at(
                        source,
                        number,
                        value_column,
                        format!("`{what}={value}`: expected a whole number of {what}"),
                    )
                })
            };
            match keyed {
                Some(("version", v)) => {
                    storage.version = Some(v.parse::<u32>().map_err(|_| {
                        at(
                            source,
                            number,
                            value_column,
                            format!("`version={v}`: expected a whole number"),
                        )
                    })?);
                }
                Some(("nRows", v)) => rows_line = Some((count("nRows", v)?, number)),
                Some(("nColumns", v)) => columns_line = Some((count("nColumns", v)?, number)),
                Some(("inDegrees", v)) => {
                    storage.in_degrees = Some(match v {
                        "yes" => true,
                        "no" => false,
                        _ => {
                            return Err(at(
                                source,
                                number,
                                value_column,
                                format!("`inDegrees={v}`: expected `yes` or `no`"),
                            ))
                        }
                    });
                }
                _ if i == 0 => storage.name = line.to_string(),
                _ => storage.description.push(raw.trim_end().to_string()),
            }
        }
        let mut rest = lines.iter().enumerate().skip(end + 1);
        let (names_index, names_line) = rest.find(|(_, l)| !l.trim().is_empty()).ok_or_else(|| {
            at(
                source,
                end + 1,
                0,
                "no line of column names after `endheader`: expected `time` and one name per column".into(),
            )
        })?;
        let names_number = names_index + 1;
        let tabs = names_line.contains('\t');
        let split = |line: &'_ str| -> Vec<String> {
            if tabs {
                line.trim_end_matches(['\r', '\n'])
                    .split('\t')
                    .map(|c| c.trim().to_string())
                    .collect()
            } else {
                line.split_whitespace().map(str::to_string).collect()
            }
        };
        let names = split(names_line);
        for (c, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(at(
                    source,
                    names_number,
                    c + 1,
                    "an empty column name: expected a name for every column".into(),
                ));
            }
            if names[..c].contains(n) {
                return Err(at(
                    source,
                    names_number,
                    c + 1,
                    format!("the column `{n}` appears twice: expected each name once"),
                ));
            }
        }
        if let Some((declared, line)) = columns_line {
            if declared != names.len() {
                return Err(at(
                    source,
                    line,
                    1,
                    format!(
                        "nColumns={declared}, but the names on line {names_number} are {} columns (time included)",
                        names.len()
                    ),
                ));
            }
        }
        let mut cells: Vec<Vec<String>> = vec![Vec::new(); names.len()];
        let mut blank: Option<usize> = None;
        let mut rows = 0;
        for (index, line) in rest {
            let number = index + 1;
            if line.trim().is_empty() {
                blank.get_or_insert(number);
                continue;
            }
            if let Some(empty) = blank {
                return Err(at(
                    source,
                    empty,
                    1,
                    "an empty line between rows: expected one row per line up to the end".into(),
                ));
            }
            let row = split(line);
            if row.len() != names.len() {
                return Err(at(
                    source,
                    number,
                    row.len().min(names.len()) + 1,
                    format!(
                        "{} cells where the names line has {} columns: expected one cell per column on every row",
                        row.len(),
                        names.len()
                    ),
                ));
            }
            for (c, cell) in row.into_iter().enumerate() {
                cells[c].push(cell);
            }
            rows += 1;
        }
        if let Some((declared, line)) = rows_line {
            if declared != rows {
                return Err(at(
                    source,
                    line,
                    1,
                    format!("nRows={declared}, but the file has {rows} rows after the names line {names_number}"),
                ));
            }
        }
        let mut table = Table::with_names(&names);
        table.source = source.to_path_buf();
        table.header_line = names_number;
        for (c, column) in cells.into_iter().enumerate() {
            let parsed: Vec<Option<f64>> = column.iter().map(|s| parse_cell(s)).collect();
            table.columns[c] = parsed.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            if parsed.iter().any(Option::is_none) {
                table.text[c] = Some(column);
            }
        }
        storage.table = table;
        Ok(storage)
    }

    /// The file's text: name, `version`, `nRows`, `nColumns`, `inDegrees`, the description,
    /// `endheader`, the tab-separated names and rows. Numbers are written in the shortest form
    /// that reads back to the same `f64`; a missing value as `NaN`.
    pub fn to_text(&self) -> String {
        let t = &self.table;
        let mut s = self.header_text(t.rows());
        for r in 0..t.rows() {
            for c in 0..t.names.len() {
                if c > 0 {
                    s.push('\t');
                }
                match &t.text[c] {
                    Some(text) => s.push_str(&text[r]),
                    None => push_storage_number(&mut s, t.columns[c][r]),
                }
            }
            s.push('\n');
        }
        s
    }

    /// The file's text up to its first row, for a file of `rows` rows: name, `version`,
    /// `nRows`, `nColumns`, `inDegrees`, the description, `endheader` and the tab-separated
    /// names (what [`Storage::to_text`] begins with; for writers that stream the rows).
    pub fn header_text(&self, rows: usize) -> String {
        let t = &self.table;
        let mut s = String::new();
        let _ = writeln!(s, "{}", self.name);
        let _ = writeln!(s, "version={}", self.version.unwrap_or(1));
        let _ = writeln!(s, "nRows={rows}");
        let _ = writeln!(s, "nColumns={}", t.names.len());
        let _ = writeln!(s, "inDegrees={}", if self.degrees() { "yes" } else { "no" });
        for line in &self.description {
            let _ = writeln!(s, "{line}");
        }
        s.push_str("endheader\n");
        s.push_str(&t.names.join("\t"));
        s.push('\n');
        s
    }

    /// Writes the file atomically (a temporary file beside `path`, renamed over it).
    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, self.to_text().as_bytes())
    }

    /// The table as a motion of the DOFs `dofs` (angular where `angular[k]`): component paths
    /// `/jointset/<joint>/<dof>/value` renamed `<dof>`, `.../speed` and OpenSim 3's `<dof>_u`
    /// renamed `<dof>.vel`; in degrees ([`Storage::degrees`]), `<dof>`, `<dof>.vel` and
    /// `<dof>.acc` of angular DOFs converted to rad, rad/s, rad/s^2 (translations stay in m).
    /// Other columns are kept as they are (a motion ignores them).
    ///
    /// Errors: a coordinate path naming no DOF of the model (the column and the model's DOFs
    /// named), two columns for one quantity.
    pub fn motion_table(&self, dofs: &[String], angular: &[bool]) -> Result<Table> {
        let mut table = self.table.clone();
        let header = table.header_line;
        let source = table.source.clone();
        for c in 0..table.names.len() {
            let name = table.names[c].clone();
            let renamed = if let Some(path) = name.strip_prefix('/') {
                let parts: Vec<&str> = path.split('/').collect();
                match parts.as_slice() {
                    ["jointset", .., coordinate, quantity @ ("value" | "speed")] if parts.len() >= 4 => {
                        if !dofs.iter().any(|d| d == coordinate) {
                            return Err(at(
                                &source,
                                header,
                                c + 1,
                                format!(
                                    "the column `{name}` is the coordinate `{coordinate}`, which the model does not have (its coordinates: {})",
                                    dofs.join(", ")
                                ),
                            ));
                        }
                        if *quantity == "value" {
                            coordinate.to_string()
                        } else {
                            format!("{coordinate}.vel")
                        }
                    }
                    _ => name.clone(),
                }
            } else {
                match name.strip_suffix("_u") {
                    Some(dof) if !dofs.contains(&name) && dofs.iter().any(|d| d == dof) => format!("{dof}.vel"),
                    _ => name.clone(),
                }
            };
            if let Some(first) = table.names[..c].iter().position(|n| *n == renamed) {
                return Err(at(
                    &source,
                    header,
                    c + 1,
                    format!(
                        "the columns `{}` and `{name}` both give `{renamed}`: expected one column per quantity",
                        self.table.names[first]
                    ),
                ));
            }
            table.names[c] = renamed;
        }
        if self.degrees() {
            for c in 0..table.names.len() {
                let name = &table.names[c];
                let angle = dofs.iter().zip(angular).any(|(dof, &is_angle)| {
                    is_angle
                        && (name == dof
                            || name
                                .strip_prefix(dof.as_str())
                                .is_some_and(|rest| rest == ".vel" || rest == ".acc"))
                });
                if angle {
                    for v in &mut table.columns[c] {
                        *v *= PI / 180.0;
                    }
                }
            }
        }
        Ok(table)
    }
}

/// A cell as a number: empty and `nan` (any case, either sign, as C libraries write it) are NaN;
/// None when it is not a number.
fn parse_cell(cell: &str) -> Option<f64> {
    if cell.is_empty() {
        return Some(f64::NAN);
    }
    let unsigned = cell.trim_start_matches(['-', '+']);
    if unsigned.eq_ignore_ascii_case("nan") || unsigned.eq_ignore_ascii_case("nan(ind)") {
        return Some(f64::NAN);
    }
    cell.parse::<f64>().ok()
}

/// Appends a storage cell for `v` to `out` (what [`Storage::to_text`] writes): the shortest
/// form that parses back to the same bits, `NaN` for NaN.
pub fn push_storage_number(out: &mut String, v: f64) {
    out.push_str(&exact_number(v));
}

/// `v` in the shortest form that parses back to the same bits (exponent form outside
/// [1e-5, 1e15)); NaN as `NaN`.
fn exact_number(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v == 0.0 || (1e-5..1e15).contains(&v.abs()) || v.is_infinite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_exactly() {
        for v in [
            0.1,
            -1.0 / 3.0,
            1e-20,
            6.02e23,
            0.0,
            -0.0,
            123456.789,
            f64::MIN_POSITIVE,
        ] {
            let back: f64 = exact_number(v).parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v}");
        }
        assert!(parse_cell("-nan").unwrap().is_nan());
        assert!(parse_cell("NaN").unwrap().is_nan());
        assert!(parse_cell("1.2.3").is_none());
    }
}
