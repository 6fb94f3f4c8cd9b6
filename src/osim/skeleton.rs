//! Bodies, joints and coordinates of an `.osim` file as a [`TreeSpec`].
//!
//! OpenSim 3 (file version 30000) nests each body's joint inside the body
//! (`<Body><Joint><CustomJoint>` with `parent_body`, `location_in_parent`,
//! `orientation_in_parent`, `location`, `orientation`); OpenSim 4 (40000) lists joints in a
//! `<JointSet>` whose parent and child frames are sockets naming a body or one of the joint's
//! `PhysicalOffsetFrame`s. Both become a joint with its frame in the parent body and, when the
//! child frame is offset, a child body re-expressed in that frame ([`BodyFrames`]).

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Point3};
use roxmltree::Node;

use super::document::{describe, name_of};
use super::frames::{pose, rotate_inertia, xyz_rpy};
use super::Context;
use crate::skeleton::{AxisSpec, BodySpec, FunctionSpec, JointSpec, JointTypeSpec, TreeSpec};
use crate::Result;

/// Per body, the pose of the frame the model uses for it (its joint's child frame) in the
/// body's OpenSim frame; identity for most bodies.
#[derive(Debug, Clone, Default)]
pub(crate) struct BodyFrames {
    frames: HashMap<String, Isometry3<f64>>,
}

impl BodyFrames {
    /// The model-frame pose of a pose given in body `body`'s OpenSim frame.
    pub(crate) fn pose(&self, body: &str, pose: &Isometry3<f64>) -> Isometry3<f64> {
        match self.frames.get(body) {
            Some(x) => x.inverse() * pose,
            None => *pose,
        }
    }

    /// The model-frame position of a point given in body `body`'s OpenSim frame.
    pub(crate) fn point(&self, body: &str, p: [f64; 3]) -> [f64; 3] {
        match self.frames.get(body) {
            Some(x) => {
                let q = x.inverse_transform_point(&Point3::from(p));
                [q.x, q.y, q.z]
            }
            None => p,
        }
    }
}

/// The skeleton read from the file.
pub(crate) struct Skeleton {
    pub(crate) tree: TreeSpec,
    pub(crate) frames: BodyFrames,
    /// Each free coordinate's default value (rad or m), in the file's order.
    pub(crate) defaults: Vec<(String, f64)>,
}

/// A joint as read, before the frames are resolved.
struct RawJoint<'a, 'input> {
    node: Node<'a, 'input>,
    parent: String,
    child: String,
    /// Joint frame in the parent's OpenSim frame.
    parent_frame: Isometry3<f64>,
    /// Joint child frame in the child's OpenSim frame.
    child_frame: Isometry3<f64>,
}

