//! `myoinverse draw` and the palette and ranges of the solution figure: drawn paths are the
//! geometry's own points projected, the SVG marks one path per muscle, bad arguments are
//! explained with a non-zero exit code, 40 muscles get distinct colours, and the force panel's
//! range follows the forces.

use std::path::{Path, PathBuf};
use std::process::Command;

use myoinverse::draw::{scenes, svg, DrawModel, DrawOptions, Frame, Layer, Projection, Shape, View};
use myoinverse::geometry::{PolylineKind, PolylinePoint};
use myoinverse::io::Table;
use myoinverse::plot::palette::{colour_distance, muscle_palette};
use myoinverse::plot::{panel_ranges, PlotOptions};

const PLANAR: &str = "models/planar_arm/planar_arm.ron";

fn planar() -> DrawModel {
    DrawModel::load(PLANAR).expect("the planar arm loads")
}

/// A pose with the elbow flexed far, so that the triceps wrap over the elbow cylinder.
const FLEXED: [f64; 2] = [0.4, 2.3];

fn frame(q: &[f64]) -> Frame {
    Frame {
        q: q.to_vec(),
        time: None,
        forces: None,
    }
}

/// The geometry's polyline of muscle `m` at `q`.
fn polyline(model: &DrawModel, m: usize, q: &[f64]) -> Vec<PolylinePoint> {
    let skeleton = &model.model.skeleton;
    let mut data = skeleton.new_data();
    skeleton.kinematics(q, &mut data);
    let mut out = Vec::new();
    model.model.muscles[m].path.polyline(&data, &mut out);
    out
}

#[test]
fn drawn_paths_are_the_geometrys_points_projected() {
    let model = planar();
    let (scenes, _) = scenes(&model, &[frame(&FLEXED)], &DrawOptions::default()).expect("scenes");
    assert!(
        myoinverse::draw::scenes(&model, &[frame(&[0.1])], &DrawOptions::default()).is_err(),
        "one DOF short"
    );
    let scene = &scenes[0];
    let mut wrapped = 0;
    for view in View::ALL {
        let projection = Projection {
            view,
            scale: 1234.5,
            centre: (0.01, -0.2),
            centre_px: (300.0, 210.0),
        };
        let drawn = scene.project(&projection);
        for m in 0..model.model.muscles.len() {
            let path: Vec<&_> = drawn.iter().filter(|d| d.muscle == Some(m)).collect();
            assert_eq!(path.len(), 1, "one drawn path for muscle {m}");
            let points = &path[0].points;
            let geometry = polyline(&model, m, &FLEXED);
            // every point of the geometry's polyline is a drawn point, in order
            let mut from = 0;
            for p in &geometry {
                let (x, y) = projection.project(&p.position);
                let found = points[from..]
                    .iter()
                    .position(|d| (d.0 - x).abs() < 1e-9 && (d.1 - y).abs() < 1e-9)
                    .unwrap_or_else(|| panic!("muscle {m}, {view} view: ({x}, {y}) is not drawn"));
                from += found + 1;
            }
            assert_eq!(
                points[0],
                projection.project(&geometry[0].position),
                "the origin is drawn first"
            );
            let last = geometry.last().expect("points").position;
            assert_eq!(
                *points.last().expect("points"),
                projection.project(&last),
                "the insertion last"
            );
            if geometry
                .iter()
                .any(|p| matches!(p.kind, PolylineKind::WrapEntry { .. }))
            {
                assert!(
                    points.len() > geometry.len() + 3,
                    "the arc over the wrap surface is sampled"
                );
                wrapped += 1;
            }
        }
    }
    assert!(wrapped >= 3, "the triceps wrap at this pose in every view ({wrapped})");

    // in the world: the sampled arcs lie on the elbow cylinder, and the drawn path is as long
    // as the geometry says (chords of the arc fall short by less than 0.1 mm)
    let skeleton = &model.model.skeleton;
    let mut data = skeleton.new_data();
    skeleton.kinematics(&FLEXED, &mut data);
    let mut arms = vec![0.0; 2];
    for item in scene.items.iter().filter(|i| i.layer == Layer::Muscle) {
        let (Shape::Line { points, .. }, Some(m)) = (&item.shape, item.muscle) else {
            panic!("a muscle is a line")
        };
        let drawn: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let length = model.model.muscles[m].path.evaluate(&FLEXED, &data, &mut arms);
        assert!(
            drawn <= length + 1e-12 && length - drawn < 1e-4,
            "muscle {m}: drawn {drawn} m, geometry {length} m"
        );
    }
    let elbow = &model.obstacles[0];
    let frame = data.body_poses[elbow.body] * elbow.pose;
    let triceps = model.model.muscle_index("triceps_long").expect("triceps_long");
    let geometry = polyline(&model, triceps, &FLEXED);
    let item = scene.items.iter().find(|i| i.muscle == Some(triceps)).expect("drawn");
    let Shape::Line { points, .. } = &item.shape else {
        panic!()
    };
    let entry = geometry
        .iter()
        .position(|p| matches!(p.kind, PolylineKind::WrapEntry { .. }))
        .expect("wraps");
    let start = points
        .iter()
        .position(|p| (p - geometry[entry].position).norm() < 1e-15)
        .expect("entry drawn");
    let end = points
        .iter()
        .position(|p| (p - geometry[entry + 1].position).norm() < 1e-15)
        .expect("exit drawn");
    assert!(end > start + 1);
    for p in &points[start..=end] {
        let local = frame.inverse_transform_point(p);
        assert!(
            (local.xy().coords.norm() - 0.018).abs() < 1e-12,
            "on the cylinder: {local}"
        );
    }
}

