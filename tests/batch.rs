//! `myoinverse solve MODEL MOTION... -o DIR`: trials solved in parallel, each file identical to
//! the single solve's whatever the number of threads, a summary row per trial, and one bad
//! trial reported without losing the others.

use std::path::{Path, PathBuf};
use std::process::Command;

use myoinverse::forward::{simulate, Inputs, SimulationOptions};
use myoinverse::io::Table;
use myoinverse::Model;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-batch-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Three trials of the paper's arm: its two bundled input sets, and the first scaled down.
fn trials(dir: &Path) -> Vec<PathBuf> {
    let model = Model::happee1994_arm();
    let mut paths = Vec::new();
    for (name, file, scale) in [
        ("reference", "models/happee1994_arm.reference_inputs.csv", 1.0),
        ("triphasic", "models/happee1994_arm.triphasic_inputs.csv", 1.0),
        ("gentle", "models/happee1994_arm.reference_inputs.csv", 0.6),
    ] {
        let mut table = Table::read(Path::new(file)).unwrap();
        for column in table.columns.iter_mut().skip(1) {
            column.iter_mut().for_each(|u| *u *= scale);
        }
        let inputs = Inputs::from_table(&table, &model.muscle_names()).unwrap();
        let sim = simulate(&model, &inputs, &SimulationOptions::new(1, 0.01, 0.7)).unwrap();
        let path = dir.join(format!("{name}.csv"));
        sim.motion.to_table().write(&path).unwrap();
        paths.push(path);
    }
    paths
}

fn myoinverse(args: &[&Path], threads: &str) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_myoinverse"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn trials_in_parallel_give_the_single_solves_files_on_any_number_of_threads() {
    let dir = folder("parallel");
    let motions = trials(&dir);
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("out{threads}"));
        let mut args: Vec<&Path> = vec![Path::new("solve"), Path::new("happee1994_arm")];
        args.extend(motions.iter().map(PathBuf::as_path));
        args.extend([Path::new("-o"), out.as_path()]);
        let (code, stdout, stderr) = myoinverse(&args, threads);
        assert_eq!(code, 0, "{stdout}{stderr}");
        for name in ["reference", "triphasic", "gentle"] {
            assert!(
                stdout.lines().any(|l| l.starts_with(name) && l.contains("N m")),
                "{name} missing from the summary:\n{stdout}"
            );
        }
        assert!(stdout.contains("wrote 3 of 3 solution(s)"), "{stdout}");
        outputs.push(out);
    }
    for name in ["reference", "triphasic", "gentle"] {
        let file = format!("{name}.solution.csv");
        let one = std::fs::read(outputs[0].join(&file)).unwrap();
        let two = std::fs::read(outputs[1].join(&file)).unwrap();
        assert_eq!(one, two, "{file} differs between 1 and 2 threads");
        // the same bytes as the single solve
        let single = dir.join(format!("{name}.single.csv"));
        let motion = dir.join(format!("{name}.csv"));
        let (code, _, stderr) = myoinverse(
            &[
                Path::new("solve"),
                Path::new("happee1994_arm"),
                &motion,
                Path::new("-o"),
                &single,
            ],
            "2",
        );
        assert_eq!(code, 0, "{stderr}");
        assert_eq!(std::fs::read(&single).unwrap(), one, "{name}: batch and single differ");
    }
}

#[test]
fn a_bad_trial_is_reported_and_the_others_are_written() {
    let dir = folder("bad");
    let mut motions = trials(&dir);
    let bad = dir.join("broken.csv");
    std::fs::write(&bad, "time,shoulder\n0,0\n0.01,x\n").unwrap();
    motions.insert(1, bad);
    let out = dir.join("out");
    let mut args: Vec<&Path> = vec![Path::new("solve"), Path::new("happee1994_arm")];
    args.extend(motions.iter().map(PathBuf::as_path));
    args.extend([Path::new("-o"), out.as_path()]);
    let (code, stdout, stderr) = myoinverse(&args, "2");
    assert_eq!(code, 3, "bad input: {stdout}{stderr}");
    assert!(
        stdout.lines().any(|l| l.starts_with("broken") && l.contains("error")),
        "{stdout}"
    );
    assert!(
        stderr.contains("1 of 4 trial(s) failed") && stderr.contains("broken.csv"),
        "{stderr}"
    );
    for name in ["reference", "triphasic", "gentle"] {
        assert!(out.join(format!("{name}.solution.csv")).is_file(), "{name}");
    }
    assert!(!out.join("broken.solution.csv").exists());
    // two motions of one name would overwrite each other: refused before any solve
    let twin = dir.join("sub");
    std::fs::create_dir_all(&twin).unwrap();
    std::fs::copy(&motions[0], twin.join("reference.csv")).unwrap();
    let (code, _, stderr) = myoinverse(
        &[
            Path::new("solve"),
            Path::new("happee1994_arm"),
            &motions[0],
            &twin.join("reference.csv"),
            Path::new("-o"),
            &dir.join("out2"),
        ],
        "2",
    );
    assert_eq!(code, 3);
    assert!(stderr.contains("same name `reference`"), "{stderr}");
}
