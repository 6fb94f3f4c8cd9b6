//! The importer on small hand-written `.osim` texts: frames, joints, coordinates, what is not
//! supported, and where errors point.

use super::*;
use crate::geometry::MusclePath;
use crate::model::spec::{PathSpec, SkeletonSpec};
use crate::skeleton::{KinematicTree, Skeleton};

/// An OpenSim 4 model: ground, an upper arm on a pin joint at `elbow_frame` (translation and
/// orientation of the joint's child frame in the forearm), one muscle over two bodies, and
/// `extra` inserted in the ForceSet.
fn model_40000(child_translation: &str, child_orientation: &str, extra_force: &str, extra_point: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="toy">
    <gravity>0 -9.80665 0</gravity>
    <Ground name="ground" />
    <BodySet name="bodyset">
      <objects>
        <Body name="upper">
          <mass>2</mass>
          <mass_center>0 -0.15 0</mass_center>
          <inertia>0.02 0.003 0.02 0 0 0</inertia>
        </Body>
        <Body name="fore">
          <mass>1.5</mass>
          <mass_center>0.01 -0.12 0.005</mass_center>
          <inertia>0.01 0.002 0.011 0.0005 0 0.0002</inertia>
          <WrapObjectSet>
            <objects>
              <WrapSphere name="knob">
                <xyz_body_rotation>0.1 0.2 0.3</xyz_body_rotation>
                <translation>0 -0.02 0.01</translation>
                <radius>0.01</radius>
              </WrapSphere>
            </objects>
          </WrapObjectSet>
        </Body>
      </objects>
    </BodySet>
    <JointSet>
      <objects>
        <PinJoint name="shoulder">
          <socket_parent_frame>ground_offset</socket_parent_frame>
          <socket_child_frame>upper_offset</socket_child_frame>
          <coordinates>
            <Coordinate name="q1"><default_value>0.3</default_value><range>-1 2</range></Coordinate>
          </coordinates>
          <frames>
            <PhysicalOffsetFrame name="ground_offset">
              <socket_parent>/ground</socket_parent>
              <translation>0 1 0</translation>
              <orientation>0 0 0</orientation>
            </PhysicalOffsetFrame>
            <PhysicalOffsetFrame name="upper_offset">
              <socket_parent>/bodyset/upper</socket_parent>
              <translation>0 0 0</translation>
              <orientation>0 0 0</orientation>
            </PhysicalOffsetFrame>
          </frames>
        </PinJoint>
        <CustomJoint name="elbow">
          <socket_parent_frame>upper_offset</socket_parent_frame>
          <socket_child_frame>fore_offset</socket_child_frame>
          <coordinates>
            <Coordinate name="q2"><default_value>0.5</default_value></Coordinate>
            <Coordinate name="q3"><default_value>0.2</default_value><locked>true</locked></Coordinate>
          </coordinates>
          <frames>
            <PhysicalOffsetFrame name="upper_offset">
              <socket_parent>/bodyset/upper</socket_parent>
              <translation>0.01 -0.3 0.02</translation>
              <orientation>0.2 -0.1 0.05</orientation>
            </PhysicalOffsetFrame>
            <PhysicalOffsetFrame name="fore_offset">
              <socket_parent>/bodyset/fore</socket_parent>
              <translation>{child_translation}</translation>
              <orientation>{child_orientation}</orientation>
            </PhysicalOffsetFrame>
          </frames>
          <SpatialTransform>
            <TransformAxis name="rotation1">
              <coordinates>q2</coordinates>
              <axis>0.1 0 1</axis>
              <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction>
            </TransformAxis>
            <TransformAxis name="rotation2">
              <coordinates>q3</coordinates>
              <axis>1 0 0</axis>
              <LinearFunction name="function"><coefficients>2 0.1</coefficients></LinearFunction>
            </TransformAxis>
            <TransformAxis name="rotation3">
              <axis>0 1 0</axis>
              <Constant name="function"><value>0</value></Constant>
            </TransformAxis>
            <TransformAxis name="translation1">
              <coordinates>q2</coordinates>
              <axis>1 0 0</axis>
              <SimmSpline name="function"><x>-1 0 1 2</x><y>0 0.001 0.003 0.002</y></SimmSpline>
            </TransformAxis>
          </SpatialTransform>
        </CustomJoint>
      </objects>
    </JointSet>
    <ForceSet>
      <objects>
        <Thelen2003Muscle name="flexor">
          <GeometryPath>
            <PathPointSet>
              <objects>
                <PathPoint name="p1"><socket_parent_frame>/bodyset/upper</socket_parent_frame><location>0.02 -0.05 0</location></PathPoint>
                {extra_point}
                <PathPoint name="p2"><socket_parent_frame>/bodyset/fore</socket_parent_frame><location>0.015 -0.04 0.003</location></PathPoint>
              </objects>
            </PathPointSet>
          </GeometryPath>
          <max_isometric_force>500</max_isometric_force>
          <optimal_fiber_length>0.1</optimal_fiber_length>
          <tendon_slack_length>0.15</tendon_slack_length>
        </Thelen2003Muscle>
        {extra_force}
      </objects>
    </ForceSet>
  </Model>
</OpenSimDocument>
"#
    )
}