#[test]
fn the_svg_marks_one_path_per_muscle() {
    let model = planar();
    let count = |text: &str, name: &str| text.matches(&format!("data-muscle=\"{name}\"")).count();
    for views in [vec![View::Side], vec![View::Front]] {
        let options = DrawOptions {
            views,
            ..DrawOptions::default()
        };
        let text = svg(&model, &[frame(&FLEXED)], &options).expect("an svg");
        assert_eq!(text.matches("class=\"muscle\"").count(), 6);
        for name in model.model.muscle_names() {
            assert_eq!(count(&text, &name), 1, "{name}");
        }
    }
    let options = DrawOptions {
        selected: Some(
            model
                .model
                .muscle_names()
                .iter()
                .map(|n| n.starts_with("triceps"))
                .collect(),
        ),
        labels: true,
        ..DrawOptions::default()
    };
    let text = svg(&model, &[frame(&FLEXED), frame(&[0.0, 0.0])], &options).expect("an svg");
    assert_eq!(text.matches("class=\"muscle\"").count(), 4, "two triceps in two frames");
    assert_eq!(count(&text, "biceps"), 0);

    let arm = DrawModel::load("happee1994_arm").expect("the bundled arm");
    let text = svg(&arm, &[frame(&[0.7])], &DrawOptions::default()).expect("an svg");
    assert_eq!(text.matches("class=\"muscle\"").count(), 2);
    assert!(text.contains("Schematic"), "the schematic says so");
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse-draw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temp folder");
    dir.join(name)
}

