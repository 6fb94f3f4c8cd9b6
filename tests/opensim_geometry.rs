//! OpenSim models imported: geometry against OpenSim 4.6's own numbers.

use std::path::Path;

use myoinverse::geometry::MusclePath;
use myoinverse::model::spec::SkeletonSpec;
use myoinverse::osim::{import_file, Import, ImportOptions};
use myoinverse::skeleton::{KinematicTree, Skeleton};

/// The skeleton and the muscle paths of an import (the geometry alone, without the muscles'
/// dynamics).
struct Geometry {
    tree: KinematicTree,
    names: Vec<String>,
    paths: Vec<Box<dyn MusclePath>>,
}

impl Geometry {
    fn of(import: &Import) -> Self {
        let SkeletonSpec::Tree(t) = &import.spec.skeleton else {
            panic!("a tree")
        };
        let tree = t.build().unwrap();
        let obstacles: Vec<_> = import.spec.obstacles.iter().map(|o| o.build(&tree).unwrap()).collect();
        let mut names = Vec::new();
        let mut paths = Vec::new();
        for m in &import.spec.muscles {
            let g = m.path.geometric().expect("an .osim path has points");
            names.push(m.name.clone());
            paths.push(g.build(&tree, &obstacles).unwrap());
        }
        Self { tree, names, paths }
    }

    fn index(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("muscle {name}"))
    }
}

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim")
        .join(name)
}

#[test]
fn arm26_lengths_and_moment_arms_match_opensim_on_every_frame() {
    let import = import_file(data("arm26.osim"), &ImportOptions::default()).unwrap();
    let g = Geometry::of(&import);
    let text = std::fs::read_to_string(data("arm26_opensim_lengths_moment_arms.csv")).unwrap();
    assert_eq!(g.tree.dof_names(), ["r_shoulder_elev", "r_elbow_flex"]);
    let mut sk = g.tree.new_data();
    let mut worst = vec![(0.0f64, 0.0f64); g.paths.len()];
    let mut arms = vec![0.0; 2];
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let q = [f[1].parse::<f64>().unwrap(), f[2].parse::<f64>().unwrap()];
        let i = g.index(f[3]);
        let want: Vec<f64> = f[4..7].iter().map(|x| x.parse().unwrap()).collect();
        g.tree.kinematics(&q, &mut sk);
        arms.iter_mut().for_each(|a| *a = 0.0);
        let l = g.paths[i].evaluate(&q, &sk, &mut arms);
        worst[i].0 = worst[i].0.max((l - want[0]).abs());
        worst[i].1 = worst[i].1.max((arms[0] - want[1]).abs()).max((arms[1] - want[2]).abs());
    }
    for (m, w) in g.names.iter().zip(&worst) {
        eprintln!("{m:10} length {:.2e} m, moment arm {:.2e} m", w.0, w.1);
    }
    for (m, w) in g.names.iter().zip(&worst) {
        assert!(
            w.0 < 5e-4 && w.1 < 5e-4,
            "{m}: worst length error {:.2e} m, moment arm {:.2e} m",
            w.0,
            w.1
        );
    }
}

/// Rows of a CSV of numbers after its header, by the first column's text.
fn rows(text: &str) -> (Vec<String>, Vec<(String, Vec<f64>)>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[1..].iter().map(|x| x.parse().unwrap()).collect())
        })
        .collect();
    (header, rows)
}

#[test]
fn das3_lengths_and_moment_arms_match_opensim_at_the_default_pose() {
    let path = data("das3_mechanics.osim");
    let import = import_file(&path, &ImportOptions::default()).unwrap();
    let g = Geometry::of(&import);
    assert_eq!(g.paths.len(), 138);
    assert_eq!(g.tree.dof_names().len(), 11);
    let q = import.default_pose_of(g.tree.dof_names());
    let mut sk = g.tree.new_data();
    g.tree.kinematics(&q, &mut sk);
    let lengths_text = std::fs::read_to_string(data("das3_default_pose_lengths.csv")).unwrap();
    let mut lines = lengths_text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap()
        .trim_start_matches("# ")
        .split(',')
        .map(str::to_string)
        .collect();
    let lengths: Vec<f64> = lines.map(|l| l.trim().parse().unwrap()).collect();
    assert_eq!(names.len(), lengths.len());
    let (header, arms_rows) = rows(&std::fs::read_to_string(data("das3_default_pose_moment_arms.csv")).unwrap());
    let mut arms = vec![0.0; 11];
    let (mut worst_l, mut worst_r) = ((0.0f64, String::new()), (0.0f64, String::new()));
    for (name, want) in names.iter().zip(&lengths) {
        let i = g.index(name);
        arms.iter_mut().for_each(|a| *a = 0.0);
        let l = g.paths[i].evaluate(&q, &sk, &mut arms);
        let e = (l - want).abs();
        if e > 5e-4 {
            eprintln!("  {name}: length {l:.6} m, OpenSim {want:.6} m");
        }
        if e > worst_l.0 {
            worst_l = (e, name.clone());
        }
        let (_, r) = arms_rows.iter().find(|(n, _)| n == name).unwrap();
        for (k, dof) in header[1..12].iter().enumerate() {
            let d = g.tree.dof_names().iter().position(|x| x == dof).unwrap();
            let e = (arms[d] - r[k]).abs();
            if e > 5e-4 {
                eprintln!(
                    "  {name} about {dof}: moment arm {:.6} m, OpenSim {:.6} m",
                    arms[d], r[k]
                );
            }
            if e > worst_r.0 {
                worst_r = (e, format!("{name} about {dof}"));
            }
        }
    }
    eprintln!(
        "worst length {:.2e} m ({}), worst moment arm {:.2e} m ({})",
        worst_l.0, worst_l.1, worst_r.0, worst_r.1
    );
    assert!(worst_l.0 < 5e-4 && worst_r.0 < 5e-4);
}

