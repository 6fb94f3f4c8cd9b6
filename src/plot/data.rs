//! What the figure shows, read from the tables: curves, bands and markers per panel, with no
//! drawing in it (so that it can be checked without rendering).

use plotters::style::RGBColor;

use super::style::{self, Stroke};
use crate::io::table::Table;
use crate::{Error, Location, Result};

/// One curve: (time, value) points; a non-finite value breaks the line.
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    /// Its colour.
    pub colour: RGBColor,
    /// How it is drawn.
    pub stroke: Stroke,
    /// (time in s, value) points.
    pub points: Vec<(f64, f64)>,
}

/// A shaded band between a lower and an upper curve (a muscle's [F_lb, F_ub]).
#[derive(Debug, Clone)]
pub(crate) struct Band {
    /// Its colour (drawn pale).
    pub colour: RGBColor,
    /// (time in s, lower, upper) points; a non-finite value breaks the band.
    pub points: Vec<(f64, f64, f64)>,
}

/// The symbol of a legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Key {
    /// A line drawn like the curves.
    Line(Stroke),
    /// A pale box like the bands.
    Band,
    /// The marker of infeasible samples.
    Marker,
}

/// One line of a legend.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    /// The text.
    pub label: String,
    /// The colour of the symbol.
    pub colour: RGBColor,
    /// The symbol.
    pub key: Key,
}

/// One panel of the figure, over the shared time axis.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel {
    /// The y-axis label with units.
    pub y_label: String,
    /// Curves, drawn in order.
    pub curves: Vec<Curve>,
    /// Bands, drawn below the curves.
    pub bands: Vec<Band>,
    /// Markers (infeasible samples), drawn on top.
    pub markers: Vec<(f64, f64)>,
    /// Time spans shaded behind everything (infeasible samples).
    pub spans: Vec<(f64, f64)>,
    /// The legend.
    pub legend: Vec<Entry>,
    /// The y range.
    pub y_range: (f64, f64),
}

/// The whole figure: a title, notes under it, the time range and the panels.
#[derive(Debug, Clone)]
pub(crate) struct Figure {
    /// The title.
    pub title: String,
    /// Lines under the title, each with its colour.
    pub notes: Vec<(String, RGBColor)>,
    /// The shared time range (s).
    pub time: (f64, f64),
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// The prefixes of the columns whose names end in `suffix`, in file order.
pub(crate) fn prefixes(table: &Table, suffix: &str) -> Vec<String> {
    table
        .names
        .iter()
        .filter_map(|n| n.strip_suffix(suffix))
        .filter(|p| !p.is_empty())
        .map(str::to_string)
        .collect()
}

/// Pairs `time` with `values`, keeping only points inside `range` (s).
fn pair(time: &[f64], values: &[f64], range: (f64, f64)) -> Vec<(f64, f64)> {
    let tolerance = 1e-9 * (range.1 - range.0).abs();
    time.iter()
        .zip(values)
        .filter(|(t, _)| **t >= range.0 - tolerance && **t <= range.1 + tolerance)
        .map(|(&t, &v)| (t, v))
        .collect()
}

/// The error for a solution without any column ending in `suffix`.
fn no_columns(table: &Table, suffix: &str, what: &str) -> Error {
    Error::Data {
        location: Location::new(&table.source, 1, 0),
        message: format!(
            "no column `<{what}>{suffix}`: this does not look like a myoinverse solution (the header has: {})",
            table.names.join(", ")
        ),
    }
}

/// Whether a status cell marks an infeasible sample, and which DOFs it names.
fn infeasible<'a>(status: &'a str) -> Option<Vec<&'a str>> {
    let status = status.trim();
    if status.is_empty() || status == "ok" {
        return None;
    }
    let inside = status.split_once('(').map_or("", |(_, rest)| rest.trim_end_matches(')'));
    Some(inside.split([',', ';', ' ']).filter(|s| !s.is_empty()).collect())
}

