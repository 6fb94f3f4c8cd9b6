//! A scene: the model at one pose as 3-D primitives (lines, dots, wrap surfaces), independent
//! of any view; [`Scene::project`] turns it into figure coordinates in the painter's order.

use nalgebra::{Isometry3, Point3, Vector3};

use super::anatomy::DrawModel;
use super::projection::Projection;
use super::surface::{outline, wrap_arc};
use crate::geometry::wrap::{WrapObstacle, WrapShape};
use crate::geometry::{PolylineKind, PolylinePoint};
use crate::plot::palette::Rgb;
use crate::skeleton::{KinematicTree, SkeletonData};

/// What a primitive stands for; also the tie-break of the painter's order (earlier first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Layer {
    /// A wrap obstacle's outline.
    Surface,
    /// A body's joint-to-joint segment.
    Bone,
    /// A muscle path.
    Muscle,
    /// A body frame's axis (x red, y green, z blue).
    Axis,
    /// A joint.
    Joint,
    /// Anything an [`Overlay`] adds (contact surfaces, joint-reaction cones, ...).
    Overlay,
}

/// The geometry of a primitive, in world coordinates (m).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A polyline; `width` in pixels at the default size.
    Line {
        /// The points (m, world).
        points: Vec<Point3<f64>>,
        /// Line width (pixels at the default size).
        width: f64,
        /// Dashed (schematic parts).
        dashed: bool,
    },
    /// A filled dot of `radius` pixels (at the default size).
    Dot {
        /// Where (m, world).
        at: Point3<f64>,
        /// Radius (pixels at the default size).
        radius: f64,
    },
    /// A wrap obstacle, drawn as its outline seen from the view.
    Surface {
        /// The obstacle.
        obstacle: WrapObstacle,
        /// Its world frame at this pose.
        frame: Isometry3<f64>,
    },
}

/// One primitive with its colour, layer and label.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// The geometry.
    pub shape: Shape,
    /// The colour.
    pub colour: Rgb,
    /// What it is.
    pub layer: Layer,
    /// The muscle it draws (index into the model's muscles), if any.
    pub muscle: Option<usize>,
    /// A name drawn next to it on request (`--labels`).
    pub label: Option<String>,
}

/// The model at one pose.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The primitives.
    pub items: Vec<Item>,
    /// Notes for the figure (a schematic skeleton, approximations).
    pub notes: Vec<String>,
    /// True for the schematic of a skeleton without bodies.
    pub schematic: bool,
}

/// A hook for further elements drawn with the model: contact surfaces and joint-reaction
/// cones (constraint elements) are to implement this and push [`Item`]s (usually with
/// [`Layer::Overlay`]) from the body poses in `data`. Nothing in this crate implements it yet.
pub trait Overlay {
    /// Adds this overlay's items to `scene` at the pose whose body poses are in `data`.
    fn add(&self, model: &DrawModel, data: &SkeletonData, scene: &mut Scene);
}

/// How a scene is built: which muscles, their colours, the frame axes' length.
pub struct SceneOptions<'a> {
    /// Whether each muscle is drawn (model order).
    pub selected: Vec<bool>,
    /// The colour of each muscle (model order).
    pub colours: Vec<Rgb>,
    /// The length of a body's frame axes (m).
    pub axis_length: f64,
    /// Further elements (see [`Overlay`]).
    pub overlays: Vec<&'a dyn Overlay>,
}

/// The colour of bones.
pub const BONE: Rgb = (70, 70, 70);
/// The colour of wrap surfaces' outlines.
pub const SURFACE: Rgb = (120, 120, 120);
/// The colours of the frame axes x, y, z.
pub const AXES: [Rgb; 3] = [(225, 30, 30), (20, 160, 40), (30, 70, 230)];

impl Scene {
    /// The scene of `model` at coordinates `q` (rad or m, the model's DOF order); an error
    /// when `q` does not have one finite value per DOF.
    pub fn build(model: &DrawModel, q: &[f64], options: &SceneOptions) -> crate::Result<Scene> {
        let n = model.model.dof_names().len();
        if q.len() != n || !q.iter().all(|v| v.is_finite()) {
            return Err(crate::Error::invalid(format!(
                "a pose needs {n} finite coordinates (the model's DOFs: {}), got {q:?}",
                model.model.dof_names().join(", ")
            )));
        }
        let skeleton = &model.model.skeleton;
        let mut data = skeleton.new_data();
        skeleton.kinematics(q, &mut data);
        let mut scene = match &model.tree {
            Some(tree) => {
                let mut scene = Scene::default();
                scene.add_muscles(model, &data, options);
                scene.add_tree(model, tree, &data, options.axis_length);
                scene
            }
            None => super::schematic::schematic(model, q, &data, options),
        };
        for overlay in &options.overlays {
            overlay.add(model, &data, &mut scene);
        }
        Ok(scene)
    }

