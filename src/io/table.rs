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
pub fn push_csv_number(out: &mut String, v: f64) {
    if v.is_finite() {
        push_number(out, v);
    }
}

/// A number with 12 significant digits, as short as that allows.
#[cfg(test)]
fn format_number(v: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, v);
    s
}

/// `a` (finite, > 0) correctly rounded to 12 significant digits, N 10^(K - 11) with
/// 10^11 <= N < 10^12, where a multiplication by one or two exact powers of ten decides the
/// rounding: `None` when |11 - K| > 44 or the scaled value lies within 1e-3 of a half (its
/// error is at most 2.3e-4), where only the exact algorithm can tell.
fn round_to_twelve_digits(a: f64) -> Option<(u64, i32)> {
    const POWERS: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19,
        1e20, 1e21, 1e22,
    ];
    // floor(log10 a) or one less: floor(e2 log10 2) from the binary exponent (78913 / 2^18)
    let e2 = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let mut k = (e2 * 78913) >> 18;
    for _ in 0..3 {
        let p = 11 - k;
        // one or two exact powers: two roundings, an error of at most 2.3e-4 at 1e12
        let scale = |x: f64, p: i32| -> Option<f64> {
            let power = *POWERS.get(p.unsigned_abs() as usize)?;
            Some(if p >= 0 { x * power } else { x / power })
        };
        let scaled = if p.abs() <= 22 {
            scale(a, p)?
        } else {
            let first = 22 * p.signum();
            scale(scale(a, first)?, p - first)?
        };
        if scaled >= 1e12 {
            k += 1;
            continue;
        }
        if scaled < 1e11 {
            k -= 1;
            continue;
        }
        // (truncation is the floor of a positive number)
        let whole = scaled as u64;
        let fraction = scaled - whole as f64;
        if (fraction - 0.5).abs() <= 1e-3 {
            return None;
        }
        let n = whole + u64::from(fraction > 0.5);
        return Some(if n >= 1_000_000_000_000 {
            (n / 10, k + 1)
        } else {
            (n, k)
        });
    }
    None
}

/// A fixed buffer that `write!` formats into without allocating.
struct Digits {
    bytes: [u8; 40],
    len: usize,
}

