//! OpenSim's .mot / .sto files: OpenSim's own arm26 files read (degrees converted for angles
//! only), written and read back bit for bit, every malformed case an error at its line, the
//! analysis time range selecting the standard's 61 frames, and the command line reading a .mot
//! and writing a solution as .sto with OpenSim's static optimisation files beside it.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

use myoinverse::inverse::{solve, InverseOptions};
use myoinverse::io::{Storage, Table};
use myoinverse::skeleton::{KinematicTree, Skeleton, TreeSpec};
use myoinverse::{Model, Motion};

const IK: &str = "tests/data/opensim/arm26_InverseKinematics.mot";
const FORCE: &str = "tests/data/opensim/std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_force.sto";
const ACTIVATION: &str = "tests/data/opensim/std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_activation.sto";
const ARM26_DOFS: [&str; 2] = ["r_shoulder_elev", "r_elbow_flex"];

fn arm26_dofs() -> Vec<String> {
    ARM26_DOFS.iter().map(|s| s.to_string()).collect()
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn tables_identical(a: &Table, b: &Table) {
    assert_eq!(a.names, b.names);
    assert_eq!(a.text, b.text);
    for (c, name) in a.names.iter().enumerate() {
        assert!(same_bits(&a.columns[c], &b.columns[c]), "column {name} differs");
    }
}

fn error_of(text: &str) -> String {
    Storage::parse(text, Path::new("m.sto")).unwrap_err().to_string()
}

#[test]
fn opensims_ik_motion_is_read_and_its_angles_converted_to_radians() {
    let storage = Storage::read(Path::new(IK)).unwrap();
    assert_eq!(storage.name, "inverse kinematics");
    assert_eq!(storage.in_degrees, None, "the arm26 motion has no inDegrees line");
    assert!(storage.degrees());
    let raw = &storage.table;
    assert_eq!((raw.rows(), raw.names.len()), (121, 12));
    assert_eq!(raw.header_line, 12);
    let table = storage.motion_table(&arm26_dofs(), &[true, true]).unwrap();
    let elbow = table.column("r_elbow_flex").unwrap();
    assert!((elbow[0] - 0.89932091 * PI / 180.0).abs() < 1e-15, "{}", elbow[0]);
    let peak = elbow.iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak > 1.5 && peak < 1.6, "the elbow flexes to about 90 deg: {peak} rad");
    // a marker position is not a coordinate: left as it is
    assert_eq!(table.column("r_acromion_tx").unwrap()[0], -0.01305452);
    // a DOF marked as a translation is not converted
    let as_translation = storage.motion_table(&arm26_dofs(), &[true, false]).unwrap();
    assert_eq!(as_translation.column("r_elbow_flex").unwrap()[0], 0.89932091);
    let motion = Motion::coordinates_from_table(&table, &arm26_dofs()).unwrap();
    assert_eq!(motion.samples(), 121);
    assert!((motion.time[120] - 1.0).abs() < 1e-12);
}

