//! Drawing scenes on a plotters backend: a grid of panels (one row per view, one column per
//! frame) at one common scale, a title and notes above, the legend (muscle groups, or a
//! colour bar of forces) to the right.

use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::element::{Circle, DashedPathElement, PathElement, Rectangle, Text};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, IntoFont, RGBColor, TextStyle, BLACK, WHITE};

use super::colour::Legend;
use super::legend::{draw_legend, Keys};
use super::projection::{Projection, View};
use super::scene::{Layer, Scene};
use super::tagging::{SharedTags, Tagging};
use crate::plot::font::FAMILY;
use crate::plot::palette::Rgb;

/// The side of a panel at the default size (pixels).
pub const PANEL: f64 = 460.0;
/// The width of the legend at the default size (pixels).
const LEGEND: f64 = 250.0;

/// What surrounds the scenes.
pub(crate) struct Layout {
    /// The title.
    pub title: String,
    /// Notes under the title.
    pub notes: Vec<String>,
    /// The views, one row each.
    pub views: Vec<View>,
    /// A caption per frame (the time or the coordinates).
    pub captions: Vec<String>,
    /// The legend.
    pub legend: Legend,
    /// Names of joints, obstacles and muscles drawn beside them.
    pub labels: bool,
    /// Muscle names, model order.
    pub muscles: Vec<String>,
    /// The side of a panel (pixels).
    pub panel: f64,
}

/// Breaks the notes into lines that fit the figure of `frames` frames (DejaVu Sans averages
/// about 0.56 em per character).
pub(crate) fn wrap_notes(layout: &mut Layout, frames: usize) {
    let s = layout.panel / PANEL;
    let width = layout.panel * grid(layout, frames).0 as f64 + LEGEND * s - 20.0 * s;
    let chars = ((width / (0.56 * 14.0 * s)).floor() as usize).max(20);
    let mut lines = Vec::new();
    for note in &layout.notes {
        let mut line = String::new();
        for word in note.split_whitespace() {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > chars {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        if !line.is_empty() {
            lines.push(line);
        }
    }
    layout.notes = lines;
}

/// The grid (columns, rows) of `frames` frames: one row per view and one column per frame;
/// a single frame shows its views side by side.
fn grid(layout: &Layout, frames: usize) -> (usize, usize) {
    if frames == 1 {
        (layout.views.len(), 1)
    } else {
        (frames, layout.views.len())
    }
}

/// The size in pixels of the figure for `frames` frames.
pub(crate) fn size(layout: &Layout, frames: usize) -> (u32, u32) {
    let s = layout.panel / PANEL;
    let (columns, rows) = grid(layout, frames);
    let width = layout.panel * columns as f64 + LEGEND * s;
    let height = header(layout) + layout.panel * rows as f64;
    (width.ceil() as u32, height.ceil() as u32)
}

/// The height of the title and notes (pixels).
fn header(layout: &Layout) -> f64 {
    let s = layout.panel / PANEL;
    let mut h = 16.0 * s;
    if !layout.title.is_empty() {
        h += 34.0 * s;
    }
    h + 20.0 * s * layout.notes.len() as f64
}

pub(crate) fn rgb((r, g, b): Rgb) -> RGBColor {
    RGBColor(r, g, b)
}

pub(crate) fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size.max(11.0)).into_font()).color(&BLACK)
}

pub(crate) fn at(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// The scale bar's length (m): a round length near a quarter of the panel.
fn bar_length(scale: f64, panel: f64) -> f64 {
    let target = 0.25 * panel / scale;
    let mut best = 0.001;
    for exponent in -3..=2 {
        for m in [1.0, 2.0, 5.0] {
            let l = m * 10f64.powi(exponent);
            if l <= target {
                best = l;
            }
        }
    }
    best
}

/// The point a fraction `f` of the way along the polyline `points` (by length).
fn along(points: &[(f64, f64)], f: f64) -> (f64, f64) {
    let length = |w: &[(f64, f64)]| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
    let total: f64 = points.windows(2).map(length).sum();
    let mut left = f * total;
    for w in points.windows(2) {
        let l = length(w);
        if l > 0.0 && left <= l {
            let t = left / l;
            return (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1));
        }
        left -= l;
    }
    points.last().copied().unwrap_or((0.0, 0.0))
}

