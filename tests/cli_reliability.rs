//! The command line as a user meets it: exit codes (2 usage, 3 bad input, 4 solved with
//! infeasible or faulty samples, 0 clean), a motion faster than the muscles can follow solved
//! to its end, byte-identical output across runs and thread counts, and result files written
//! whole or not at all.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use myoinverse::io::Table;
use myoinverse::{Model, Motion};

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
}

/// A fresh folder for one test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-cli-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(command: &mut Command) -> Output {
    command.output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A clean, slow movement of the paper's arm (0.5 Hz sinusoid, 0.6 s at 10 ms).
fn slow_motion(dir: &Path) -> PathBuf {
    let model = Model::happee1994_arm();
    let m = Motion::sinusoid(model.dof_names(), &[0.2], &[0.2], 0.5, 0.01, 0.6).unwrap();
    let path = dir.join("slow.csv");
    m.to_table().write(&path).unwrap();
    path
}

#[test]
fn usage_errors_exit_2_bad_input_3_and_a_clean_solve_0() {
    let dir = folder("codes");
    let out = run(binary().args(["solve", "--no-such-option"]));
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let out = run(binary().arg("frobnicate"));
    assert_eq!(out.status.code(), Some(2));
    let out = run(binary().arg("--help"));
    assert_eq!(out.status.code(), Some(0));

    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "time,shoulder,shoulder.vel,shoulder.acc\n0,0,0,0\n0.01,NaN,0,0\n").unwrap();
    let out = run(binary()
        .args(["solve", "happee1994_arm"])
        .arg(&bad)
        .arg("-o")
        .arg(dir.join("s.csv")));
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("bad.csv:3:2:"), "{}", text(&out.stderr));
    let out = run(binary()
        .args(["solve", "no/such/model.ron"])
        .arg(&bad)
        .arg("-o")
        .arg(dir.join("s.csv")));
    assert_eq!(out.status.code(), Some(3));
    // a value the user must fix (a negative time step): also bad input
    let motion = slow_motion(&dir);
    let out = run(binary()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .arg("-o")
        .arg(dir.join("s.csv"))
        .arg("--dt=-1"));
    assert_eq!(out.status.code(), Some(3));

    let out = run(binary()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .arg("-o")
        .arg(dir.join("s.csv")));
    assert_eq!(out.status.code(), Some(0), "{}{}", text(&out.stdout), text(&out.stderr));
}

#[test]
fn a_movement_faster_than_the_muscles_completes_marked_with_exit_code_4() {
    let dir = folder("fast");
    let model = Model::happee1994_arm();
    // 1 rad in 0.15 s: far beyond what the two muscles' dynamics can follow
    let m = Motion::minimum_jerk(model.dof_names(), &[0.0], &[1.0], 0.1, 0.15, 0.01, 0.5).unwrap();
    let motion = dir.join("fast.csv");
    m.to_table().write(&motion).unwrap();
    let solution = dir.join("solution.csv");
    let out = run(binary()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .arg("-o")
        .arg(&solution));
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(out.status.code(), Some(4), "{stdout}{stderr}");
    let table = Table::read(&solution).unwrap();
    assert_eq!(table.rows(), m.samples(), "every sample is in the file");
    let status = table.text_column("status").unwrap();
    let residual = table.column("shoulder.residual").unwrap();
    let infeasible: Vec<usize> = (0..status.len()).filter(|&j| status[j] != "ok").collect();
    assert!(infeasible.len() >= 3, "{status:?}");
    for &j in &infeasible {
        assert_eq!(status[j], "infeasible(shoulder)", "row {j}");
        assert!(residual[j].abs() > 1e-6, "row {j}: the reserve torque is reported");
    }
    for j in (0..status.len()).filter(|j| !infeasible.contains(j)) {
        assert!(
            residual[j].abs() < 1e-6,
            "row {j}: feasible with residual {}",
            residual[j]
        );
    }
    // no NaN where the method determines a value
    for name in [
        "time",
        "shoulder.torque",
        "shoulder.residual",
        "anteflexor.force",
        "retroflexor.force_ub",
    ] {
        assert!(table.column(name).unwrap().iter().all(|v| v.is_finite()), "{name}");
    }
    // the summary: how many, when, at which DOFs
    assert!(
        stdout.contains(&format!("INFEASIBLE         {} sample(s)", infeasible.len())),
        "{stdout}"
    );
    let first = infeasible[0];
    assert!(
        stdout.contains(&format!("#{first} t={:.3}s (shoulder)", m.time[first])),
        "{stdout}"
    );
    let last = infeasible[infeasible.len() - 1];
    let span = format!(
        "{} sample(s) are infeasible, from t = {:.3} s to {:.3} s, at shoulder ({})",
        infeasible.len(),
        m.time[first],
        m.time[last],
        infeasible.len()
    );
    assert!(stderr.contains(&span), "{stderr}");
}