impl std::fmt::Write for Digits {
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

/// Appends `v` (finite) with 12 significant digits, as short as that allows: the digits of the
/// correctly rounded `{v:.11e}` without their trailing zeros, laid out as `{}` prints the
/// nearest double to them (plain decimals for 1e-5 <= |v| < 1e15, else `{:e}`). That nearest
/// double's shortest representation is those digits (a decimal of at most 15 significant
/// digits survives the round trip, and none shorter can map to it), so these are the bytes of
/// formatting, parsing back and printing that double, without either of the last two steps
/// or any allocation. Subnormal magnitudes take that long way.
fn push_number(out: &mut String, v: f64) {
    if v == 0.0 {
        out.push('0');
        return;
    }
    if v.abs() < 1e-290 {
        let s = format!("{v:.11e}");
        let parsed: f64 = s.parse().unwrap_or(v);
        let _ = write!(out, "{parsed:e}");
        return;
    }
    let mut digits = [0u8; 12];
    let (negative, exponent) = match round_to_twelve_digits(v.abs()) {
        Some((n, exponent)) => {
            // two halves of six digits, each in pairs
            const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
                2021222324252627282930313233343536373839\
                4041424344454647484950515253545556575859\
                6061626364656667686970717273747576777879\
                8081828384858687888990919293949596979899";
            let (high, low) = ((n / 1_000_000) as u32, (n % 1_000_000) as u32);
            for (half, mut h) in [(0, high), (6, low)] {
                for pair in (0..3).rev() {
                    let two = (h % 100) as usize * 2;
                    h /= 100;
                    digits[half + 2 * pair..half + 2 * pair + 2].copy_from_slice(&PAIRS[two..two + 2]);
                }
            }
            (v < 0.0, exponent)
        }
        None => {
            let mut d = Digits { bytes: [0; 40], len: 0 };
            if write!(d, "{v:.11e}").is_err() {
                let _ = write!(out, "{v}");
                return;
            }
            let text = &d.bytes[..d.len];
            // [-]D.DDDDDDDDDDDeK
            let (negative, body) = match text.first() {
                Some(b'-') => (true, &text[1..]),
                _ => (false, text),
            };
            let Some(e) = body.iter().position(|&b| b == b'e') else {
                let _ = write!(out, "{v}");
                return;
            };
            let exponent: i32 = std::str::from_utf8(&body[e + 1..])
                .ok()
                .and_then(|x| x.parse().ok())
                .unwrap_or(0);
            let mut count = 0;
            for &b in &body[..e] {
                if b.is_ascii_digit() && count < digits.len() {
                    digits[count] = b;
                    count += 1;
                }
            }
            (negative, exponent)
        }
    };
    let mut count = digits.len();
    while count > 1 && digits[count - 1] == b'0' {
        count -= 1;
    }
    let digits = &digits[..count];
    // at most: sign, "0.", 5 zeros and 12 digits, or 15 digits and a point
    let mut text = Digits { bytes: [0; 40], len: 0 };
    let mut push = |bytes: &[u8]| {
        text.bytes[text.len..text.len + bytes.len()].copy_from_slice(bytes);
        text.len += bytes.len();
    };
    if negative {
        push(b"-");
    }
    let mut exponent_part = false;
    if (-5..=14).contains(&exponent) {
        if exponent >= 0 {
            let whole = exponent as usize + 1;
            if digits.len() <= whole {
                push(digits);
                (digits.len()..whole).for_each(|_| push(b"0"));
            } else {
                push(&digits[..whole]);
                push(b".");
                push(&digits[whole..]);
            }
        } else {
            push(b"0.");
            (1..-exponent).for_each(|_| push(b"0"));
            push(digits);
        }
    } else {
        push(&digits[..1]);
        if digits.len() > 1 {
            push(b".");
            push(&digits[1..]);
        }
        exponent_part = true;
    }
    // ASCII digits, sign and point only
    out.push_str(std::str::from_utf8(&text.bytes[..text.len]).unwrap_or_default());
    if exponent_part {
        let _ = write!(out, "e{exponent}");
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

    /// The formatting as it was: `{:.11e}`, parsed back, printed.
    fn format_number_reference(v: f64) -> String {
        if v == 0.0 {
            return "0".into();
        }
        let s = format!("{v:.11e}");
        let parsed: f64 = s.parse().unwrap_or(v);
        if (1e-5..1e15).contains(&parsed.abs()) {
            format!("{parsed}")
        } else {
            format!("{parsed:e}")
        }
    }

    #[test]
    fn numbers_are_formatted_as_by_the_round_trip_through_twelve_digits() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut values = vec![
            1e-5,
            9.99999999999e-6,
            9.999999999995e-6,
            1e15,
            9.99999999999949e14,
            999999999999999.9,
            0.5,
            1.0,
            10.0,
            123456789012.5,
            1e-300,
            5e-324,
            -2.5e-310,
            1.7976931348623157e308,
            -0.1,
            0.000610670606019,
        ];
        for _ in 0..200_000 {
            let bits = next();
            values.push(f64::from_bits(bits));
            // numbers of the sizes solutions hold
            let mantissa = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (next() % 40) as i32 - 20;
            values.push((mantissa - 0.5) * 10f64.powi(exponent));
            values.push((mantissa * 1e12).round() / 10f64.powi((next() % 20) as i32));
            // near the halves of the twelfth digit
            let half = ((mantissa * 1e12).round() * 10.0 + 5.0) / 10f64.powi((next() % 30) as i32);
            values.push(half);
            values.push(half * (1.0 + f64::EPSILON));
            values.push(-half * (1.0 - f64::EPSILON));
        }
        // every decimal exponent a double has, subnormals included
        for e in -323..=308 {
            for _ in 0..20 {
                let m = 1.0 + (next() >> 11) as f64 / (1u64 << 53) as f64 * 9.0;
                values.push(m * 10f64.powi(e));
                values.push(-m * 10f64.powi(e));
            }
        }
        for v in values.into_iter().filter(|v| v.is_finite()) {
            assert_eq!(format_number(v), format_number_reference(v), "{v:e}");
        }
    }

    #[test]
    fn numbers_keep_twelve_significant_digits() {
        assert_eq!(format_number(0.000610670606019), "0.000610670606019");
        assert_eq!(format_number(12.5), "12.5");
        let v = std::f64::consts::PI;
        let back: f64 = format_number(v).parse().unwrap();
        assert!((back - v).abs() < 1e-11);
    }
}