fn import_text(text: &str, options: &ImportOptions) -> Result<Import> {
    import_str(text, "toy.osim", options)
}

fn geometry(import: &Import) -> (KinematicTree, Vec<Box<dyn MusclePath>>) {
    let SkeletonSpec::Tree(t) = &import.spec.skeleton else {
        panic!("a tree")
    };
    let tree = t.build().unwrap();
    let obstacles: Vec<_> = import.spec.obstacles.iter().map(|o| o.build(&tree).unwrap()).collect();
    let paths = import
        .spec
        .muscles
        .iter()
        .map(|m| {
            let g = m.path.geometric().expect("an .osim path has points");
            g.build(&tree, &obstacles).unwrap()
        })
        .collect();
    (tree, paths)
}

#[test]
fn joints_coordinates_and_defaults_are_read() {
    let import = import_text(&model_40000("0 0 0", "0 0 0", "", ""), &ImportOptions::default()).unwrap();
    assert_eq!(import.version, 40000);
    let (tree, _) = geometry(&import);
    // the locked coordinate q3 is no DOF
    assert_eq!(tree.dof_names(), ["q1", "q2"]);
    assert_eq!(import.default_pose_of(tree.dof_names()), [0.3, 0.5]);
    assert!(
        import.notes.iter().any(|n| n.contains("'q3'") && n.contains("locked")),
        "{:?}",
        import.notes
    );
    let SkeletonSpec::Tree(t) = &import.spec.skeleton else {
        panic!()
    };
    assert_eq!(t.gravity, [0.0, -9.80665, 0.0]);
    let shoulder = t.joints.iter().find(|j| j.name == "shoulder").unwrap();
    assert_eq!(shoulder.xyz, [0.0, 1.0, 0.0]);
    assert_eq!(shoulder.limits, Some((-1.0, 2.0)));
    // OpenSim 4's inertia order Ixx Iyy Izz Ixy Ixz Iyz into (ixx, ixy, ixz, iyy, iyz, izz)
    let fore = t.bodies.iter().find(|b| b.name == "fore").unwrap();
    assert_eq!(fore.inertia, [0.01, 0.0005, 0.0, 0.002, 0.0002, 0.011]);
}

#[test]
fn a_locked_coordinate_holds_its_axis_at_the_default_value() {
    // q3 locked at 0.2 through 2 q3 + 0.1: the elbow's second rotation is a constant 0.5 rad
    let import = import_text(&model_40000("0 0 0", "0 0 0", "", ""), &ImportOptions::default()).unwrap();
    let SkeletonSpec::Tree(t) = &import.spec.skeleton else {
        panic!()
    };
    let elbow = t.joints.iter().find(|j| j.name == "elbow").unwrap();
    let crate::skeleton::JointTypeSpec::Custom {
        rotations,
        translations,
        ..
    } = &elbow.kind
    else {
        panic!()
    };
    assert_eq!(rotations.len(), 2, "the Constant(0) axis is dropped");
    match &rotations[1].function {
        crate::skeleton::FunctionSpec::Constant(v) => assert!((v - 0.5).abs() < 1e-15, "{v}"),
        f => panic!("{f:?}"),
    }
    assert!(rotations[1].coordinate.is_none());
    assert_eq!(translations.len(), 1);
}