    /// The muscle paths: the geometry's polyline with the arcs over wrap surfaces sampled.
    fn add_muscles(&mut self, model: &DrawModel, data: &SkeletonData, options: &SceneOptions) {
        let mut polyline: Vec<PolylinePoint> = Vec::new();
        for (m, muscle) in model.model.muscles.iter().enumerate() {
            if !options.selected.get(m).copied().unwrap_or(true) {
                continue;
            }
            muscle.path.polyline(data, &mut polyline);
            let mut points: Vec<Point3<f64>> = Vec::with_capacity(polyline.len() * 4);
            for (i, p) in polyline.iter().enumerate() {
                if let (PolylineKind::WrapExit { wrap }, Some(entry), Some(before)) =
                    (p.kind, polyline.get(i.wrapping_sub(1)), polyline.get(i.wrapping_sub(2)))
                {
                    if let Some(obstacle) = model.wrap_obstacle(m, wrap) {
                        let frame = data.body_poses[obstacle.body] * obstacle.pose;
                        points.extend(wrap_arc(
                            obstacle,
                            &frame,
                            &before.position,
                            &entry.position,
                            &p.position,
                        ));
                    }
                }
                points.push(p.position);
            }
            if points.len() < 2 {
                continue;
            }
            self.items.push(Item {
                shape: Shape::Line {
                    points,
                    width: 4.0,
                    dashed: false,
                },
                colour: options.colours.get(m).copied().unwrap_or(BONE),
                layer: Layer::Muscle,
                muscle: Some(m),
                label: Some(muscle.name.clone()),
            });
        }
    }

    /// Bones (joint to joint; a leaf to twice its centre of mass, or to its farthest muscle
    /// point), frame axes, joints and wrap surfaces.
    fn add_tree(&mut self, model: &DrawModel, tree: &KinematicTree, data: &SkeletonData, axis_length: f64) {
        let poses = &data.body_poses;
        let joint_at = |c: usize| {
            let parent = tree.parent_of(c).unwrap_or(0);
            let origin = tree.joint_of_body(c).map_or(Isometry3::identity(), |j| j.origin);
            poses[parent] * Point3::from(origin.translation.vector)
        };
        for (b, body) in tree.bodies().iter().enumerate() {
            let start = Point3::from(poses[b].translation.vector);
            let children: Vec<usize> = (0..tree.bodies().len())
                .filter(|&c| tree.parent_of(c) == Some(b))
                .collect();
            let mut ends: Vec<Point3<f64>> = children.iter().map(|&c| joint_at(c)).collect();
            if children.is_empty() {
                if body.com.norm() > 1e-3 {
                    ends.push(poses[b] * Point3::from(2.0 * body.com));
                } else if let Some(far) = self.farthest_muscle_point(model, data, b, &start) {
                    ends.push(far);
                }
            }
            for end in ends.into_iter().filter(|e| (e - start).norm() > 1e-6) {
                self.items.push(Item {
                    shape: Shape::Line {
                        points: vec![start, end],
                        width: 9.0,
                        dashed: false,
                    },
                    colour: BONE,
                    layer: Layer::Bone,
                    muscle: None,
                    label: None,
                });
            }
            for (axis, colour) in AXES.iter().enumerate() {
                let tip = start + poses[b].rotation * (Vector3::ith(axis, axis_length));
                self.items.push(Item {
                    shape: Shape::Line {
                        points: vec![start, tip],
                        width: 2.0,
                        dashed: false,
                    },
                    colour: *colour,
                    layer: Layer::Axis,
                    muscle: None,
                    label: None,
                });
            }
        }
        for c in 1..tree.bodies().len() {
            let Some(joint) = tree.joint_of_body(c) else { continue };
            let moving = joint.kind.dof_count() > 0;
            self.items.push(Item {
                shape: Shape::Dot {
                    at: joint_at(c),
                    radius: if moving { 7.0 } else { 4.0 },
                },
                colour: if moving { (20, 20, 20) } else { (150, 150, 150) },
                layer: Layer::Joint,
                muscle: None,
                label: Some(joint.name.clone()),
            });
        }
        for obstacle in &model.obstacles {
            self.items.push(Item {
                shape: Shape::Surface {
                    obstacle: obstacle.clone(),
                    frame: poses[obstacle.body] * obstacle.pose,
                },
                colour: SURFACE,
                layer: Layer::Surface,
                muscle: None,
                label: Some(obstacle.name.clone()),
            });
        }
        let unbounded = |o: &WrapObstacle| matches!(&o.shape, WrapShape::Cylinder(c) if c.length.is_infinite());
        if model.obstacles.iter().any(unbounded) {
            self.notes.push(format!(
                "unbounded cylinders are drawn {} radii long",
                super::surface::UNBOUNDED_CYLINDER_RADII
            ));
        }
        if model
            .obstacles
            .iter()
            .any(|o| matches!(o.shape, WrapShape::Ellipsoid(_)))
        {
            self.notes.push(
                "arcs on ellipsoids: the geometry's plane-section curve (an approximation of the geodesic)".into(),
            );
        }
    }

