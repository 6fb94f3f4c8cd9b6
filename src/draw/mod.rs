//! Drawings of a model at a pose: orthographic views of the skeleton and the muscle paths.
//!
//! [`draw_model`] writes a PNG or SVG with one row per [`View`] and one column per [`Frame`]:
//! each body as its joint-to-joint segments with its frame axes (x red, y green, z blue),
//! joints as dots, wrap obstacles as outlines, and each muscle path as the polyline of
//! [`crate::geometry::MusclePath::polyline`] with the arcs over wrap surfaces sampled on the
//! surface; nearer primitives draw over farther ones. Muscles are coloured by group (the
//! solution figure's palette) or by force. A skeleton without bodies (constant moment arms)
//! is drawn as a schematic, and says so.
//!
//! The parts: [`projection`] (views and the world-to-figure map), [`scene`] (the model at a
//! pose as 3-D primitives; the [`Overlay`] hook for contact surfaces and joint-reaction cones),
//! [`surface`] (arcs and outlines of wrap surfaces), `schematic`, [`colour`], [`pose`]
//! (poses, muscle selection and forces from files) and `render` (plotters). See
//! `docs/models.md`.

mod anatomy;
pub mod colour;
mod legend;
pub mod pose;
pub mod projection;
mod render;
pub mod scene;
mod schematic;
pub mod surface;
mod tagging;

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};

pub use anatomy::DrawModel;
pub use colour::Legend;
pub use projection::{Projection, View};
pub use scene::{Drawn, Item, Layer, Overlay, Scene, SceneOptions, Shape};
pub use schematic::LIMB as SCHEMATIC_LIMB;

use crate::plot::ImageFormat;
use crate::{Error, Result};

/// One pose to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Coordinates (rad or m), the model's DOF order.
    pub q: Vec<f64>,
    /// The time of the pose in a motion (s), for the caption.
    pub time: Option<f64>,
    /// The force of each muscle (N) at this pose, to colour the muscles by; `None` colours
    /// them by group.
    pub forces: Option<Vec<f64>>,
}

/// How a drawing is made.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawOptions {
    /// The views, one row each.
    pub views: Vec<View>,
    /// Which muscles are drawn (model order); `None` for all.
    pub selected: Option<Vec<bool>>,
    /// Names beside joints, obstacles and muscles.
    pub labels: bool,
    /// Forces as a fraction of Fmax instead of N.
    pub relative: bool,
    /// The title; `None` for the model's name.
    pub title: Option<String>,
    /// The side of one panel (pixels, 240 to 4000); text scales with it.
    pub panel: u32,
}

impl Default for DrawOptions {
    /// The side view, all muscles, no labels, forces in N, 460-pixel panels.
    fn default() -> Self {
        Self {
            views: vec![View::Side],
            selected: None,
            labels: false,
            relative: false,
            title: None,
            panel: render::PANEL as u32,
        }
    }
}

/// The scenes of `frames` and the legend, with the frame axes sized to the model; an error
/// when a frame or the options do not fit the model.
pub fn scenes(model: &DrawModel, frames: &[Frame], options: &DrawOptions) -> Result<(Vec<Scene>, Legend)> {
    check(model, frames, options)?;
    let names = model.model.muscle_names();
    let selected = options.selected.clone().unwrap_or_else(|| vec![true; names.len()]);
    let (group_colours, group_legend) = colour::by_group(&names, &selected);
    let forces: Option<Vec<Vec<f64>>> = frames.iter().map(|f| f.forces.clone()).collect();
    let fmax: Vec<f64> = model
        .model
        .muscles
        .iter()
        .map(|m| m.dynamics.max_isometric_force())
        .collect();
    let (per_frame, legend) = match &forces {
        Some(forces) => {
            let (c, l) = colour::by_force(forces, options.relative.then_some(fmax.as_slice()), &selected);
            (c, l)
        }
        None => (vec![group_colours; frames.len()], group_legend),
    };
    let build = |axis_length: f64| -> Result<Vec<Scene>> {
        frames
            .iter()
            .zip(&per_frame)
            .map(|(frame, colours)| {
                let options = SceneOptions {
                    selected: selected.clone(),
                    colours: colours.clone(),
                    axis_length,
                    overlays: Vec::new(),
                };
                Scene::build(model, &frame.q, &options)
            })
            .collect()
    };
    // axes a tenth of the model's size
    let first = build(0.0)?;
    let points: Vec<_> = first.iter().flat_map(|s| s.points()).collect();
    let span = points
        .iter()
        .flat_map(|a| points.iter().map(move |b| (a - b).norm()))
        .fold(0.0f64, f64::max);
    Ok((build((0.1 * span).max(1e-3))?, legend))
}

/// The caption of a frame: its time, or its coordinates.
fn caption(model: &DrawModel, frame: &Frame) -> String {
    match frame.time {
        Some(t) => format!("t = {t:.3} s"),
        None => {
            let dofs = model.model.dof_names().iter().enumerate();
            let q: Vec<String> = dofs
                .map(|(k, d)| format!("{d} = {:.2} {}", frame.q[k], model.dof_unit(k)))
                .collect();
            q.join(", ")
        }
    }
}