/// Reads the figure from a solution and, optionally, a reference (motion or inputs).
pub(crate) fn describe(solution: &Table, reference: Option<&Table>, title: &str) -> Result<Figure> {
    let time = solution.require_time()?;
    let dofs = prefixes(solution, ".torque");
    if dofs.is_empty() {
        return Err(no_columns(solution, ".torque", "dof"));
    }
    let muscles = prefixes(solution, ".force");
    if muscles.is_empty() {
        return Err(no_columns(solution, ".force", "muscle"));
    }
    let input_time = solution.require("input_time", "(s): the times of the neural inputs (1.5 DT after `time`)")?;
    let range = style::time_range(style::finite_extent(time.iter().chain(input_time).copied()));
    let reference_time = match reference {
        Some(r) => Some(r.require_time()?),
        None => None,
    };
    let mut panels = Vec::new();

    // 1. joint angle: from the reference motion, else from the solution
    let mut angle = Panel { y_label: "joint angle (rad)".into(), ..Panel::default() };
    for (d, dof) in dofs.iter().enumerate() {
        let from_reference = reference.zip(reference_time).and_then(|(r, t)| r.column(dof).map(|v| (t, v)));
        if let Some((t, v)) = from_reference.or_else(|| solution.column(dof).map(|v| (time, v))) {
            let colour = style::dof_colour(d);
            angle.curves.push(Curve { colour, stroke: Stroke::Solid, points: pair(t, v, range) });
            angle.legend.push(Entry { label: dof.clone(), colour, key: Key::Line(Stroke::Solid) });
        }
    }
    if !angle.curves.is_empty() {
        panels.push(angle);
    }

    // 2. net torque and the muscles' torque, with the infeasible samples
    let mut torque = Panel { y_label: "joint torque (N m)".into(), ..Panel::default() };
    let status = solution.text_column("status");
    let bad: Vec<(usize, Vec<&str>)> = status
        .map(|s| s.iter().enumerate().filter_map(|(k, s)| infeasible(s).map(|d| (k, d))).collect())
        .unwrap_or_default();
    for (d, dof) in dofs.iter().enumerate() {
        let net = solution.require(&format!("{dof}.torque"), "(N m): the net torque of a DOF")?;
        let residual = solution.require(
            &format!("{dof}.residual"),
            &format!("(N m): the torque of DOF `{dof}` the muscles could not deliver"),
        )?;
        let muscles_torque: Vec<f64> = net.iter().zip(residual).map(|(t, r)| t - r).collect();
        let colour = style::dof_colour(d);
        torque.curves.push(Curve { colour, stroke: Stroke::Wide, points: pair(time, net, range) });
        torque.curves.push(Curve { colour, stroke: Stroke::Solid, points: pair(time, &muscles_torque, range) });
        let suffix = if dofs.len() > 1 { format!(" ({dof})") } else { String::new() };
        torque.legend.push(Entry { label: format!("net torque{suffix}"), colour, key: Key::Line(Stroke::Wide) });
        torque.legend.push(Entry { label: format!("muscles' torque{suffix}"), colour, key: Key::Line(Stroke::Solid) });
        for (k, named) in &bad {
            let marks_this = named.is_empty() || named.contains(&dof.as_str()) || !named.iter().any(|n| dofs.contains(&n.to_string()));
            if let (true, Some(&t), Some(&v)) = (marks_this, time.get(*k), net.get(*k)) {
                if v.is_finite() {
                    torque.markers.push((t, v));
                }
            }
        }
    }
    for (k, _) in &bad {
        let before = if *k > 0 { time[k - 1] } else { time[*k] };
        let after = time.get(k + 1).copied().unwrap_or(time[*k]);
        torque.spans.push((0.5 * (before + time[*k]), 0.5 * (time[*k] + after)));
    }
    if !bad.is_empty() {
        let label = format!("infeasible ({} of {})", bad.len(), time.len());
        torque.legend.push(Entry { label, colour: style::INFEASIBLE, key: Key::Marker });
    }
    panels.push(torque);

    // 3. forces with their bounds and the reference forces; 4. neural inputs
    let mut forces = Panel { y_label: "muscle force (N)".into(), ..Panel::default() };
    let mut inputs = Panel { y_label: "neural input (–)".into(), ..Panel::default() };
    let (mut reference_forces, mut reference_inputs) = (false, false);
    for (m, muscle) in muscles.iter().enumerate() {
        let colour = style::muscle_colour(m);
        let force = solution.require(&format!("{muscle}.force"), "(N)")?;
        let lower = solution.require(&format!("{muscle}.force_lb"), &format!("(N): the lower force bound of `{muscle}`"))?;
        let upper = solution.require(&format!("{muscle}.force_ub"), &format!("(N): the upper force bound of `{muscle}`"))?;
        let input = solution.require(&format!("{muscle}.input"), &format!("(-): the neural input of `{muscle}`"))?;
        let band = time.iter().zip(lower).zip(upper).map(|((&t, &l), &u)| (t, l, u)).collect();
        forces.bands.push(Band { colour, points: band });
        forces.curves.push(Curve { colour, stroke: Stroke::Solid, points: pair(time, force, range) });
        inputs.curves.push(Curve { colour, stroke: Stroke::Solid, points: pair(input_time, input, range) });
        if let (Some(r), Some(t)) = (reference, reference_time) {
            if let Some(v) = r.column(&format!("{muscle}.force")) {
                forces.curves.push(Curve { colour, stroke: Stroke::Dashed, points: pair(t, v, range) });
                reference_forces = true;
            }
            if let Some(v) = r.column(muscle).or_else(|| r.column(&format!("{muscle}.input"))) {
                inputs.curves.push(Curve { colour, stroke: Stroke::Dashed, points: pair(t, v, range) });
                reference_inputs = true;
            }
        }
        let entry = Entry { label: muscle.clone(), colour, key: Key::Line(Stroke::Solid) };
        forces.legend.push(entry.clone());
        inputs.legend.push(entry);
    }
    let reference_key = Entry { label: "reference".into(), colour: style::KEY_GREY, key: Key::Line(Stroke::Dashed) };
    if reference_forces {
        forces.legend.push(reference_key.clone());
    }
    forces.legend.push(Entry { label: "[F_lb, F_ub]".into(), colour: style::KEY_GREY, key: Key::Band });
    if reference_inputs {
        inputs.legend.push(reference_key);
    }
    panels.push(forces);
    panels.push(inputs);

    for panel in &mut panels {
        panel.y_range = y_range(panel);
    }
    Ok(Figure { title: title.to_string(), notes: notes(solution, reference, bad.len(), time.len()), time: range, panels })
}