/// Runs `myoinverse draw ARGS`; returns (success, stderr).
fn draw(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_myoinverse"))
        .arg("draw")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs");
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_arguments_are_explained_with_a_non_zero_exit_code() {
    let motion = temp("motion.csv");
    std::fs::write(
        &motion,
        "time,shoulder_flexion,elbow_flexion\n0,0,0\n0.5,0.5,1\n1,1,2\n",
    )
    .expect("write");
    let figure = temp("bad.png");
    let figure = figure.to_str().expect("utf-8");
    let motion = motion.to_str().expect("utf-8");

    let (ok, err) = draw(&[PLANAR, "--q", "knee=1", "-o", figure]);
    assert!(
        !ok && err.contains("`knee` is not a DOF") && err.contains("shoulder_flexion, elbow_flexion"),
        "{err}"
    );
    let (ok, err) = draw(&[PLANAR, "--pose", motion, "--time", "1.5", "-o", figure]);
    assert!(
        !ok && err.contains("time 1.5 s is outside the motion") && err.contains("from 0 s to 1 s"),
        "{err}"
    );
    let (ok, err) = draw(&[PLANAR, "--view", "back", "-o", figure]);
    assert!(
        !ok && err.contains("unknown view `back`") && err.contains("front, side, top or all"),
        "{err}"
    );
    let (ok, err) = draw(&[PLANAR, "--muscles", "soleus", "-o", figure]);
    assert!(!ok && err.contains("matches no muscle"), "{err}");
    assert!(!Path::new(figure).exists(), "no figure for bad arguments");

    let good = temp("strip.svg");
    let good = good.to_str().expect("utf-8");
    let (ok, err) = draw(&[
        PLANAR, "--pose", motion, "--frames", "3", "--view", "all", "--labels", "-o", good,
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(good).expect("the figure");
    assert_eq!(
        text.matches("class=\"muscle\"").count(),
        6 * 3 * 3,
        "6 muscles, 3 frames, 3 views"
    );
}

#[test]
fn forty_muscles_get_distinct_colours() {
    let ungrouped: Vec<String> = (0..40).map(|i| format!("x{i}y")).collect();
    let grouped: Vec<String> = (0..40).map(|i| format!("group{}_{}", i / 5, i % 5)).collect();
    for names in [ungrouped, grouped] {
        let palette = muscle_palette(&names);
        let mut closest = f64::INFINITY;
        for i in 0..40 {
            for j in 0..i {
                closest = closest.min(colour_distance(palette.colours[i], palette.colours[j]));
            }
        }
        assert!(closest > 0.03, "{}: closest pair {closest}", names[0]);
    }
}

/// A solution table of the muscles `muscles` over 11 samples: forces up to 200 N, upper bounds
/// of `ub0` N at t = 0 and 210 N afterwards.
fn solution(muscles: &[String], ub0: f64) -> Table {
    let mut names: Vec<String> = ["time", "input_time", "q.torque", "q.residual"]
        .map(String::from)
        .to_vec();
    for m in muscles {
        for s in ["force", "force_lb", "force_ub", "input"] {
            names.push(format!("{m}.{s}"));
        }
    }
    let mut table = Table::with_names(&names);
    for k in 0..11 {
        let t = 0.01 * k as f64;
        let mut row = vec![t, t + 0.015, 1.0, 0.0];
        for m in 0..muscles.len() {
            let force = 20.0 + 18.0 * k as f64 - m as f64;
            row.extend([force, 0.0, if k == 0 { ub0 } else { 210.0 }, 0.1]);
        }
        table.push_row(&row);
    }
    table
}

#[test]
fn the_force_panel_range_follows_the_forces() {
    let two: Vec<String> = ["flexor", "extensor"].map(String::from).to_vec();
    let ranges = panel_ranges(&solution(&two, 2500.0), None, &PlotOptions::default()).expect("ranges");
    let (label, (lo, hi)) = &ranges[1];
    assert_eq!(label, "muscle force (N)");
    assert!(
        *lo == 0.0 && *hi >= 210.0 && *hi < 240.0,
        "Fmax at rest does not set the range: {hi}"
    );
    // bounds near the forces are shown whole
    let ranges = panel_ranges(&solution(&two, 215.0), None, &PlotOptions::default()).expect("ranges");
    assert!(ranges[1].1 .1 >= 215.0);
    // many muscles: groups (sums) by default, elements on request
    let singles: Vec<String> = (0..13).map(|i| format!("x{i}y")).collect();
    let ranges = panel_ranges(&solution(&singles, 300.0), None, &PlotOptions::default()).expect("ranges");
    assert_eq!(ranges[1].0, "muscle force (N)", "13 groups of one stay elements");
    let grouped: Vec<String> = (0..13).map(|i| format!("g{}_{i}", i % 3)).collect();
    let table = solution(&grouped, 300.0);
    let ranges = panel_ranges(&table, None, &PlotOptions::default()).expect("ranges");
    assert_eq!(ranges[1].0, "force of each group (N)");
    assert!(
        ranges[1].1 .1 > 4.0 * 190.0,
        "a group's force is the sum of its members'"
    );
    let ranges = panel_ranges(&table, None, &PlotOptions::default().with_elements(true)).expect("ranges");
    assert_eq!(ranges[1].0, "muscle force (N)");
    assert!(ranges[1].1 .1 < 240.0);
}

/// An overlay as a constraint element would add one: a line from each body's origin up 5 cm.
struct Marker;

impl myoinverse::draw::Overlay for Marker {
    fn add(&self, _model: &DrawModel, data: &myoinverse::skeleton::SkeletonData, scene: &mut myoinverse::draw::Scene) {
        for pose in &data.body_poses {
            let at = nalgebra::Point3::from(pose.translation.vector);
            scene.items.push(myoinverse::draw::Item {
                shape: Shape::Line {
                    points: vec![at, at + nalgebra::Vector3::z() * 0.05],
                    width: 2.0,
                    dashed: false,
                },
                colour: (0, 0, 0),
                layer: Layer::Overlay,
                muscle: None,
                label: None,
            });
        }
    }
}

#[test]
fn overlays_add_their_items_at_the_pose() {
    let model = planar();
    let options = myoinverse::draw::SceneOptions {
        selected: vec![true; 6],
        colours: vec![(0, 0, 0); 6],
        axis_length: 0.03,
        overlays: vec![&Marker],
    };
    let scene = myoinverse::draw::Scene::build(&model, &FLEXED, &options).expect("a scene");
    assert!(myoinverse::draw::Scene::build(&model, &[0.0, f64::NAN], &options).is_err());
    let added: Vec<_> = scene.items.iter().filter(|i| i.layer == Layer::Overlay).collect();
    assert_eq!(added.len(), 3, "one per body");
    let Shape::Line { points, .. } = &added[2].shape else {
        panic!()
    };
    // the forearm's origin is the elbow: 0.3 m down the humerus, turned by the shoulder angle
    let elbow = nalgebra::Point3::new(-0.3 * (-FLEXED[0]).sin(), 0.0, -0.3 * FLEXED[0].cos());
    assert!((points[0] - elbow).norm() < 1e-12, "{}", points[0]);
}

/// A drawing that cannot be written leaves neither a partial figure nor a temporary file, and
/// one that can replaces the old figure whole (the same policy as every result file).
#[test]
fn a_failed_drawing_leaves_nothing_behind() {
    let model = planar();
    let dir = temp("atomic");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let listing = || {
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    for name in ["model.png", "model.svg"] {
        // the target is a folder: the drawing is made, the rename fails
        let target = dir.join(name);
        std::fs::create_dir(&target).unwrap();
        let drawn = myoinverse::draw::draw_model(&model, &[frame(&FLEXED)], &target, &DrawOptions::default());
        assert!(drawn.is_err(), "{name}");
        assert!(std::fs::read_dir(&target).unwrap().next().is_none());
        std::fs::remove_dir(&target).unwrap();
        assert!(listing().is_empty(), "{name}: {:?}", listing());
        // an old file is replaced whole
        std::fs::write(&target, "old").unwrap();
        myoinverse::draw::draw_model(&model, &[frame(&FLEXED)], &target, &DrawOptions::default()).unwrap();
        assert!(std::fs::metadata(&target).unwrap().len() > 1000);
        assert_eq!(listing(), [name]);
        std::fs::remove_file(&target).unwrap();
    }
}