/// Reads bodies and joints.
pub(crate) fn read(cx: &mut Context, model: Node) -> Result<Skeleton> {
    let doc = cx.doc;
    let gravity = doc.fixed_or::<3>(model, "gravity", [0.0, -9.80665, 0.0])?;
    let body_set = doc.require(model, "BodySet")?;
    let mut bodies = Vec::new();
    let mut raw = Vec::new();
    // OpenSim 4's ground is its own element; OpenSim 3's is a body named ground
    if let Some(ground) = doc.child(model, "Ground") {
        bodies.push(body_spec(name_of(ground), 0.0, [0.0; 3], Matrix3::zeros()));
    }
    for body in doc.objects(body_set) {
        if !body.has_tag_name("Body") {
            if body.has_tag_name("groups") {
                continue;
            }
            cx.unsupported(body, "a body class other than Body");
            continue;
        }
        let name = name_of(body).to_string();
        let mass = doc.number_or(body, "mass", 0.0)?;
        let com = doc.fixed_or::<3>(body, "mass_center", [0.0; 3])?;
        let inertia = read_inertia(cx, body)?;
        bodies.push(body_spec(&name, mass, com, inertia));
        // OpenSim 3: the body's own joint
        if let Some(holder) = doc.child(body, "Joint") {
            if let Some(j) = holder.children().find(|c| c.is_element()) {
                raw.push(joint_v3(cx, j, &name)?);
            }
        }
    }
    if let Some(set) = doc.child(model, "JointSet") {
        for j in doc.objects(set) {
            if j.has_tag_name("groups") {
                continue;
            }
            if let Some(r) = joint_v4(cx, j)? {
                raw.push(r);
            }
        }
    }
    // the frames the model uses for the bodies: each child re-expressed in its joint's child frame
    let mut frames = BodyFrames::default();
    let mut moved = Vec::new();
    for r in &raw {
        if !is_identity(&r.child_frame) {
            frames.frames.insert(r.child.clone(), r.child_frame);
            moved.push(r.child.clone());
        }
    }
    if !moved.is_empty() {
        cx.notes.push(format!(
            "re-expressed in their joint's child frame (mass centre, inertia, path points and wrap \
             objects moved with them): {}",
            moved.join(", ")
        ));
    }
    for b in &mut bodies {
        if let Some(x) = frames.frames.get(&b.name) {
            let com = x.inverse_transform_point(&Point3::from(b.com));
            b.com = [com.x, com.y, com.z];
            let [xx, xy, xz, yy, yz, zz] = b.inertia;
            let i = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
            let r = rotate_inertia(&i, &x.rotation);
            b.inertia = [r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 1)], r[(1, 2)], r[(2, 2)]];
        }
    }
    // OpenSim takes any inertia matrix; one that is not physical is kept as given, with a note
    let mut as_given = Vec::new();
    for b in &bodies {
        let [xx, xy, xz, yy, yz, zz] = b.inertia;
        let body = crate::skeleton::Body::new(
            b.name.clone(),
            b.mass,
            nalgebra::Vector3::from(b.com),
            Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        );
        if body.validate().is_err() {
            let mut relaxed = body.clone();
            relaxed.inertia_as_given = true;
            if relaxed.validate().is_ok() {
                cx.notes.push(format!(
                    "body '{}': its inertia's principal moments break the triangle inequality (not a \
                     physical rigid body; perhaps products of inertia of the opposite sign): kept as \
                     given, as OpenSim does, so the dynamics match OpenSim's",
                    b.name
                ));
                as_given.push(b.name.clone());
            }
        }
    }
    let mut joints = Vec::with_capacity(raw.len());
    let mut defaults = Vec::new();
    for r in &raw {
        joints.push(joint_spec(cx, r, &frames, &mut defaults)?);
    }
    Ok(Skeleton {
        tree: TreeSpec {
            gravity,
            bodies,
            joints,
            inertia_as_given: as_given,
        },
        frames,
        defaults,
    })
}

fn body_spec(name: &str, mass: f64, com: [f64; 3], i: Matrix3<f64>) -> BodySpec {
    BodySpec {
        name: name.to_string(),
        mass,
        com,
        inertia: [i[(0, 0)], i[(0, 1)], i[(0, 2)], i[(1, 1)], i[(1, 2)], i[(2, 2)]],
    }
}

/// OpenSim 4's `<inertia>Ixx Iyy Izz Ixy Ixz Iyz</inertia>`, or OpenSim 3's `inertia_xx` ...
fn read_inertia(cx: &Context, body: Node) -> Result<Matrix3<f64>> {
    let doc = cx.doc;
    let [xx, yy, zz, xy, xz, yz] = match doc.child(body, "inertia") {
        Some(n) => doc.fixed_of::<6>(n)?,
        None => {
            let mut v = [0.0; 6];
            for (k, tag) in [
                "inertia_xx",
                "inertia_yy",
                "inertia_zz",
                "inertia_xy",
                "inertia_xz",
                "inertia_yz",
            ]
            .iter()
            .enumerate()
            {
                v[k] = doc.number_or(body, tag, 0.0)?;
            }
            v
        }
    };
    Ok(Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz))
}

fn is_identity(x: &Isometry3<f64>) -> bool {
    x.translation.vector.norm() < 1e-15 && x.rotation.angle() < 1e-15
}

/// An OpenSim 3 joint, owned by its child body.
fn joint_v3<'a, 'input>(cx: &mut Context, j: Node<'a, 'input>, child: &str) -> Result<RawJoint<'a, 'input>> {
    let doc = cx.doc;
    let parent = doc
        .text(j, "parent_body")
        .ok_or_else(|| doc.error(j, format!("joint {}: expected <parent_body>", describe(j))))?
        .to_string();
    let parent_frame = pose(
        doc.fixed_or::<3>(j, "location_in_parent", [0.0; 3])?,
        doc.fixed_or::<3>(j, "orientation_in_parent", [0.0; 3])?,
    );
    let child_frame = pose(
        doc.fixed_or::<3>(j, "location", [0.0; 3])?,
        doc.fixed_or::<3>(j, "orientation", [0.0; 3])?,
    );
    Ok(RawJoint {
        node: j,
        parent,
        child: child.to_string(),
        parent_frame,
        child_frame,
    })
}