#[test]
fn a_child_frame_offset_gives_the_same_geometry_as_moving_the_body() {
    // the same mechanism written twice: a forearm whose joint frame is offset in it, and (by
    // hand) the forearm re-expressed in that frame; paths and wrap objects must agree
    let offset = Isometry3Helper::new([0.01, 0.03, -0.02], [0.3, -0.2, 0.4]);
    let with_offset = import_text(
        &model_40000("0.01 0.03 -0.02", "0.3 -0.2 0.4", "", ""),
        &ImportOptions::default(),
    )
    .unwrap();
    assert!(with_offset
        .notes
        .iter()
        .any(|n| n.contains("re-expressed") && n.contains("fore")));
    let plain = import_text(&model_40000("0 0 0", "0 0 0", "", ""), &ImportOptions::default()).unwrap();
    let (t1, p1) = geometry(&with_offset);
    let (t0, p0) = geometry(&plain);
    let q = [0.4, 0.9];
    let (mut d1, mut d0) = (t1.new_data(), t0.new_data());
    t1.kinematics(&q, &mut d1);
    t0.kinematics(&q, &mut d0);
    // in both models the forearm's frame is the joint's child frame, at the same place
    let fore1 = t1.body_index("fore").unwrap();
    let fore0 = t0.body_index("fore").unwrap();
    let (x1, x0) = (d1.body_poses[fore1], d0.body_poses[fore0]);
    assert!((x1.translation.vector - x0.translation.vector).norm() < 1e-14);
    assert!(x1.rotation.angle_to(&x0.rotation) < 1e-14);
    // the mass centre moved with the body: its world place is the OpenSim one
    let SkeletonSpec::Tree(spec1) = &with_offset.spec.skeleton else {
        panic!()
    };
    let com1 = spec1.bodies.iter().find(|b| b.name == "fore").unwrap().com;
    let com_world = x1.transform_point(&nalgebra::Point3::from(com1));
    let by_hand = x1.transform_point(
        &offset
            .iso
            .inverse_transform_point(&nalgebra::Point3::new(0.01, -0.12, 0.005)),
    );
    assert!((com_world - by_hand).norm() < 1e-15);
    // the muscle's insertion is given in the forearm's OpenSim frame in both files, so the
    // lengths differ exactly as the insertion moved; check the importer put it in the right
    // place: same world insertion as computing it by hand
    let mut a1 = [0.0; 2];
    let l1 = p1[0].evaluate(&q, &d1, &mut a1);
    assert!(l1.is_finite() && l1 > 0.0);
    let ins = nalgebra::Point3::new(0.015, -0.04, 0.003);
    let origin_world =
        d1.body_poses[t1.body_index("upper").unwrap()].transform_point(&nalgebra::Point3::new(0.02, -0.05, 0.0));
    // world insertion: the forearm's OpenSim frame is the joint child frame moved by offset^-1
    let ins_world = x1.transform_point(&offset.iso.inverse_transform_point(&ins));
    assert!((l1 - (ins_world - origin_world).norm()).abs() < 1e-14);
    let _ = p0;
}

/// An isometry from OpenSim's translation and body-fixed angles.
struct Isometry3Helper {
    iso: nalgebra::Isometry3<f64>,
}

impl Isometry3Helper {
    fn new(t: [f64; 3], angles: [f64; 3]) -> Self {
        Self {
            iso: super::frames::pose(t, angles),
        }
    }
}