#[test]
fn opensims_static_optimisation_standards_are_read() {
    for (path, first_bra) in [(FORCE, 0.504314390055), (ACTIVATION, 0.000539098707463544)] {
        let s = Storage::read(Path::new(path)).unwrap();
        assert_eq!(s.name, "Static Optimization");
        assert_eq!((s.version, s.in_degrees), (Some(1), Some(false)));
        assert_eq!(s.description[0], "This file contains static optimization results.");
        let t = &s.table;
        assert_eq!(
            t.names,
            ["time", "TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
        );
        assert_eq!(t.rows(), 61);
        assert!((t.column("time").unwrap()[0] - 0.2499997).abs() < 1e-12);
        assert!((t.column("BRA").unwrap()[0] - first_bra).abs() < 1e-12 * first_bra.max(1.0));
    }
}

#[test]
fn a_storage_is_written_and_read_back_bit_for_bit() {
    let s = Storage::read(Path::new(FORCE)).unwrap();
    let back = Storage::parse(&s.to_text(), Path::new("back.sto")).unwrap();
    assert_eq!(
        (&back.name, back.version, back.in_degrees),
        (&s.name, s.version, s.in_degrees)
    );
    assert_eq!(back.description, s.description);
    tables_identical(&s.table, &back.table);

    // a whole solution: text column, missing values, every digit
    let model = Model::happee1994_arm();
    let dofs = model.dof_names().to_vec();
    let motion = Motion::minimum_jerk(&dofs, &[0.0], &[1.0], 0.1, 0.3, 0.01, 0.5).unwrap();
    let solution = solve(&model, &motion, &InverseOptions::default()).unwrap();
    let table = solution.to_table();
    assert!(
        table.columns.iter().flatten().any(|v| v.is_nan()),
        "the last inputs are missing"
    );
    let storage = Storage::new("myoinverse solution", false, vec!["a comment".into()], table.clone());
    let dir = folder("round-trip");
    let path = dir.join("solution.sto");
    storage.write(&path).unwrap();
    let back = Storage::read(&path).unwrap();
    tables_identical(&table, &back.table);
    assert_eq!(back.table.text_column("status"), table.text_column("status"));
}

#[test]
fn malformed_files_are_errors_at_their_lines() {
    let good = "m\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tq\n0\t1\n0.1\t2\n";
    assert!(Storage::parse(good, Path::new("m.sto")).is_ok());

    let e = error_of("m\nnRows=2\ntime\tq\n0\t1\n");
    assert!(e.starts_with("m.sto:4:") && e.contains("endheader"), "{e}");
    let e = error_of("m\nnRows=2\nnColumns=2\nendheader\ntime\tq\n0\t1\n0.1\n");
    assert!(e.starts_with("m.sto:7:2:") && e.contains("1 cells"), "{e}");
    let e = error_of("m\nnRows=2\nnColumns=2\nendheader\ntime\tq\n0\t1\n0.1\t2\t3\n");
    assert!(e.starts_with("m.sto:7:3:"), "{e}");
    let e = error_of("m\nnRows=2\nnColumns=3\nendheader\ntime\tq\n0\t1\n0.1\t2\n");
    assert!(e.starts_with("m.sto:3:") && e.contains("nColumns=3"), "{e}");
    let e = error_of("m\nnRows=3\nnColumns=2\nendheader\ntime\tq\n0\t1\n0.1\t2\n");
    assert!(
        e.starts_with("m.sto:2:") && e.contains("nRows=3") && e.contains("2 rows"),
        "{e}"
    );
    let e = error_of("m\nnRows=x\nendheader\ntime\tq\n");
    assert!(e.starts_with("m.sto:2:7:"), "{e}");
    let e = error_of("m\ninDegrees=maybe\nendheader\ntime\tq\n");
    assert!(e.starts_with("m.sto:2:") && e.contains("yes` or `no"), "{e}");
    let e = error_of("m\nendheader\ntime\tq\n0\t1\n\n0.1\t2\n");
    assert!(e.starts_with("m.sto:5:") && e.contains("empty line"), "{e}");
    let e = error_of("m\nendheader\ntime\tq\tq\n");
    assert!(e.starts_with("m.sto:3:3:") && e.contains("twice"), "{e}");

    // a non-numeric cell: an error where the motion reads it, at its line and column
    let s = Storage::parse(
        "m\ninDegrees=no\nendheader\n\ntime q\n0 1\n0.1 abc\n",
        Path::new("m.mot"),
    )
    .unwrap();
    let dofs = vec!["q".to_string()];
    let table = s.motion_table(&dofs, &[true]).unwrap();
    let e = Motion::coordinates_from_table(&table, &dofs).unwrap_err().to_string();
    assert!(e.starts_with("m.mot:7:2:") && e.contains("abc"), "{e}");

    // a coordinate the model does not have
    let s = Storage::parse(
        "m\nendheader\ntime\t/jointset/r_elbow/r_elbow_flexion/value\n0\t1\n",
        Path::new("m.sto"),
    )
    .unwrap();
    let e = s.motion_table(&arm26_dofs(), &[true, true]).unwrap_err().to_string();
    assert!(
        e.starts_with("m.sto:3:2:") && e.contains("r_elbow_flexion") && e.contains("r_shoulder_elev, r_elbow_flex"),
        "{e}"
    );
}

#[test]
fn component_paths_and_opensim3_speeds_name_the_dofs() {
    let text = "states\nversion=1\nnRows=2\nnColumns=5\ninDegrees=yes\nendheader\n\
        time\t/jointset/r_shoulder/r_shoulder_elev/value\t/jointset/r_shoulder/r_shoulder_elev/speed\tr_elbow_flex\tr_elbow_flex_u\n\
        0\t90\t180\t0.1\t0.2\n0.1\t45\t-90\t0.3\t0.4\n";
    let s = Storage::parse(text, Path::new("s.sto")).unwrap();
    let t = s.motion_table(&arm26_dofs(), &[true, false]).unwrap();
    assert_eq!(
        t.names,
        [
            "time",
            "r_shoulder_elev",
            "r_shoulder_elev.vel",
            "r_elbow_flex",
            "r_elbow_flex.vel"
        ]
    );
    assert!((t.column("r_shoulder_elev").unwrap()[0] - PI / 2.0).abs() < 1e-15);
    assert!((t.column("r_shoulder_elev.vel").unwrap()[1] + PI / 2.0).abs() < 1e-15);
    assert_eq!(
        t.column("r_elbow_flex.vel").unwrap(),
        [0.2, 0.4],
        "a translation stays in m"
    );
    let both = "m\nendheader\ntime\tr_elbow_flex\t/jointset/r_elbow/r_elbow_flex/value\n0\t1\t1\n";
    let e = Storage::parse(both, Path::new("m.sto"))
        .unwrap()
        .motion_table(&arm26_dofs(), &[true, true])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("m.sto:3:3:") && e.contains("both give"), "{e}");
}