/// Checks the frames and options against the model.
fn check(model: &DrawModel, frames: &[Frame], options: &DrawOptions) -> Result<()> {
    let (n, muscles) = (model.model.dof_names().len(), model.model.muscles.len());
    if frames.is_empty() {
        return Err(Error::invalid("nothing to draw: no frame given"));
    }
    if options.views.is_empty() {
        return Err(Error::invalid("nothing to draw: no view given"));
    }
    if !(240..=4000).contains(&options.panel) {
        return Err(Error::invalid(format!(
            "a panel of {} pixels: it must be between 240 and 4000",
            options.panel
        )));
    }
    for f in frames {
        if f.q.len() != n || !f.q.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(format!(
                "a pose needs {n} finite coordinates (the model's DOFs), got {:?}",
                f.q
            )));
        }
        if f.forces.as_ref().is_some_and(|x| x.len() != muscles) {
            return Err(Error::invalid(format!("forces need one value per muscle ({muscles})")));
        }
    }
    if options
        .selected
        .as_ref()
        .is_some_and(|s| s.len() != muscles || !s.iter().any(|&x| x))
    {
        return Err(Error::invalid(
            "the muscle selection must name at least one of the model's muscles",
        ));
    }
    Ok(())
}

/// The scenes and the layout of a drawing, after checking its input.
fn render(model: &DrawModel, frames: &[Frame], options: &DrawOptions) -> Result<(Vec<Scene>, render::Layout)> {
    check(model, frames, options)?;
    crate::plot::font::ensure_registered()?;
    let (scenes, legend) = scenes(model, frames, options)?;
    let mut notes: Vec<String> = Vec::new();
    for note in scenes.iter().flat_map(|s| s.notes.iter()) {
        if !notes.contains(note) {
            notes.push(note.clone());
        }
    }
    let dofs = model.model.dof_names();
    let captions = frames.iter().map(|f| caption(model, f)).collect();
    let title = options.title.clone().unwrap_or_else(|| {
        let n = model.model.muscles.len();
        let plural = if n == 1 { "" } else { "s" };
        let drawn = options
            .selected
            .as_ref()
            .map_or(n, |s| s.iter().filter(|&&x| x).count());
        let muscles = if drawn < n {
            format!("{drawn} of {n} muscle{plural} drawn")
        } else {
            format!("{n} muscle{plural}")
        };
        format!("{}: {} DOF, {muscles}", model.model.name, dofs.len())
    });
    let mut layout = render::Layout {
        title,
        notes,
        views: options.views.clone(),
        captions,
        legend,
        labels: options.labels,
        muscles: model.model.muscle_names(),
        panel: f64::from(options.panel),
    };
    render::wrap_notes(&mut layout, scenes.len());
    Ok((scenes, layout))
}

/// The drawing as SVG text, each muscle path a `<polyline class="muscle" data-muscle="NAME">`.
pub fn svg(model: &DrawModel, frames: &[Frame], options: &DrawOptions) -> Result<String> {
    let (scenes, layout) = render(model, frames, options)?;
    let size = render::size(&layout, scenes.len());
    let tags = Rc::new(RefCell::new(tagging::Tags::default()));
    let mut text = String::new();
    let failed = |e: &dyn std::fmt::Display| Error::invalid(format!("drawing the model: {e}"));
    {
        let backend = tagging::Tagging {
            inner: SVGBackend::with_string(&mut text, size),
            tags: Rc::clone(&tags),
        };
        let root = backend.into_drawing_area();
        render::draw(&root, &tags, &scenes, &layout).map_err(|e| failed(&e))?;
        root.present().map_err(|e| failed(&e))?;
    }
    let paths = std::mem::take(&mut tags.borrow_mut().paths);
    Ok(tagging::mark_paths(&text, &paths))
}

/// Draws `frames` of `model` to `out`, PNG or SVG by its extension.
pub fn draw_model(model: &DrawModel, frames: &[Frame], out: &Path, options: &DrawOptions) -> Result<()> {
    match ImageFormat::from_path(out)? {
        ImageFormat::Svg => {
            let text = svg(model, frames, options)?;
            crate::io::write_atomic(out, text.as_bytes())
        }
        ImageFormat::Png => {
            let (scenes, layout) = render(model, frames, options)?;
            let size = render::size(&layout, scenes.len());
            let failed =
                |e: &dyn std::fmt::Display| Error::invalid(format!("{}: drawing the model: {e}", out.display()));
            // into a temporary file renamed over the output: a failed drawing leaves nothing
            crate::io::write_through_temporary(out, |temp| {
                let tags = Rc::new(RefCell::new(tagging::Tags::default()));
                let backend = tagging::Tagging {
                    inner: BitMapBackend::new(temp, size),
                    tags: Rc::clone(&tags),
                };
                let root = backend.into_drawing_area();
                render::draw(&root, &tags, &scenes, &layout).map_err(|e| failed(&e))?;
                root.present().map_err(|e| failed(&e))
            })
        }
    }
}