/// Draws `scenes` (one per frame) with `layout` on `root`.
pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<Tagging<DB>, Shift>,
    tags: &SharedTags,
    scenes: &[Scene],
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let s = layout.panel / PANEL;
    let (width, _) = root.dim_in_pixel();
    let centre = Pos::new(HPos::Center, VPos::Top);
    let (columns, _) = grid(layout, scenes.len());
    let grid_width = layout.panel * columns as f64;
    let mut y = 10.0 * s;
    if !layout.title.is_empty() {
        let style = font(26.0 * s).pos(centre);
        root.draw(&Text::new(layout.title.clone(), at((0.5 * f64::from(width), y)), style))?;
        y += 34.0 * s;
    }
    for note in &layout.notes {
        let style = font(14.0 * s).color(&RGBColor(90, 90, 90)).pos(centre);
        root.draw(&Text::new(note.clone(), at((0.5 * f64::from(width), y)), style))?;
        y += 20.0 * s;
    }
    let top = header(layout);
    // one scale for every panel, each view centred on its extent over all frames
    let margin = 44.0 * s;
    let mut scale = f64::INFINITY;
    let mut extents = Vec::new();
    for view in &layout.views {
        let points: Vec<_> = scenes.iter().flat_map(|sc| sc.points()).collect();
        scale = scale.min(Projection::fitting_scale(
            *view,
            &points,
            (layout.panel, layout.panel),
            margin,
        ));
        extents.push(points);
    }
    for (v, view) in layout.views.iter().enumerate() {
        for (column, scene) in scenes.iter().enumerate() {
            let (x, y) = if scenes.len() == 1 { (v, 0) } else { (column, v) };
            let origin = (layout.panel * x as f64, top + layout.panel * y as f64);
            let row = v;
            let mut projection = Projection::centred(*view, scale, &extents[row], origin, (layout.panel, layout.panel));
            // leave the caption's line free at the top
            projection.centre_px.1 += 12.0 * s;
            draw_panel(root, tags, scene, &projection, origin, layout, column)?;
        }
    }
    let legend_x = grid_width + 10.0 * s;
    let keys = Keys {
        schematic: scenes.iter().any(|sc| sc.schematic),
        axes: scenes.iter().flat_map(|sc| &sc.items).any(|i| i.layer == Layer::Axis),
        surfaces: scenes
            .iter()
            .flat_map(|sc| &sc.items)
            .any(|i| matches!(i.shape, super::scene::Shape::Surface { .. })),
    };
    draw_legend(
        root,
        &layout.legend,
        keys,
        (legend_x, top + 10.0 * s),
        f64::from(width) - legend_x - 8.0 * s,
        s,
    )
}

