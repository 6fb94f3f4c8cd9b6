//! `solve --muscle-round-trip FILE`: the inputs found driven through the muscles alone along
//! the motion, their forces written and the torque error per DOF printed; not with `--static`.

mod common;

use common::cli::{folder, myoinverse, triphasic_motion};
use myoinverse::io::Table;

#[test]
fn the_muscle_round_trip_writes_forces_near_the_solutions_and_prints_the_torque_bias() {
    let dir = folder("muscle-round-trip");
    let motion = triphasic_motion(&dir);
    let (solution, forward) = (dir.join("solution.csv"), dir.join("muscles.csv"));
    let run = myoinverse()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .arg("-o")
        .arg(&solution)
        .arg("--muscle-round-trip")
        .arg(&forward)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(
        stdout.contains("muscle round trip") && stdout.contains("shoulder: torque error RMS"),
        "{stdout}"
    );
    let (solved, along) = (Table::read(&solution).unwrap(), Table::read(&forward).unwrap());
    assert_eq!(along.names, ["time", "anteflexor.force", "retroflexor.force"]);
    assert_eq!(along.columns[0].len(), solved.columns[0].len());
    for muscle in ["anteflexor", "retroflexor"] {
        let name = format!("{muscle}.force");
        let inverse = &solved.columns[solved.index(&name).unwrap()];
        let forward = &along.columns[along.index(&name).unwrap()];
        let peak = inverse.iter().fold(0.0f64, |a, f| a.max(f.abs()));
        let worst = inverse
            .iter()
            .zip(forward)
            .filter(|(a, _)| a.is_finite())
            .fold(0.0f64, |w, (a, b)| w.max((a - b).abs()));
        // timing within a sample on the fast movement: a few % of the peak, not a different force
        assert!(
            peak > 100.0 && worst < 0.1 * peak,
            "{muscle}: worst {worst} N of {peak} N"
        );
    }
    // the bias printed as a share of the muscle torque: well below 1 % (1e-4 measured)
    let bias = stdout
        .lines()
        .find(|l| l.contains("shoulder: torque error"))
        .and_then(|l| l.split("bias ").nth(1))
        .and_then(|rest| rest.split(['(', '%']).nth(1))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .unwrap_or(f64::NAN);
    assert!(bias < 1.0, "bias {bias} % in {stdout}");
    // not on a static solve: it has no dynamics to drive
    let out = myoinverse()
        .args(["solve", "happee1994_arm"])
        .arg(&motion)
        .args(["--static", "-o"])
        .arg(dir.join("static.csv"))
        .arg("--muscle-round-trip")
        .arg(dir.join("static_muscles.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--muscle-round-trip"));
    std::fs::remove_dir_all(&dir).ok();
}