/// The y range of a panel: all curves and markers, and the bands up to 1.5 times the curves'
/// largest value (so that a wide upper bound does not flatten the forces).
fn y_range(panel: &Panel) -> (f64, f64) {
    let curves = style::finite_extent(
        panel.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).chain(panel.markers.iter().map(|p| p.1)),
    );
    let bands = style::finite_extent(panel.bands.iter().flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])));
    let extent = match (curves, bands) {
        (Some((lo, hi)), Some((band_lo, band_hi))) => {
            let cap = if hi > 0.0 { 1.5 * hi } else { hi };
            Some((lo.min(band_lo), hi.max(band_hi.min(cap))))
        }
        (one, None) | (None, one) => one,
    };
    style::padded_range(extent)
}

/// The lines under the title: where the data come from, and the infeasible samples in red.
fn notes(solution: &Table, reference: Option<&Table>, infeasible: usize, samples: usize) -> Vec<(String, RGBColor)> {
    let mut notes = Vec::new();
    let mut sources = String::new();
    if !solution.source.as_os_str().is_empty() {
        sources = format!("solution: {}", solution.source.display());
    }
    if let Some(r) = reference.filter(|r| !r.source.as_os_str().is_empty()) {
        let sep = if sources.is_empty() { "" } else { "   ·   " };
        sources = format!("{sources}{sep}reference (dashed): {}", r.source.display());
    }
    if !sources.is_empty() {
        notes.push((sources, style::KEY_GREY));
    }
    if infeasible > 0 {
        let text = format!("{infeasible} of {samples} samples infeasible: the muscles could not deliver the net torque there");
        notes.push((text, style::INFEASIBLE));
    }
    notes
}