#[test]
fn the_analysis_range_selects_the_standards_61_frames() {
    let storage = Storage::read(Path::new(IK)).unwrap();
    let table = storage.motion_table(&arm26_dofs(), &[true, true]).unwrap();
    let motion = Motion::coordinates_from_table(&table, &arm26_dofs()).unwrap();
    let window = motion.window(Some(0.25), Some(0.75)).unwrap();
    let standard = Storage::read(Path::new(FORCE)).unwrap();
    let times = standard.table.column("time").unwrap();
    assert_eq!(window.samples(), times.len());
    for (t, s) in window.time.iter().zip(times) {
        assert!((t - s).abs() < 1e-6, "{t} vs the standard's {s}");
    }
    assert_eq!(window.q(0), motion.q(30));
    // and the errors
    let e = motion.window(Some(0.5), Some(0.5)).unwrap_err().to_string();
    assert!(e.contains("not before"), "{e}");
    let e = motion.window(Some(0.5), Some(1.2)).unwrap_err().to_string();
    assert!(e.contains("outside the motion"), "{e}");
    let e = motion.window(Some(-0.1), None).unwrap_err().to_string();
    assert!(e.contains("outside the motion"), "{e}");
    let e = motion.window(Some(0.251), Some(0.252)).unwrap_err().to_string();
    assert!(e.contains("0 sample(s)"), "{e}");
}

#[test]
fn a_dof_is_an_angle_when_its_joint_rotates_with_it() {
    let tree: KinematicTree = ron::from_str::<TreeSpec>(
        r#"(
        gravity: (0.0, -9.81, 0.0),
        bodies: [(name: "ground"), (name: "a", mass: 1.0, inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.01)), (name: "b", mass: 1.0, inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.01)), (name: "c", mass: 1.0, inertia: (0.01, 0.0, 0.0, 0.01, 0.0, 0.01))],
        joints: [
            (name: "hinge", parent: "ground", child: "a", kind: Revolute(axis: (0.0, 0.0, 1.0))),
            (name: "slide", parent: "a", child: "b", kind: Prismatic(axis: (1.0, 0.0, 0.0))),
            (name: "knee", parent: "b", child: "c", kind: Custom(
                coordinates: ["flexion", "shift"],
                rotations: [(axis: (0.0, 0.0, 1.0), coordinate: "flexion")],
                translations: [
                    (axis: (1.0, 0.0, 0.0), coordinate: "flexion", function: Linear(slope: 0.01)),
                    (axis: (0.0, 1.0, 0.0), coordinate: "shift"),
                ],
            )),
        ],
    )"#,
    )
    .unwrap()
    .build()
    .unwrap();
    assert_eq!(tree.dof_names(), ["hinge", "slide", "flexion", "shift"]);
    let angles: Vec<bool> = (0..4).map(|k| tree.dof_is_angle(k)).collect();
    assert_eq!(angles, [true, false, true, false]);
    assert!(Model::happee1994_arm().dof_is_angle(0));
}

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-storage-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The bundled arm's minimum-jerk motion as a .mot in degrees with OpenSim 4's component paths.
fn arm_motion_files(dir: &Path) -> (Motion, PathBuf, PathBuf) {
    let model = Model::happee1994_arm();
    let dofs = model.dof_names().to_vec();
    let motion = Motion::minimum_jerk(&dofs, &[0.1], &[1.1], 0.1, 0.3, 0.01, 0.6).unwrap();
    let csv = dir.join("motion.csv");
    motion.to_table().write(&csv).unwrap();
    let d = &dofs[0];
    let mut t = Table::with_names(&[
        "time".to_string(),
        format!("/jointset/elbow/{d}/value"),
        format!("/jointset/elbow/{d}/speed"),
        format!("{d}.acc"),
    ]);
    for j in 0..motion.samples() {
        let deg = 180.0 / PI;
        t.push_row(&[
            motion.time[j],
            motion.q(j)[0] * deg,
            motion.qd(j)[0] * deg,
            motion.qdd(j)[0] * deg,
        ]);
    }
    let mot = dir.join("motion.mot");
    Storage::new("motion", true, Vec::new(), t).write(&mot).unwrap();
    (motion, csv, mot)
}