/// An OpenSim 4 joint of the JointSet, its sockets resolved to (body, offset).
fn joint_v4<'a, 'input>(cx: &mut Context, j: Node<'a, 'input>) -> Result<Option<RawJoint<'a, 'input>>> {
    let doc = cx.doc;
    let socket = |tag: &str| -> Result<String> {
        doc.text(j, tag)
            .map(str::to_string)
            .ok_or_else(|| doc.error(j, format!("joint {}: expected <{tag}>", describe(j))))
    };
    let (parent, parent_frame) = resolve_frame(cx, j, &socket("socket_parent_frame")?)?;
    let (child, child_frame) = resolve_frame(cx, j, &socket("socket_child_frame")?)?;
    Ok(Some(RawJoint {
        node: j,
        parent,
        child,
        parent_frame,
        child_frame,
    }))
}

/// A frame socket (`thorax_offset`, `/bodyset/thorax`, `/ground`, `../thorax_offset`) as a body
/// and the frame's pose in it.
fn resolve_frame(cx: &Context, joint: Node, path: &str) -> Result<(String, Isometry3<f64>)> {
    let doc = cx.doc;
    let last = path.rsplit('/').next().unwrap_or(path);
    // one of the joint's own offset frames?
    if let Some(frames) = doc.child(joint, "frames") {
        for f in doc.objects(frames) {
            if f.has_tag_name("PhysicalOffsetFrame") && name_of(f) == last {
                let parent = doc
                    .text(f, "socket_parent")
                    .ok_or_else(|| doc.error(f, "PhysicalOffsetFrame: expected <socket_parent>"))?;
                let x = pose(
                    doc.fixed_or::<3>(f, "translation", [0.0; 3])?,
                    doc.fixed_or::<3>(f, "orientation", [0.0; 3])?,
                );
                let body = parent.rsplit('/').next().unwrap_or(parent).to_string();
                return Ok((body, x));
            }
        }
    }
    Ok((last.to_string(), Isometry3::identity()))
}

/// A coordinate of a joint.
struct Coordinate {
    name: String,
    default: f64,
    range: Option<(f64, f64)>,
    locked: bool,
}

fn coordinates(cx: &Context, j: Node) -> Result<Vec<Coordinate>> {
    let doc = cx.doc;
    let set = doc.child(j, "coordinates").or_else(|| doc.child(j, "CoordinateSet"));
    let Some(set) = set else { return Ok(Vec::new()) };
    let mut out = Vec::new();
    for c in doc.objects(set) {
        if !c.has_tag_name("Coordinate") {
            continue;
        }
        let range = doc.child(c, "range").map(|r| doc.fixed_of::<2>(r)).transpose()?;
        out.push(Coordinate {
            name: name_of(c).to_string(),
            default: doc.number_or(c, "default_value", 0.0)?,
            range: range.map(|[a, b]| (a, b)),
            locked: doc.flag_or(c, "locked", false)?,
        });
    }
    Ok(out)
}

/// One axis of a SpatialTransform: (axis, coordinate, function), or none for an identity axis.
fn transform_axis(cx: &mut Context, axis: Node, coords: &[Coordinate]) -> Result<Option<AxisSpec>> {
    let doc = cx.doc;
    let direction = doc.fixed_or::<3>(axis, "axis", [0.0, 0.0, 1.0])?;
    let names: Vec<String> = doc
        .text(axis, "coordinates")
        .unwrap_or("")
        .split_whitespace()
        .map(str::to_string)
        .collect();
    if names.len() > 1 {
        cx.unsupported(
            axis,
            "a transform axis of several coordinates: skipping it holds the axis at zero",
        );
        return Ok(None);
    }
    // the function: 4.0's <LinearFunction name="function">, 3.0's <function><LinearFunction>
    let function_node = axis
        .children()
        .filter(|c| c.is_element())
        .find(|c| !matches!(c.tag_name().name(), "coordinates" | "axis"))
        .map(|c| {
            if c.has_tag_name("function") {
                c.children().find(|g| g.is_element()).unwrap_or(c)
            } else {
                c
            }
        });
    let function = match function_node {
        None => FunctionSpec::Constant(0.0),
        Some(f) => match super::functions::function_spec(cx, f)? {
            Some(spec) => spec,
            None => {
                cx.unsupported(f, "a transform function: skipping it holds the axis at zero");
                FunctionSpec::Constant(0.0)
            }
        },
    };
    let coordinate = names.first().cloned();
    // a locked coordinate: the axis at its value there
    let (coordinate, function) = match coordinate {
        Some(name) => match coords.iter().find(|c| c.name == name) {
            Some(c) if c.locked => (None, FunctionSpec::Constant(function.build()?.value(c.default))),
            Some(_) => (Some(name), function),
            None => {
                return Err(doc.error(
                    axis,
                    format!(
                        "transform axis {}: coordinate '{name}' is not one of the joint's coordinates ({})",
                        describe(axis),
                        coords.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                    ),
                ))
            }
        },
        None => (None, function),
    };
    let function = match (&coordinate, function) {
        // without a coordinate OpenSim evaluates the function at 0
        (None, f) => FunctionSpec::Constant(f.build()?.value(0.0)),
        (Some(_), f) => f,
    };
    if coordinate.is_none() && matches!(function, FunctionSpec::Constant(v) if v == 0.0) {
        return Ok(None);
    }
    Ok(Some(AxisSpec {
        axis: direction,
        coordinate,
        function,
    }))
}