/// One panel: frame, caption, the scene in the painter's order, labels, scale bar.
fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<Tagging<DB>, Shift>,
    tags: &SharedTags,
    scene: &Scene,
    projection: &Projection,
    origin: (f64, f64),
    layout: &Layout,
    column: usize,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let s = layout.panel / PANEL;
    let p = layout.panel;
    let inset = 4.0 * s;
    let corner = |dx: f64, dy: f64| at((origin.0 + dx, origin.1 + dy));
    root.draw(&Rectangle::new(
        [corner(inset, inset), corner(p - inset, p - inset)],
        BLACK.mix(0.18).stroke_width(1),
    ))?;
    let style = font(14.0 * s)
        .color(&RGBColor(70, 70, 70))
        .pos(Pos::new(HPos::Left, VPos::Top));
    root.draw(&Text::new(
        projection.view.caption(),
        corner(12.0 * s, 10.0 * s),
        style.clone(),
    ))?;
    if let Some(c) = layout.captions.get(column).filter(|c| !c.is_empty()) {
        root.draw(&Text::new(c.clone(), corner(12.0 * s, 29.0 * s), style))?;
    }
    let mut labels: Vec<(String, (f64, f64), Rgb)> = Vec::new();
    for d in scene.project(projection) {
        let width = (d.width * s).max(1.0).round() as u32;
        let colour = rgb(d.colour);
        if let Some(radius) = d.dot {
            let r = (radius * s).max(2.0).round() as i32;
            let c = at(d.points[0]);
            root.draw(&Circle::new(c, r + (1.5 * s).round() as i32, WHITE.filled()))?;
            root.draw(&Circle::new(c, r, colour.filled()))?;
        } else {
            let points: Vec<(i32, i32)> = d.points.iter().map(|&q| at(q)).collect();
            let tag = d.muscle.and_then(|m| layout.muscles.get(m).cloned());
            let is_muscle = tag.is_some();
            tags.borrow_mut().current = tag;
            if d.dashed {
                let (dash, gap) = ((8.0 * s).round() as i32, (5.0 * s).round() as i32);
                root.draw(&DashedPathElement::new(points, dash, gap, colour.stroke_width(width)))?;
            } else if is_muscle {
                // a darker casing first (not marked), so that crossing and pale paths stand out
                tags.borrow_mut().current = None;
                let casing = rgb(super::colour::darker(d.colour)).mix(0.55);
                let wider = width + (2.0 * s).round().max(1.0) as u32;
                root.draw(&PathElement::new(points.clone(), casing.stroke_width(wider)))?;
                tags.borrow_mut().current = layout.muscles.get(d.muscle.unwrap_or(0)).cloned();
                root.draw(&PathElement::new(points, colour.stroke_width(width)))?;
            } else {
                root.draw(&PathElement::new(
                    points,
                    colour
                        .mix(if d.layer == Layer::Bone { 0.9 } else { 1.0 })
                        .stroke_width(width),
                ))?;
            }
            tags.borrow_mut().current = None;
        }
        if layout.labels {
            if let Some(label) = scene.items[d.item].label.clone() {
                if !labels.iter().any(|l| l.0 == label) {
                    let mid = d.points[d.points.len() / 2];
                    let place = match d.layer {
                        Layer::Surface => d.points.iter().fold(mid, |a, b| if b.1 < a.1 { *b } else { a }),
                        Layer::Muscle => along(&d.points, 0.35),
                        _ => mid,
                    };
                    labels.push((label, place, d.colour));
                }
            }
        }
    }
    // labels to the right of their element (in a schematic, on the side away from the
    // panel's centre), moved down a line while they overlap an earlier one
    let mut taken: Vec<(f64, f64, f64, f64)> = Vec::new();
    let middle = origin.0 + 0.5 * p;
    for (label, (x, y), colour) in labels {
        let dark = rgb(super::colour::darker(colour));
        let style = font(13.0 * s).color(&dark).pos(Pos::new(HPos::Left, VPos::Bottom));
        let (w, h) = root
            .estimate_text_size(&label, &style)
            .map_or((80.0, 14.0), |(w, h)| (f64::from(w), f64::from(h)));
        let x = if scene.schematic && x < middle - 2.0 * s {
            x - 7.0 * s - w
        } else {
            x + 7.0 * s
        };
        let (x, mut y) = (
            x.clamp(origin.0 + 6.0 * s, (origin.0 + p - 6.0 * s - w).max(origin.0)),
            y - 5.0 * s,
        );
        for _ in 0..8 {
            let overlaps = |b: &(f64, f64, f64, f64)| x < b.2 && b.0 < x + w && y - h < b.3 && b.1 < y;
            if !taken.iter().any(overlaps) {
                break;
            }
            y += 1.15 * h;
        }
        taken.push((x, y - h, x + w, y));
        // a white halo, so that a label stays legible over the lines it crosses
        let halo = style.color(&WHITE);
        let d = (1.5 * s).max(1.0);
        for (dx, dy) in [(-d, 0.0), (d, 0.0), (0.0, -d), (0.0, d)] {
            root.draw(&Text::new(label.clone(), at((x + dx, y + dy)), halo.clone()))?;
        }
        root.draw(&Text::new(label, at((x, y)), style))?;
    }
    let length = bar_length(projection.scale, p);
    let (x0, y0) = (origin.0 + 16.0 * s, origin.1 + p - 18.0 * s);
    let x1 = x0 + length * projection.scale;
    let bar = BLACK.mix(0.7).stroke_width((2.0 * s).round().max(1.0) as u32);
    root.draw(&PathElement::new(vec![at((x0, y0)), at((x1, y0))], bar))?;
    for x in [x0, x1] {
        root.draw(&PathElement::new(
            vec![at((x, y0 - 4.0 * s)), at((x, y0 + 4.0 * s))],
            bar,
        ))?;
    }
    let text = if length >= 1.0 {
        format!("{length} m")
    } else if length >= 0.01 {
        format!("{} cm", (length * 100.0).round())
    } else {
        format!("{} mm", (length * 1000.0).round())
    };
    let style = font(13.0 * s)
        .color(&RGBColor(60, 60, 60))
        .pos(Pos::new(HPos::Left, VPos::Center));
    root.draw(&Text::new(text, at((x1 + 8.0 * s, y0)), style))
}
