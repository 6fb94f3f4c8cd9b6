//! `myoinverse solve` streams: rows are written as the solve finishes them and a plain CSV
//! motion is read block by block, and the files are byte for byte those of the in-memory path
//! (`--in-memory`, a hidden option: the whole `Solution`, written at the end). Also: a bad row
//! deep in a long file is reported at its line, a sink's error stops the solve, and the rows a
//! sink receives are the in-memory solution's.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use myoinverse::inverse::{solve, solve_into, Diagnostics, InverseOptions, SolutionLayout, SolutionRow, SolutionSink};
use myoinverse::{Error, Model, Motion};

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-streamed-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn myoinverse(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_myoinverse"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Solves `motion` on `model` with `extra` options both ways into `dir`, output `name`, and
/// compares every file written and the printed summary (paths aside).
fn same_both_ways(dir: &Path, model: &str, motion: &Path, name: &str, extra: &[&str]) {
    let mut runs = Vec::new();
    for way in ["streamed", "in_memory"] {
        let sub = dir.join(way);
        std::fs::create_dir_all(&sub).unwrap();
        let output = sub.join(name);
        let mut args = vec!["solve", model, motion.to_str().unwrap(), "-o", output.to_str().unwrap()];
        args.extend_from_slice(extra);
        if way == "in_memory" {
            args.push("--in-memory");
        }
        let (code, stdout, stderr) = myoinverse(&args);
        assert!(code == 0 || code == 4, "{way} {name}: exit {code}: {stderr}");
        let stdout = stdout.replace(sub.to_str().unwrap(), "");
        runs.push((sub, stdout, stderr));
    }
    let (a, b) = (&runs[0], &runs[1]);
    assert_eq!(a.1, b.1, "{name}: the printed summaries differ");
    assert_eq!(a.2, b.2, "{name}: the warnings differ");
    let mut files: Vec<_> = std::fs::read_dir(&a.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for file in files {
        let (x, y) = (
            std::fs::read(a.0.join(&file)).unwrap(),
            std::fs::read(b.0.join(&file)).unwrap(),
        );
        assert!(
            x == y,
            "{name}: {file:?} differs between the streamed and the in-memory solve"
        );
    }
}

/// 15 s of the planar arm's flexion-extension at 100 Hz: 1501 samples, more than one block of
/// the block-wise reader.
fn long_planar_motion(dir: &Path) -> PathBuf {
    let model = Model::from_file("models/planar_arm/planar_arm.ron").unwrap();
    let motion = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, 15.0).unwrap();
    assert!(motion.samples() > 1024);
    let path = dir.join("planar_motion.csv");
    motion.to_table().write(&path).unwrap();
    path
}

#[test]
fn the_streamed_files_are_the_in_memory_files_byte_for_byte() {
    let dir = folder("bytes");
    let planar = long_planar_motion(&dir);
    let planar_model = "models/planar_arm/planar_arm.ron";
    same_both_ways(&dir, planar_model, &planar, "dynamic.csv", &[]);
    same_both_ways(&dir, planar_model, &planar, "dynamic.sto", &[]);
    same_both_ways(&dir, planar_model, &planar, "static.sto", &["--static"]);
    same_both_ways(&dir, planar_model, &planar, "resampled.csv", &["--dt", "0.02"]);
    // the paper's arm on the demo's movement, with its inputs and forces as extra columns
    // (ignored, with a warning)
    let model = Model::happee1994_arm();
    let sim = common::demo_movement(&model, 0.01);
    let path = dir.join("arm_motion.csv");
    sim.to_table().write(&path).unwrap();
    same_both_ways(&dir, "happee1994_arm", &path, "arm.csv", &[]);
    same_both_ways(&dir, "happee1994_arm", &path, "arm.sto", &["--one-stage"]);
    // OpenSim's arm26 from its .mot, smoothed: read whole, rows still streamed
    same_both_ways(
        &dir,
        "models/arm26/arm26.ron",
        Path::new("models/arm26/arm26_InverseKinematics.mot"),
        "arm26.sto",
        &["--lowpass", "6", "--static"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_row_deep_in_a_long_file_is_reported_at_its_line() {
    let dir = folder("bad");
    let planar = long_planar_motion(&dir);
    let text = std::fs::read_to_string(&planar).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // line 1400 of the file (row 1399): a cell that is not a number
    let mut cells: Vec<String> = lines[1399].split(',').map(str::to_string).collect();
    cells[1] = "oops".into();
    lines[1399] = cells.join(",");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let output = dir.join("out.csv");
    let model = "models/planar_arm/planar_arm.ron";
    let (streamed, _, e1) = myoinverse(&["solve", model, bad.to_str().unwrap(), "-o", output.to_str().unwrap()]);
    let (whole, _, e2) = myoinverse(&[
        "solve",
        model,
        bad.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--in-memory",
    ]);
    assert_eq!((streamed, whole), (3, 3), "{e1}\n{e2}");
    assert_eq!(e1, e2);
    assert!(e1.contains("1400"), "the error does not name line 1400: {e1}");
    assert!(!output.exists(), "a failed solve left an output file");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "a temporary file stayed: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Keeps every row's forces and residuals; fails at row `fail_at`, if given.
#[derive(Default)]
struct Rows {
    force: Vec<f64>,
    residual: Vec<f64>,
    samples: Vec<usize>,
    layout: Option<SolutionLayout>,
    finished: Option<Diagnostics>,
    fail_at: Option<usize>,
}

impl SolutionSink for Rows {
    fn begin(&mut self, layout: &SolutionLayout) -> myoinverse::Result<()> {
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn row(&mut self, row: &SolutionRow<'_>) -> myoinverse::Result<()> {
        if Some(row.sample) == self.fail_at {
            return Err(Error::invalid("the disk is full"));
        }
        self.samples.push(row.sample);
        self.force.extend_from_slice(row.force);
        self.residual.extend_from_slice(row.residual);
        Ok(())
    }

    fn finish(&mut self, diagnostics: &Diagnostics) -> myoinverse::Result<()> {
        self.finished = Some(diagnostics.clone());
        Ok(())
    }
}

#[test]
fn a_sink_gets_the_in_memory_rows_in_order_and_its_error_stops_the_solve() {
    let model = Model::from_file("models/planar_arm/planar_arm.ron").unwrap();
    let motion = Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, 2.0).unwrap();
    let options = InverseOptions::default();
    let whole = solve(&model, &motion, &options).unwrap();
    let mut rows = Rows::default();
    let diagnostics = solve_into(&model, &motion, &options, &mut rows).unwrap();
    assert_eq!(rows.samples, (0..motion.samples()).collect::<Vec<_>>());
    assert_eq!(rows.layout.as_ref().map(|l| l.samples), Some(motion.samples()));
    assert_eq!(rows.layout.unwrap().column_names(), whole.to_table().names);
    // bit-equal, NaN where undetermined alike
    let same = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same(&rows.force, &whole.force));
    assert!(same(&rows.residual, &whole.residual));
    assert_eq!(rows.finished.as_ref(), Some(&diagnostics));
    assert_eq!(diagnostics.fast_path_solves, whole.diagnostics.fast_path_solves);
    assert_eq!(diagnostics.muscle_simulations, whole.diagnostics.muscle_simulations);
    let mut failing = Rows {
        fail_at: Some(50),
        ..Default::default()
    };
    let error = solve_into(&model, &motion, &options, &mut failing).unwrap_err();
    assert!(error.to_string().contains("the disk is full"), "{error}");
    assert_eq!(failing.samples.len(), 50);
    assert!(failing.finished.is_none());
}