fn joint_spec(
    cx: &mut Context,
    r: &RawJoint,
    frames: &BodyFrames,
    defaults: &mut Vec<(String, f64)>,
) -> Result<JointSpec> {
    let doc = cx.doc;
    let j = r.node;
    let name = name_of(j).to_string();
    if doc.flag_or(j, "reverse", false)? {
        return Err(doc.error(
            j,
            format!("joint '{name}': reversed joints (<reverse>true</reverse>) are not supported"),
        ));
    }
    let coords = coordinates(cx, j)?;
    for c in coords.iter().filter(|c| c.locked) {
        cx.notes.push(format!(
            "coordinate '{}' of joint '{name}' is locked: held at its default value {} (not a DOF)",
            c.name, c.default
        ));
    }
    let free: Vec<&Coordinate> = coords.iter().filter(|c| !c.locked).collect();
    defaults.extend(free.iter().map(|c| (c.name.clone(), c.default)));
    let kind = match j.tag_name().name() {
        "WeldJoint" => JointTypeSpec::Fixed,
        "PinJoint" => match free.first() {
            Some(c) => JointTypeSpec::Custom {
                coordinates: vec![c.name.clone()],
                rotations: vec![AxisSpec {
                    axis: [0.0, 0.0, 1.0],
                    coordinate: Some(c.name.clone()),
                    function: FunctionSpec::Identity,
                }],
                translations: Vec::new(),
            },
            None => JointTypeSpec::Custom {
                coordinates: Vec::new(),
                rotations: coords
                    .first()
                    .filter(|c| c.default != 0.0)
                    .map(|c| AxisSpec {
                        axis: [0.0, 0.0, 1.0],
                        coordinate: None,
                        function: FunctionSpec::Constant(c.default),
                    })
                    .into_iter()
                    .collect(),
                translations: Vec::new(),
            },
        },
        "CustomJoint" => {
            let transform = doc.require(j, "SpatialTransform")?;
            let mut rotations = Vec::new();
            let mut translations = Vec::new();
            for axis in transform.children().filter(|c| c.has_tag_name("TransformAxis")) {
                let which = name_of(axis);
                let spec = transform_axis(cx, axis, &coords)?;
                if let Some(spec) = spec {
                    if which.starts_with("rotation") {
                        rotations.push(spec);
                    } else if which.starts_with("translation") {
                        translations.push(spec);
                    } else {
                        return Err(doc.error(
                            axis,
                            format!("transform axis '{which}': expected rotation1..3 or translation1..3"),
                        ));
                    }
                }
            }
            JointTypeSpec::Custom {
                coordinates: free.iter().map(|c| c.name.clone()).collect(),
                rotations,
                translations,
            }
        }
        _ => {
            cx.unsupported(j, "a joint class: skipping it welds the child to the parent");
            JointTypeSpec::Fixed
        }
    };
    let kind = match kind {
        JointTypeSpec::Custom {
            coordinates,
            rotations,
            translations,
        } if coordinates.is_empty() && rotations.is_empty() && translations.is_empty() => JointTypeSpec::Fixed,
        k => k,
    };
    let (xyz, rpy) = xyz_rpy(&frames.pose(&r.parent, &r.parent_frame));
    let limits = match (&kind, free.as_slice()) {
        (JointTypeSpec::Custom { .. }, [c]) => c.range,
        _ => None,
    };
    Ok(JointSpec {
        name,
        parent: r.parent.clone(),
        child: r.child.clone(),
        xyz,
        rpy,
        kind,
        limits,
    })
}
