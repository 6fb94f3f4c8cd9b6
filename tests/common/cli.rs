//! The command-line program in the tests: the binary, a scratch folder, the arm's triphasic
//! movement simulated by `myoinverse simulate`, and a solve of it with one more option.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built `myoinverse` binary.
pub fn myoinverse() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
}

/// A fresh scratch folder named after the test and the process.
pub fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The bundled arm's triphasic inputs simulated into `dir/motion.csv` (the default DT).
pub fn triphasic_motion(dir: &Path) -> PathBuf {
    let motion = dir.join("motion.csv");
    let simulated = myoinverse()
        .args([
            "simulate",
            "happee1994_arm",
            "--inputs",
            "models/happee1994_arm.triphasic_inputs.csv",
            "-o",
        ])
        .arg(&motion)
        .output()
        .unwrap();
    assert!(
        simulated.status.success(),
        "{}",
        String::from_utf8_lossy(&simulated.stderr)
    );
    motion
}

/// `myoinverse solve happee1994_arm MOTION OPTION VALUE -o OUT`, as it ended.
pub fn solve_arm_with(motion: &Path, option: &str, value: &str, out: &Path) -> Output {
    myoinverse()
        .args(["solve", "happee1994_arm"])
        .arg(motion)
        .args([option, value, "-o"])
        .arg(out)
        .output()
        .unwrap()
}

/// [`solve_arm_with`], which must succeed, writing `dir/VALUE.csv`; returns that path.
pub fn solved_arm_with(motion: &Path, option: &str, value: &str, dir: &Path) -> PathBuf {
    let out = dir.join(format!("{value}.csv"));
    let run = solve_arm_with(motion, option, value, &out);
    assert!(
        run.status.success(),
        "{option} {value}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}
