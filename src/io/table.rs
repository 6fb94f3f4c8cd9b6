//! A CSV table of numbers with one header line: the format of every data file of myoinverse.
//!
//! Values are SI; an empty cell is a missing value (read as NaN, written as empty). Text columns
//! (such as a solution's `status`) are kept as text alongside.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::{Error, Location, Result};

/// A table of named columns, read from or written to CSV.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Where the table was read from (for messages), or a label.
    pub source: PathBuf,
    /// Column names, in file order.
    pub names: Vec<String>,
    /// Columns of numbers (NaN where a cell is empty or text).
    pub columns: Vec<Vec<f64>>,
    /// The raw text of columns that hold text (`None` for numeric columns).
    pub text: Vec<Option<Vec<String>>>,
    /// The line of the file that holds the column names (1 for CSV; after the header of an
    /// OpenSim storage file); 0 is read as 1. Row r is on line `header_line + 1 + r`.
    pub header_line: usize,
}

impl Table {
    /// An empty table with these column names.
    pub fn with_names<S: AsRef<str>>(names: &[S]) -> Self {
        Self {
            source: PathBuf::new(),
            names: names.iter().map(|s| s.as_ref().to_string()).collect(),
            columns: vec![Vec::new(); names.len()],
            text: vec![None; names.len()],
            header_line: 1,
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The index of the column `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The numbers of column `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index(name).map(|i| self.columns[i].as_slice())
    }

    /// The numbers of column `name`, or an error naming the file and the missing column.
    pub fn require(&self, name: &str, why: &str) -> Result<&[f64]> {
        self.column(name).ok_or_else(|| Error::Data {
            location: Location::new(&self.source, self.header_line.max(1), 0),
            message: format!("no column `{name}` {why} (the header has: {})", self.names.join(", ")),
        })
    }

    /// The text of column `name` (for text columns such as `status`).
    pub fn text_column(&self, name: &str) -> Option<&[String]> {
        self.index(name).and_then(|i| self.text[i].as_deref())
    }

    /// Appends a row of numbers (NaN is written as an empty cell).
    pub fn push_row(&mut self, row: &[f64]) {
        for (c, &v) in self.columns.iter_mut().zip(row) {
            c.push(v);
        }
    }

    /// Adds a text column.
    pub fn push_text_column(&mut self, name: &str, values: Vec<String>) {
        self.names.push(name.to_string());
        self.columns.push(vec![f64::NAN; values.len()]);
        self.text.push(Some(values));
    }

    /// Reads a CSV file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses CSV text; `source` names it in messages. A column is text when any of its
    /// cells is not a number; `time` and every other column must then be checked by the user.
    pub fn parse(text: &str, source: &Path) -> Result<Self> {
        let at = |line: usize, column: usize, message: String| Error::Data {
            location: Location::new(source, line, column),
            message,
        };
        // a byte-order mark (spreadsheets write one) is not part of the first column's name
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| at(1, 0, "the file is empty: expected a header line".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(at(
                    1,
                    i + 1,
                    "an empty column name in the header: expected a name for every column".into(),
                ));
            }
            if names[..i].contains(n) {
                return Err(at(
                    1,
                    i + 1,
                    format!("the column `{n}` appears twice in the header: expected each name once"),
                ));
            }
        }
        let mut table = Table {
            source: source.to_path_buf(),
            ..Table::with_names(&names)
        };
        let mut raw: Vec<Vec<String>> = vec![Vec::new(); names.len()];
        for (number, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                // reported at the first missing cell of a short row, the first extra cell of a long one
                let column = cells.len().min(names.len()) + 1;
                return Err(at(
                    number + 1,
                    column,
                    format!(
                        "{} cells where the header has {} columns: expected one cell per column on every row",
                        cells.len(),
                        names.len()
                    ),
                ));
            }
            for (c, cell) in cells.iter().enumerate() {
                raw[c].push(cell.to_string());
            }
        }
        for (c, cells) in raw.into_iter().enumerate() {
            let parsed: Vec<Option<f64>> = cells
                .iter()
                .map(|s| {
                    if s.is_empty() {
                        Some(f64::NAN)
                    } else {
                        s.parse::<f64>().ok()
                    }
                })
                .collect();
            if parsed.iter().all(Option::is_some) {
                table.columns[c] = parsed.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            } else {
                table.columns[c] = parsed.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
                table.text[c] = Some(cells);
            }
        }
        Ok(table)
    }

    /// The line and column of cell (`row`, `column`) as a location (the column names are on
    /// [`Table::header_line`], line 1 of a CSV file).
    pub fn location(&self, row: usize, column: usize) -> Location {
        Location::new(&self.source, self.header_line.max(1) + 1 + row, column + 1)
    }

    /// Checks that column `name` holds only numbers (no text, no empty cell, no NaN or infinity).
    pub fn require_numbers(&self, name: &str, why: &str) -> Result<&[f64]> {
        let c = self.index(name);
        let values = self.require(name, why)?;
        let c = c.unwrap_or(0);
        if let Some(text) = &self.text[c] {
            let row = values.iter().position(|v| v.is_nan()).unwrap_or(0);
            return Err(Error::Data {
                location: self.location(row, c),
                message: format!("`{}` in column `{name}` is not a number: expected a number", text[row]),
            });
        }
        if let Some(row) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::Data {
                location: self.location(row, c),
                message: format!(
                    "column `{name}` has a missing or non-finite value ({}): expected a finite number",
                    values[row]
                ),
            });
        }
        Ok(values)
    }

    /// Checks that `time` exists, is numeric and strictly increasing; returns it.
    pub fn require_time(&self) -> Result<&[f64]> {
        let t = self.require_numbers("time", "(s): every data file starts with a time column")?;
        let c = self.index("time").unwrap_or(0);
        if t.is_empty() {
            return Err(Error::Data {
                location: Location::new(&self.source, self.header_line.max(1) + 1, 0),
                message: "no data rows: expected at least one row of numbers after the header".into(),
            });
        }
        for k in 1..t.len() {
            if t[k] <= t[k - 1] {
                let what = if t[k] == t[k - 1] { "repeated" } else { "not increasing" };
                return Err(Error::Data {
                    location: self.location(k, c),
                    message: format!(
                        "time {what}: {} s after {} s (times must be strictly increasing)",
                        t[k],
                        t[k - 1]
                    ),
                });
            }
        }
        Ok(t)
    }

    /// The table as CSV text (numbers with 12 significant digits, NaN as an empty cell).
    pub fn to_csv(&self) -> String {
        let mut s = self.names.join(",");
        s.push('\n');
        for r in 0..self.rows() {
            for c in 0..self.names.len() {
                if c > 0 {
                    s.push(',');
                }
                match &self.text[c] {
                    Some(text) => s.push_str(&text[r]),
                    None => push_csv_number(&mut s, self.columns[c][r]),
                }
            }
            s.push('\n');
        }
        s
    }

    /// Writes the table as CSV, atomically: to a temporary file beside `path`, renamed over it
    /// (an existing file is replaced; a failed write leaves no partial file behind).
    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, self.to_csv().as_bytes())
    }
}