#[test]
fn solve_reads_a_mot_and_writes_opensims_static_optimisation_files() {
    let dir = folder("cli");
    let (motion, csv, mot) = arm_motion_files(&dir);
    let run = |motion: &Path, out: &Path, extra: &[&str]| {
        let o = binary()
            .args(["solve", "happee1994_arm"])
            .arg(motion)
            .arg("-o")
            .arg(out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&csv, &dir.join("from_csv.csv"), &[]);
    run(&mot, &dir.join("from_mot.sto"), &[]);
    let a = Table::read(&dir.join("from_csv.csv")).unwrap();
    let b = Storage::read(&dir.join("from_mot.sto")).unwrap().table;
    assert_eq!(a.names, b.names);
    let (fa, fb) = (
        a.column("anteflexor.force").unwrap(),
        b.column("anteflexor.force").unwrap(),
    );
    for (x, y) in fa.iter().zip(fb) {
        assert!((x - y).abs() < 1e-6 * (1.0 + x.abs()), "{x} vs {y}");
    }
    // OpenSim's layout beside it
    let force = std::fs::read_to_string(dir.join("from_mot_force.sto")).unwrap();
    let lines: Vec<&str> = force.lines().collect();
    let rows = motion.samples();
    assert_eq!(
        lines[..5],
        [
            "Static Optimization",
            "version=1",
            &format!("nRows={rows}"),
            "nColumns=3",
            "inDegrees=no"
        ]
    );
    assert!(lines[5].starts_with("This file contains muscle forces"));
    assert_eq!(lines[6..8], ["", "endheader"]);
    assert_eq!(lines[8], "time\tanteflexor\tretroflexor");
    let f = Storage::read(&dir.join("from_mot_force.sto")).unwrap().table;
    assert!(same_bits(
        f.column("anteflexor").unwrap(),
        b.column("anteflexor.force").unwrap()
    ));
    let act = Storage::read(&dir.join("from_mot_activation.sto")).unwrap();
    assert!(act.description[0].contains("active_state"), "{:?}", act.description);
    assert!(same_bits(
        act.table.column("retroflexor").unwrap(),
        b.column("retroflexor.active_state").unwrap()
    ));

    // positions only, low-pass filtered, then the range: 0.2 to 0.4 s inclusive is 21 samples
    let mut positions = Storage::read(&mot).unwrap();
    positions.table.names.truncate(2);
    positions.table.columns.truncate(2);
    positions.table.text.truncate(2);
    let only = dir.join("positions.mot");
    positions.write(&only).unwrap();
    let out = dir.join("window.csv");
    run(&only, &out, &["--lowpass", "8", "--start", "0.2", "--end", "0.4"]);
    let w = Table::read(&out).unwrap();
    let t = w.column("time").unwrap();
    assert_eq!(t.len(), 21);
    assert!((t[0] - 0.2).abs() < 1e-9 && (t[20] - 0.4).abs() < 1e-9);
    let o = binary()
        .args(["solve", "happee1994_arm"])
        .arg(&only)
        .args(["--lowpass", "8", "--start", "0.4", "--end", "0.2", "-o"])
        .arg(dir.join("bad.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not before"));
}

#[test]
fn geometry_reads_a_mot_and_smooth_without_a_model_refuses_degrees() {
    let dir = folder("geometry");
    let (_, csv, mot) = arm_motion_files(&dir);
    for (motion, out) in [(&csv, "from_csv.csv"), (&mot, "from_mot.csv")] {
        let o = binary()
            .args(["geometry", "happee1994_arm"])
            .arg(motion)
            .arg("-o")
            .arg(dir.join(out))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let a = Table::read(&dir.join("from_csv.csv")).unwrap();
    let b = Table::read(&dir.join("from_mot.csv")).unwrap();
    assert_eq!(a.names, b.names);
    for (name, (x, y)) in a.names.iter().zip(a.columns.iter().zip(&b.columns)) {
        for (u, v) in x.iter().zip(y) {
            assert!((u - v).abs() <= 1e-9 * (1.0 + u.abs()), "{name}: {u} vs {v}");
        }
    }
    let o = binary()
        .arg("smooth")
        .arg(IK)
        .arg("-o")
        .arg(dir.join("smooth.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--model") && e.contains("no inDegrees line"), "{e}");
    let o = binary()
        .args([
            "smooth",
            "--model",
            "happee1994_arm",
            "--method",
            "lowpass",
            "--cutoff",
            "8",
        ])
        .arg(&mot)
        .arg("-o")
        .arg(dir.join("smooth.csv"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