#[test]
fn solve_gives_byte_identical_files_twice() {
    let dir = folder("det-solve");
    let model = Model::happee1994_arm();
    let m = Motion::minimum_jerk(model.dof_names(), &[0.0], &[1.0], 0.1, 0.3, 0.005, 0.6).unwrap();
    let motion = dir.join("m.csv");
    m.to_table().write(&motion).unwrap();
    let files: Vec<Vec<u8>> = (0..2)
        .map(|k| {
            let path = dir.join(format!("s{k}.csv"));
            let out = run(binary()
                .args(["solve", "happee1994_arm"])
                .arg(&motion)
                .arg("-o")
                .arg(&path));
            assert!(out.status.code() == Some(0) || out.status.code() == Some(4));
            std::fs::read(&path).unwrap()
        })
        .collect();
    assert!(files[0] == files[1], "two solves of one motion differ");
}

#[test]
fn optimise_gives_byte_identical_files_on_one_and_two_threads() {
    let dir = folder("det-opt");
    let files: Vec<(Vec<u8>, Vec<u8>)> = ["1", "2"]
        .iter()
        .map(|threads| {
            let inputs = dir.join(format!("u{threads}.csv"));
            let motion = dir.join(format!("m{threads}.csv"));
            let out = run(binary()
                .env("RAYON_NUM_THREADS", threads)
                .args([
                    "optimise",
                    "happee1994_arm",
                    "--target",
                    "shoulder=1.0",
                    "--nodes",
                    "0.21:0.33:0.04",
                ])
                .args(["--max-iterations", "4", "--quiet", "-o"])
                .arg(&inputs)
                .arg("--motion")
                .arg(&motion));
            assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
            (std::fs::read(&inputs).unwrap(), std::fs::read(&motion).unwrap())
        })
        .collect();
    assert!(files[0].0 == files[1].0, "the inputs differ between 1 and 2 threads");
    assert!(files[0].1 == files[1].1, "the motions differ between 1 and 2 threads");
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_failed_write_leaves_no_partial_file_and_no_temporary_file() {
    let dir = folder("atomic");
    // the target is a folder: the temporary file is written, the rename fails
    let target = dir.join("solution.csv");
    std::fs::create_dir(&target).unwrap();
    let table = Motion::sinusoid(&["q".into()], &[0.0], &[0.1], 1.0, 0.01, 0.1)
        .unwrap()
        .to_table();
    assert!(table.write(&target).is_err());
    assert_eq!(listing(&dir), ["solution.csv"]);
    assert!(std::fs::read_dir(&target).unwrap().next().is_none());
    // a folder that does not exist: nothing is created
    assert!(table.write(&dir.join("no/such/folder/s.csv")).is_err());
    assert_eq!(listing(&dir), ["solution.csv"]);
    // an existing file is replaced whole, silently
    let file = dir.join("m.csv");
    std::fs::write(&file, "old content that is longer than nothing\n".repeat(100)).unwrap();
    table.write(&file).unwrap();
    assert_eq!(std::fs::read_to_string(&file).unwrap(), table.to_csv());
    assert_eq!(listing(&dir), ["m.csv", "solution.csv"]);
    // through the command line: exit code 3, the folder as it was
    let motion = slow_motion(&dir);
    let out = run(binary()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .arg("-o")
        .arg(&target));
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert_eq!(listing(&dir), ["m.csv", "slow.csv", "solution.csv"]);
}

#[test]
fn time_steps_that_ask_for_more_samples_than_memory_holds_are_bad_input() {
    let dir = folder("huge");
    let inputs = dir.join("u.csv");
    std::fs::write(&inputs, "time,anteflexor,retroflexor\n0,0,0\n0.1,0.5,0\n").unwrap();
    // 1e-300 s steps: once a usize overflow or an allocation abort, now an error
    let out = run(binary()
        .args(["simulate", "happee1994_arm", "--inputs"])
        .arg(&inputs)
        .args(["--dt", "1e-300", "-o"])
        .arg(dir.join("m.csv")));
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("more than 1e8 output samples"),
        "{}",
        text(&out.stderr)
    );
    let out = run(binary()
        .args([
            "optimise",
            "happee1994_arm",
            "--target",
            "shoulder=1",
            "--nodes",
            "0:1:1e-300",
            "-o",
        ])
        .arg(dir.join("x.csv")));
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("at most 1e5 nodes"), "{}", text(&out.stderr));
    // a motion spanning 2e308 s (infinite) resampled: an error, not a wrapped count
    let motion = dir.join("wide.csv");
    std::fs::write(
        &motion,
        "time,shoulder,shoulder.vel,shoulder.acc\n-1e308,0,0,0\n1e308,0,0,0\n",
    )
    .unwrap();
    let out = run(binary()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .args(["--dt", "0.01", "-o"])
        .arg(dir.join("s.csv")));
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
}