/// Appends a CSV cell for `v` to `out`: 12 significant digits, as short as that allows; empty
/// for NaN or an infinity (what [`Table::to_csv`] writes).
///
/// The text is the one Rust prints for the double nearest `v` rounded to 12 significant digits
/// (plain for 1e-5 <= |v| < 1e15, with an exponent otherwise), built from the rounded digits
/// themselves: for a normal double the 12-digit decimal is that double's shortest form, so no
/// second formatting and no parse are needed, and nothing is allocated (writing the solution
/// rows was a third of a solve of the paper's arm).
pub fn push_csv_number(out: &mut String, v: f64) {
    if !v.is_finite() {
        return;
    }
    if v == 0.0 {
        out.push('0');
        return;
    }
    if v.abs() < 1e-290 {
        // below it a double holds fewer than 12 digits: its shortest form is shorter
        let mut text = StackText::default();
        let _ = write!(text, "{v:.11e}");
        let parsed: f64 = text.as_str().parse().unwrap_or(v);
        let _ = write!(out, "{parsed:e}");
        return;
    }
    let mut text = StackText::default();
    let _ = write!(text, "{:.11e}", v.abs());
    // `{:.11e}` of a positive normal double is always `d.ddddddddddde<exponent>`
    let t = &text.bytes[..text.len];
    let mut digits = [0u8; 12];
    digits[0] = t[0];
    digits[1..].copy_from_slice(&t[2..13]);
    let (negative, magnitude) = match t[14] {
        b'-' => (true, &t[15..]),
        _ => (false, &t[14..]),
    };
    let magnitude = magnitude.iter().fold(0i32, |e, &b| 10 * e + i32::from(b - b'0'));
    let exponent = if negative { -magnitude } else { magnitude };
    let mut n = 12;
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    let digits = &digits[..n];
    let mut cell = StackText::default();
    if v < 0.0 {
        cell.push(b"-");
    }
    if (-5..15).contains(&exponent) {
        if exponent < 0 {
            cell.push(b"0.");
            cell.push(&b"0000"[..(-exponent - 1) as usize]);
            cell.push(digits);
        } else {
            let whole = exponent as usize + 1;
            if n <= whole {
                cell.push(digits);
                cell.push(&b"00000000000000"[..whole - n]);
            } else {
                cell.push(&digits[..whole]);
                cell.push(b".");
                cell.push(&digits[whole..]);
            }
        }
        out.push_str(cell.as_str());
    } else {
        cell.push(&digits[..1]);
        if n > 1 {
            cell.push(b".");
            cell.push(&digits[1..]);
        }
        out.push_str(cell.as_str());
        let _ = write!(out, "e{exponent}");
    }
}