#[test]
fn unsupported_parts_are_listed_together_with_their_lines() {
    let text = model_40000(
        "0 0 0",
        "0 0 0",
        r#"<CoordinateActuator name="reserve"><coordinate>q1</coordinate></CoordinateActuator>"#,
        r#"<ConditionalPathPoint name="cp"><socket_parent_frame>/bodyset/upper</socket_parent_frame><location>0 0 0</location></ConditionalPathPoint>"#,
    );
    let err = import_text(&text, &ImportOptions::default()).unwrap_err().to_string();
    assert!(err.starts_with("toy.osim:"), "{err}");
    assert!(err.contains("2 parts of this OpenSim model are not supported"), "{err}");
    assert!(err.contains("ConditionalPathPoint 'cp'"), "{err}");
    assert!(err.contains("CoordinateActuator 'reserve'"), "{err}");
    assert!(err.contains("--skip-unsupported"), "{err}");
    // each with its own line
    let line_of = |needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    assert!(
        err.contains(&format!(
            "line {}: ConditionalPathPoint",
            line_of("ConditionalPathPoint")
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!("line {}: CoordinateActuator", line_of("<CoordinateActuator"))),
        "{err}"
    );
    // skipped on request, with a warning each
    let import = import_text(&text, &ImportOptions { skip_unsupported: true }).unwrap();
    assert_eq!(import.warnings.len(), 2, "{:?}", import.warnings);
    assert_eq!(import.spec.muscles.len(), 1);
    let PathSpec::ViaPoints { points } = &import.spec.muscles[0].path else {
        panic!()
    };
    assert_eq!(points.len(), 2, "the conditional point is left out");
}

#[test]
fn errors_point_at_the_element_at_fault() {
    let good = model_40000("0 0 0", "0 0 0", "", "");
    // a bad number
    let bad = good.replace("<radius>0.01</radius>", "<radius>0.0x1</radius>");
    let line = bad.lines().position(|l| l.contains("0.0x1")).unwrap() + 1;
    let err = import_text(&bad, &ImportOptions::default()).unwrap_err().to_string();
    assert!(err.starts_with(&format!("toy.osim:{line}:")), "{err}");
    assert!(err.contains("'0.0x1' is not a number"), "{err}");
    // malformed XML
    let broken = good.replace("</BodySet>", "</BodySett>");
    let err = import_text(&broken, &ImportOptions::default()).unwrap_err().to_string();
    assert!(err.contains("malformed XML"), "{err}");
    let line = broken.lines().position(|l| l.contains("</BodySett>")).unwrap() + 1;
    assert!(err.starts_with(&format!("toy.osim:{line}:")), "{err}");
    // a vector of the wrong length
    let short = good.replace(
        "<mass_center>0 -0.15 0</mass_center>",
        "<mass_center>0 -0.15</mass_center>",
    );
    let err = import_text(&short, &ImportOptions::default()).unwrap_err().to_string();
    assert!(err.contains("expected 3 numbers, found 2"), "{err}");
    // a wrap over an object no body has
    let unknown = good.replace(
        "</PathPointSet>",
        "</PathPointSet><PathWrapSet><objects><PathWrap><wrap_object>nowhere</wrap_object></PathWrap></objects></PathWrapSet>",
    );
    let err = import_text(&unknown, &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("'nowhere', which is no body's wrap object"), "{err}");
    // not OpenSim at all
    let err = import_text("<robot name=\"r\"/>", &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("expected an OpenSim model"), "{err}");
}

#[test]
fn the_ron_form_reads_back_as_the_same_model() {
    let import = import_text(
        &model_40000("0.01 0.03 -0.02", "0.3 -0.2 0.4", "", ""),
        &ImportOptions::default(),
    )
    .unwrap();
    let text = import.to_ron().unwrap();
    assert!(text.starts_with("// Imported by myoinverse"), "{text}");
    assert!(text.contains("//   flexor: Thelen2003Muscle, line"), "{text}");
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
    let back: crate::model::ModelSpec = options.from_str(&text).unwrap();
    let again = ron::to_string(&back).unwrap();
    assert_eq!(again, ron::to_string(&import.spec).unwrap());
}

#[test]
fn an_inactive_wrap_object_is_kept_inactive_and_leaves_the_path_straight() {
    let text = model_40000("0 0 0", "0 0 0", "", "")
        .replace("<translation>0 -0.02 0.01</translation>", "<translation>0 0 0</translation>")
        .replace("<radius>0.01</radius>", "<radius>0.03</radius><active>false</active>")
        .replace(
            "</PathPointSet>",
            "</PathPointSet><PathWrapSet><objects><PathWrap><wrap_object>knob</wrap_object></PathWrap></objects></PathWrapSet>",
        );
    let import = import_text(&text, &ImportOptions::default()).unwrap();
    let knob = import.spec.obstacles.iter().find(|o| o.name == "knob").unwrap();
    assert!(!knob.active);
    let PathSpec::GeometryPath { wraps, .. } = &import.spec.muscles[0].path else {
        panic!("{:?}", import.spec.muscles[0].path)
    };
    assert_eq!(wraps.len(), 1, "the path wrap is kept");
    // the same object active: the path is longer wherever the sphere is in the way
    let active = import_text(&text.replace("<active>false</active>", ""), &ImportOptions::default()).unwrap();
    let ((t0, p0), (t1, p1)) = (geometry(&import), geometry(&active));
    let (mut d0, mut d1) = (t0.new_data(), t1.new_data());
    let mut arms = [0.0; 2];
    let mut longer = 0;
    for k in 0..80 {
        let q = [0.3, -2.5 + 0.0625 * k as f64];
        t0.kinematics(&q, &mut d0);
        t1.kinematics(&q, &mut d1);
        let straight = (d0.body_poses[t0.body_index("fore").unwrap()]
            .transform_point(&nalgebra::Point3::new(0.015, -0.04, 0.003))
            - d0.body_poses[t0.body_index("upper").unwrap()].transform_point(&nalgebra::Point3::new(0.02, -0.05, 0.0)))
        .norm();
        let l0 = p0[0].evaluate(&q, &d0, &mut arms);
        assert!(
            (l0 - straight).abs() < 1e-14,
            "inactive: {l0} against the straight {straight}"
        );
        let l1 = p1[0].evaluate(&q, &d1, &mut arms);
        assert!(l1 >= l0 - 1e-14);
        longer += usize::from(l1 > l0 + 1e-9);
    }
    assert!(longer > 0, "the active sphere never wrapped: the test says nothing");
}
