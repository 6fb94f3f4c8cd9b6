//! A schematic for a skeleton without bodies (the paper's `SingleJoint` arm with constant
//! moment arms): the limb as a segment rotating at the joint angle, the muscles as lines of
//! action at their moment arms.
//!
//! In the sagittal plane (x forward, z up), DOF k's joint sits at x = 0.5 k m. The trunk runs
//! up from the joint, the limb (drawn 0.30 m long) hangs down at q = 0 and turns forward as q
//! grows. A muscle with moment arm r about the DOF runs at distance |r| from the joint, in
//! front for r > 0: along the trunk, then along the limb; on the side that lengthens as q
//! grows it wraps a pulley of radius |r|, on the other it takes the corner. Its length then
//! changes by about -r dq, as the model's does; the drawing is not to scale otherwise.

use std::f64::consts::PI;

use nalgebra::{Point3, Vector3};

use super::anatomy::DrawModel;
use super::scene::{Item, Layer, Scene, SceneOptions, Shape, BONE};
use crate::skeleton::SkeletonData;

/// The drawn length of the limb (m).
pub const LIMB: f64 = 0.30;
/// Where muscles start on the trunk and end on the limb, from the joint (m).
const ATTACH: f64 = 0.20;

/// The schematic scene of `model` (no bodies) at `q`.
pub(crate) fn schematic(model: &DrawModel, q: &[f64], data: &SkeletonData, options: &SceneOptions) -> Scene {
    let mut scene = Scene {
        schematic: true,
        ..Scene::default()
    };
    let dofs = model.model.dof_names();
    let joint = |k: usize| Point3::new(0.5 * k as f64, 0.0, 0.0);
    // limb direction and its forward normal at angle a (rad from hanging down)
    let along = |a: f64| Vector3::new(a.sin(), 0.0, -a.cos());
    let normal = |a: f64| Vector3::new(a.cos(), 0.0, a.sin());
    let line = |points: Vec<Point3<f64>>, width: f64, dashed: bool| Shape::Line { points, width, dashed };
    let mut largest = vec![0.0f64; dofs.len()];
    let mut arms = vec![0.0; dofs.len()];
    for (m, muscle) in model.model.muscles.iter().enumerate() {
        muscle.path.evaluate(q, data, &mut arms);
        let Some(k) = arms.iter().position(|r| *r != 0.0) else {
            continue;
        };
        let r = arms[k];
        largest[k] = largest[k].max(r.abs());
        if !options.selected.get(m).copied().unwrap_or(true) {
            continue;
        }
        let (o, a, side) = (joint(k), q[k], r.signum());
        let at = |angle: f64, radius: f64| o + normal(angle) * (side * radius);
        let mut points = vec![at(0.0, r.abs()) + Vector3::z() * ATTACH];
        let lengthens = side * a < 0.0;
        let corner = (0.5 * a).cos();
        if lengthens || corner < 0.3 {
            let n = ((a.abs() / (4.0 * PI / 180.0)).ceil() as usize).max(1);
            points.extend((0..=n).map(|i| at(a * i as f64 / n as f64, r.abs())));
        } else {
            points.push(at(0.5 * a, r.abs() / corner));
        }
        points.push(at(a, r.abs()) + along(a) * ATTACH);
        scene.items.push(Item {
            shape: line(points, 4.0, false),
            colour: options.colours.get(m).copied().unwrap_or(BONE),
            layer: Layer::Muscle,
            muscle: Some(m),
            label: Some(muscle.name.clone()),
        });
    }
    for (k, name) in dofs.iter().enumerate() {
        let o = joint(k);
        let trunk = vec![o, o + Vector3::z() * (ATTACH + 0.05)];
        let limb = vec![o, o + along(q[k]) * LIMB];
        let rest = vec![o, o + along(0.0) * (0.5 * LIMB)];
        for (points, width, dashed, colour) in [
            (trunk, 9.0, false, (150, 150, 150)),
            (rest, 1.5, true, (150, 150, 150)),
            (limb, 9.0, false, BONE),
        ] {
            scene.items.push(Item {
                shape: line(points, width, dashed),
                colour,
                layer: Layer::Bone,
                muscle: None,
                label: None,
            });
        }
        if largest[k] > 0.0 {
            let n = 90;
            let circle = (0..=n)
                .map(|i| o + normal(2.0 * PI * i as f64 / n as f64) * largest[k])
                .collect();
            scene.items.push(Item {
                shape: line(circle, 1.5, true),
                colour: (150, 150, 150),
                layer: Layer::Surface,
                muscle: None,
                label: None,
            });
        }
        scene.items.push(Item {
            shape: Shape::Dot { at: o, radius: 7.0 },
            colour: (20, 20, 20),
            layer: Layer::Joint,
            muscle: None,
            label: Some(name.clone()),
        });
    }
    scene.notes.push(format!(
        "Schematic: this skeleton has no bodies (constant moment arms). The limb is drawn {LIMB:.2} m long \
         at the joint angle from hanging down (dashed); each muscle is a line of action at its moment arm."
    ));
    scene
}