/// A short text on the stack (a formatted number), so formatting allocates nothing.
struct StackText {
    bytes: [u8; 40],
    len: usize,
}

impl Default for StackText {
    fn default() -> Self {
        Self { bytes: [0; 40], len: 0 }
    }
}

impl StackText {
    /// Appends ASCII bytes (the caller's digits and signs; at most the 40 bytes it holds).
    fn push(&mut self, ascii: &[u8]) {
        let end = self.len + ascii.len();
        self.bytes[self.len..end].copy_from_slice(ascii);
        self.len = end;
    }

    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl std::fmt::Write for StackText {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_numbers_text_and_missing_cells_and_writes_them_back() {
        let t = Table::parse(
            "time,status,x\n0,ok,1.5\n0.01,infeasible(shoulder),\n",
            Path::new("a.csv"),
        )
        .unwrap();
        assert_eq!(t.rows(), 2);
        assert_eq!(t.column("x").unwrap()[0], 1.5);
        assert!(t.column("x").unwrap()[1].is_nan());
        assert_eq!(t.text_column("status").unwrap()[1], "infeasible(shoulder)");
        let back = Table::parse(&t.to_csv(), Path::new("b.csv")).unwrap();
        assert_eq!(back.text_column("status"), t.text_column("status"));
        assert_eq!(back.column("time"), t.column("time"));
    }

    #[test]
    fn repeated_and_unsorted_times_and_nan_are_errors_with_places() {
        let t = Table::parse("time,x\n0,1\n0.01,2\n0.01,3\n", Path::new("m.csv")).unwrap();
        let e = t.require_time().unwrap_err().to_string();
        assert!(e.starts_with("m.csv:4:1:") && e.contains("repeated"), "{e}");
        let t = Table::parse("time,x\n0,1\n-0.01,2\n", Path::new("m.csv")).unwrap();
        assert!(t.require_time().unwrap_err().to_string().contains("not increasing"));
        let t = Table::parse("time,x\n0,1\n0.01,NaN\n", Path::new("m.csv")).unwrap();
        let e = t.require_numbers("x", "").unwrap_err().to_string();
        assert!(e.starts_with("m.csv:3:2:"), "{e}");
        let t = Table::parse("time,x\n0,1\n0.01,1.2.3\n", Path::new("m.csv")).unwrap();
        let e = t.require_numbers("x", "").unwrap_err().to_string();
        assert!(e.starts_with("m.csv:3:2:") && e.contains("1.2.3"), "{e}");
    }

    fn format_number(v: f64) -> String {
        let mut s = String::new();
        push_csv_number(&mut s, v);
        s
    }

    /// The text as first written: 12 significant digits by formatting, the parsed double
    /// printed again. The fast form must give the same bytes.
    fn by_two_formattings(v: f64) -> String {
        if v == 0.0 {
            return "0".into();
        }
        let parsed: f64 = format!("{v:.11e}").parse().unwrap();
        if (1e-5..1e15).contains(&parsed.abs()) {
            format!("{parsed}")
        } else {
            format!("{parsed:e}")
        }
    }

    #[test]
    fn numbers_keep_twelve_significant_digits() {
        assert_eq!(format_number(0.000610670606019), "0.000610670606019");
        assert_eq!(format_number(12.5), "12.5");
        assert_eq!(format_number(-3e20), "-3e20");
        assert_eq!(format_number(1.0 / 3.0), "0.333333333333");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(f64::NAN), "");
        let v = std::f64::consts::PI;
        let back: f64 = format_number(v).parse().unwrap();
        assert!((back - v).abs() < 1e-11);
    }

    #[test]
    fn the_fast_text_is_byte_for_byte_the_two_formattings_text() {
        let mut specials = vec![
            1e-5,
            9.999999999995e-6,
            9.9999999999949e-6,
            1e15,
            999999999999950.0,
            999999999999949.0,
            1e14,
            123456789012345.0,
            0.1,
            0.2,
            0.3,
            1.0,
            10.0,
            100.0,
            1e-300,
            1e-290,
            2e-290,
            5e-324,
            2.2e-308,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1234567890125,
            0.1234567890135,
            299792458.0,
            1e300,
            7e-7,
        ];
        specials.extend(specials.clone().iter().map(|v| -v));
        // every exponent, several mantissas, and a stream of arbitrary bit patterns
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for e in -323..=308 {
            for _ in 0..20 {
                let m = 1.0 + (next() >> 11) as f64 / (1u64 << 53) as f64 * 9.0;
                specials.push(m * 10f64.powi(e));
            }
        }
        for _ in 0..200_000 {
            let v = f64::from_bits(next());
            if v.is_finite() {
                specials.push(v);
            }
        }
        for v in specials {
            if v.is_finite() {
                assert_eq!(format_number(v), by_two_formattings(v), "{v:e}");
            }
        }
    }
}
