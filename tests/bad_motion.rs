//! The CSV motion catalogue of bad input: each case a small inline table read as a motion of
//! the paper's arm (DOF `shoulder`), with the error expected — message fragment, file, line
//! and column. None panics; every message names what was expected.

use std::path::Path;

use myoinverse::io::Table;
use myoinverse::{Model, Motion, Result};

const HEADER: &str = "time,shoulder,shoulder.vel,shoulder.acc";

fn read(text: &str) -> Result<Motion> {
    let model = Model::happee1994_arm();
    Table::parse(text, Path::new("m.csv")).and_then(|t| Motion::from_table(&t, model.dof_names()))
}

/// Asserts the error of `text` starts with `m.csv:<place>: ` and contains every fragment.
fn expect(text: &str, place: &str, fragments: &[&str]) {
    let e = match read(text) {
        Ok(_) => panic!("read as a motion: expected an error at {place}"),
        Err(e) => e.to_string(),
    };
    assert!(e.starts_with(&format!("m.csv:{place}: ")), "expected at {place}: {e}");
    for f in fragments {
        assert!(e.contains(f), "expected `{f}` in: {e}");
    }
}

#[test]
fn a_motion_without_a_time_column_says_the_file_needs_one() {
    expect(
        "shoulder,shoulder.vel,shoulder.acc\n0,0,0\n",
        "1",
        &[
            "no column `time`",
            "every data file starts with a time column",
            "the header has: shoulder",
        ],
    );
}

#[test]
fn unsorted_and_repeated_times_are_errors_at_the_later_time() {
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.02,0,0,0\n0.01,0,0,0\n"),
        "4:1",
        &["time not increasing", "strictly increasing"],
    );
    expect(
        &format!("{HEADER}\n0,0,0,0\n0,0,0,0\n"),
        "3:1",
        &["time repeated", "strictly increasing"],
    );
}

#[test]
fn nan_infinite_empty_and_non_numeric_cells_are_errors_at_their_cell() {
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,NaN,0,0\n"),
        "3:2",
        &["`shoulder`", "non-finite value (NaN): expected a finite number"],
    );
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,0,inf,0\n"),
        "3:3",
        &["`shoulder.vel`", "non-finite value (inf)"],
    );
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,0,0,-inf\n"),
        "3:4",
        &["`shoulder.acc`", "(-inf)"],
    );
    expect(&format!("{HEADER}\n0,0,0,0\nnan,0,0,0\n"), "3:1", &["`time`", "(NaN)"]);
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,0,,0\n"),
        "3:3",
        &["`shoulder.vel` has a missing"],
    );
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,0,abc,0\n"),
        "3:3",
        &["`abc` in column `shoulder.vel` is not a number: expected a number"],
    );
    expect(
        &format!("{HEADER},shoulder.torque_ext\n0,0,0,0,\n0.01,0,0,0,1\n"),
        "2:5",
        &["`shoulder.torque_ext` has a missing"],
    );
}

#[test]
fn ragged_rows_are_errors_at_the_first_missing_or_extra_cell() {
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,0,0\n"),
        "3:4",
        &["3 cells where the header has 4 columns", "expected one cell per column"],
    );
    expect(
        &format!("{HEADER}\n0,0,0,0\n0.01,0,0,0,5\n"),
        "3:5",
        &["5 cells where the header has 4 columns"],
    );
}

#[test]
fn missing_dof_and_derivative_columns_name_what_is_needed() {
    expect(
        "time,elbow,elbow.vel,elbow.acc\n0,0,0,0\n",
        "1",
        &[
            "no column for the model's DOF(s) shoulder",
            "model DOFs: shoulder",
            "the header has: time, elbow",
        ],
    );
    expect(
        "time,shoulder,shoulder.vel\n0,0,0\n",
        "1",
        &["no accelerations `shoulder.acc`", "--smooth"],
    );
    expect("time,shoulder\n0,0\n", "1", &["no velocities `shoulder.vel`"]);
}

#[test]
fn empty_files_a_header_only_and_bad_headers_are_errors() {
    expect("", "1", &["the file is empty: expected a header line"]);
    expect("\n  \n\n", "1", &["the file is empty"]);
    expect(
        &format!("{HEADER}\n"),
        "2",
        &["no data rows: expected at least one row"],
    );
    expect(
        "time,shoulder,shoulder\n0,0,0\n",
        "1:3",
        &["the column `shoulder` appears twice"],
    );
    expect("time,,shoulder\n0,0,0\n", "1:2", &["an empty column name"]);
}

#[test]
fn extra_unknown_columns_are_read_past_and_named_as_a_warning() {
    let model = Model::happee1994_arm();
    let text =
        format!("{HEADER},shoulderr.torque_ext,anteflexor.force,foo,status\n0,0,0,0,1,2,3,ok\n0.01,0,0,0,1,2,3,ok\n");
    let table = Table::parse(&text, Path::new("m.csv")).unwrap();
    let motion = Motion::from_table(&table, model.dof_names()).unwrap();
    assert_eq!(motion.samples(), 2);
    // the misspelt DOF and the stray column are named; the muscle's column and `status` are known
    let ignored = Motion::ignored_columns(&table, model.dof_names(), &model.muscle_names());
    assert_eq!(ignored, ["shoulderr.torque_ext", "foo"]);
}

#[test]
fn a_byte_order_mark_and_windows_line_ends_are_read() {
    let text = format!("\u{feff}{HEADER}\r\n0,0,0,0\r\n0.01,0.1,0,0\r\n");
    let motion = read(&text).unwrap();
    assert_eq!(motion.time, [0.0, 0.01]);
    assert_eq!(motion.position, [0.0, 0.1]);
}