#[test]
fn unknown_motion_columns_are_named_in_a_warning_and_the_solve_goes_on() {
    let dir = folder("extra");
    let motion = dir.join("m.csv");
    let slow = Motion::sinusoid(&["shoulder".into()], &[0.2], &[0.2], 0.5, 0.01, 0.3).unwrap();
    let mut table = slow.to_table();
    table.names[4] = "shoulderr.torque_ext".into();
    table.write(&motion).unwrap();
    for command in ["solve", "geometry"] {
        let out = run(binary()
            .args([command, "happee1994_arm"])
            .arg(&motion)
            .arg("-o")
            .arg(dir.join("out.csv")));
        assert_eq!(out.status.code(), Some(0), "{command}: {}", text(&out.stderr));
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains("warning:") && stderr.contains("shoulderr.torque_ext"),
            "{command}: {stderr}"
        );
    }
}

/// One trial of DAS3 (138 elements: its muscles run in parallel by default) gives the same
/// bytes on `--threads 1`, `--threads 2` and the default pool; `--threads 0` is a usage error.
#[test]
fn one_many_muscle_trial_gives_byte_identical_files_on_any_number_of_threads() {
    let dir = folder("threads");
    let files: Vec<Vec<u8>> = [Some("1"), Some("2"), None]
        .iter()
        .map(|threads| {
            let out = dir.join(format!("solution_{}.csv", threads.unwrap_or("default")));
            let mut command = binary();
            command.args([
                "solve",
                "models/das3/das3_shoulder.ron",
                "models/das3/anteflexion.mot",
                "--smooth",
                "spline",
                "--lambda",
                "1e-12",
                "--end",
                "0.15",
                "-o",
            ]);
            command.arg(&out);
            if let Some(n) = threads {
                command.args(["--threads", n]);
            }
            let o = run(&mut command);
            assert!(o.status.success(), "{}", text(&o.stderr));
            std::fs::read(&out).unwrap()
        })
        .collect();
    assert!(files[0].len() > 1000);
    assert!(files[0] == files[1], "--threads 1 and 2 differ");
    assert!(files[0] == files[2], "--threads 1 and the default pool differ");
    let o = run(binary().args(["solve", "happee1994_arm", "x.csv", "-o", "y.csv", "--threads", "0"]));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("--threads"), "{}", text(&o.stderr));
}