/// The arm26 motion as OpenSim's tools preprocess it: read, degrees to rad, padded, low-pass
/// filtered at 6 Hz, fitted by quintic GCV splines for velocities and accelerations.
fn arm26_motion(dofs: &[String], angular: &[bool]) -> myoinverse::Motion {
    let storage = myoinverse::io::Storage::read(&data("arm26_InverseKinematics.mot")).unwrap();
    let table = storage.motion_table(dofs, angular).unwrap();
    let positions = myoinverse::Motion::coordinates_from_table(&table, dofs).unwrap();
    let spec = myoinverse::smoothing::SmoothingSpec {
        method: "lowpass".into(),
        cutoff: Some(6.0),
        ..Default::default()
    };
    let smoother = spec.build().unwrap();
    myoinverse::smoothing::smooth_motion(smoother.as_ref(), &positions)
        .unwrap()
        .0
}

#[test]
fn arm26_inverse_dynamics_matches_opensims_standard() {
    let import = import_file(data("arm26.osim"), &ImportOptions::default()).unwrap();
    let g = Geometry::of(&import);
    let dofs = g.tree.dof_names().to_vec();
    let angular: Vec<bool> = (0..dofs.len()).map(|k| g.tree.dof_is_angle(k)).collect();
    assert_eq!(angular, [true, true]);
    let motion = arm26_motion(&dofs, &angular);
    let standard = myoinverse::io::Storage::read(&data("std_arm26_InverseDynamics.sto")).unwrap();
    let t_std = standard.table.require_time().unwrap().to_vec();
    assert_eq!(t_std.len(), motion.samples());
    let mut sk = g.tree.new_data();
    let mut tau = vec![0.0; 2];
    for (k, dof) in dofs.iter().enumerate() {
        let want = standard.table.column(&format!("{dof}_moment")).unwrap();
        let mut sum = 0.0;
        for j in 0..motion.samples() {
            assert!((motion.time[j] - t_std[j]).abs() < 1e-6);
            g.tree.inverse_dynamics(
                motion.q(j),
                motion.qd(j),
                motion.qdd(j),
                motion.tau_ext(j),
                &mut sk,
                &mut tau,
            );
            sum += (tau[k] - want[j]).powi(2);
        }
        let rms = (sum / motion.samples() as f64).sqrt();
        eprintln!("{dof}: RMS difference from OpenSim's standard {rms:.2e} N m");
        assert!(rms < 1e-2, "{dof}: RMS {rms} N m");
    }
}

#[test]
fn das3_lengths_and_moment_arms_match_opensim_at_poses_along_both_rhythms() {
    let path = data("das3_mechanics.osim");
    let import = import_file(&path, &ImportOptions::default()).unwrap();
    let g = Geometry::of(&import);
    let dofs = g.tree.dof_names().to_vec();
    let text = std::fs::read_to_string(data("das3_poses_lengths_moment_arms.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let coords: Vec<usize> = header[1..12]
        .iter()
        .map(|c| dofs.iter().position(|d| d == c).unwrap())
        .collect();
    let mut sk = g.tree.new_data();
    let mut arms = vec![0.0; 11];
    let mut q = vec![0.0; 11];
    let (mut worst_l, mut worst_r) = ((0.0f64, String::new()), (0.0f64, String::new()));
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        for (k, &d) in coords.iter().enumerate() {
            q[d] = f[1 + k].parse().unwrap();
        }
        let name = f[12];
        let want_l: f64 = f[13].parse().unwrap();
        g.tree.kinematics(&q, &mut sk);
        arms.iter_mut().for_each(|a| *a = 0.0);
        let l = g.paths[g.index(name)].evaluate(&q, &sk, &mut arms);
        if (l - want_l).abs() > worst_l.0 {
            worst_l = ((l - want_l).abs(), format!("{name} at pose {}", f[0]));
        }
        for (k, &d) in coords.iter().enumerate() {
            let want: f64 = f[14 + k].parse().unwrap();
            if (arms[d] - want).abs() > worst_r.0 {
                worst_r = (
                    (arms[d] - want).abs(),
                    format!("{name} about {} at pose {}", dofs[d], f[0]),
                );
            }
        }
        rows += 1;
    }
    assert_eq!(rows, 4 * 138);
    eprintln!(
        "worst length {:.2e} m ({}), worst moment arm {:.2e} m ({})",
        worst_l.0, worst_l.1, worst_r.0, worst_r.1
    );
    assert!(worst_l.0 < 5e-4 && worst_r.0 < 5e-4);
}