    /// The muscle point in body `b` farthest from `from` (m), if any.
    fn farthest_muscle_point(
        &self,
        model: &DrawModel,
        data: &SkeletonData,
        b: usize,
        from: &Point3<f64>,
    ) -> Option<Point3<f64>> {
        let mut polyline = Vec::new();
        let mut best: Option<Point3<f64>> = None;
        for muscle in &model.model.muscles {
            muscle.path.polyline(data, &mut polyline);
            for p in polyline
                .iter()
                .filter(|p| p.body == b && p.kind == PolylineKind::Attachment)
            {
                if best.is_none_or(|q| (p.position - from).norm() > (q - from).norm()) {
                    best = Some(p.position);
                }
            }
        }
        best
    }

    /// Every world point of the scene (m), for fitting a view.
    pub fn points(&self) -> Vec<Point3<f64>> {
        let mut out = Vec::new();
        for item in &self.items {
            match &item.shape {
                Shape::Line { points, .. } => out.extend(points.iter().copied()),
                Shape::Dot { at, .. } => out.push(*at),
                Shape::Surface { obstacle, frame } => {
                    for view in super::projection::View::ALL {
                        for curve in outline(obstacle, frame, &view.axes().2) {
                            out.extend(curve);
                        }
                    }
                }
            }
        }
        out
    }

    /// The scene in figure coordinates, farther primitives first (the painter's order: nearer
    /// paths draw over farther ones; equal depths in layer order).
    pub fn project(&self, projection: &Projection) -> Vec<Drawn> {
        let towards = projection.view.axes().2;
        let mut drawn = Vec::with_capacity(self.items.len());
        for (index, item) in self.items.iter().enumerate() {
            let curves: Vec<Curve> = match &item.shape {
                Shape::Line { points, width, dashed } => vec![(points.clone(), *width, *dashed, None)],
                Shape::Dot { at, radius } => vec![(vec![*at], 0.0, false, Some(*radius))],
                Shape::Surface { obstacle, frame } => outline(obstacle, frame, &towards)
                    .into_iter()
                    .map(|c| (c, 1.5, false, None))
                    .collect(),
            };
            let all: Vec<&Point3<f64>> = curves.iter().flat_map(|c| c.0.iter()).collect();
            let depth = all.iter().map(|p| projection.depth(p)).sum::<f64>() / all.len().max(1) as f64;
            for (points, width, dashed, dot) in curves.into_iter().filter(|c| !c.0.is_empty()) {
                drawn.push(Drawn {
                    points: points.iter().map(|p| projection.project(p)).collect(),
                    depth,
                    colour: item.colour,
                    width,
                    dashed,
                    dot,
                    layer: item.layer,
                    muscle: item.muscle,
                    item: index,
                });
            }
        }
        // depths equal to 0.1 mm are ties, broken by layer
        let key = |d: &Drawn| ((d.depth * 1e4).round() as i64, d.layer);
        drawn.sort_by_key(key);
        drawn
    }
}

/// A curve to project: world points (m), line width, dashed, dot radius.
type Curve = (Vec<Point3<f64>>, f64, bool, Option<f64>);

/// A primitive in figure coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// Points (pixels, y downwards).
    pub points: Vec<(f64, f64)>,
    /// Mean depth of the primitive (m towards the viewer).
    pub depth: f64,
    /// Colour.
    pub colour: Rgb,
    /// Line width (pixels at the default size).
    pub width: f64,
    /// Dashed.
    pub dashed: bool,
    /// A dot of this radius (pixels at the default size) at the single point.
    pub dot: Option<f64>,
    /// What it is.
    pub layer: Layer,
    /// The muscle it draws, if any.
    pub muscle: Option<usize>,
    /// The index of its item in the scene.
    pub item: usize,
}
