//! What the figure shows: curves, bands and markers per panel, with no drawing in it.

use plotters::style::RGBColor;

use super::style::{self, Stroke};
use crate::io::Table;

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
    /// The marker of samples with another status than `ok` (such as `inaccurate`).
    Flag,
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
    /// Markers of samples with another status than `ok` or `infeasible`, drawn on top.
    pub flags: Vec<(f64, f64)>,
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
    /// The x-axis label (`time (s)` but for [`super::plot_curves`]).
    pub x_label: String,
}

impl Panel {
    /// An empty panel with this y-axis label.
    pub fn new(y_label: &str) -> Self {
        Self {
            y_label: y_label.to_string(),
            ..Self::default()
        }
    }

    /// Adds a curve of `points` (time in s, value).
    pub fn curve(&mut self, colour: RGBColor, stroke: Stroke, points: Vec<(f64, f64)>) {
        self.curves.push(Curve { colour, stroke, points });
    }

    /// Adds a legend entry.
    pub fn entry(&mut self, label: impl Into<String>, colour: RGBColor, key: Key) {
        self.legend.push(Entry {
            label: label.into(),
            colour,
            key,
        });
    }
}

/// The largest band value drawn in full: bounds up to 10 % above the curves' largest value
/// (above that a wide upper bound, such as Fmax at rest, would squash the forces).
fn band_cap(curves_high: f64) -> f64 {
    if curves_high > 0.0 {
        1.1 * curves_high
    } else {
        curves_high
    }
}

/// The extent of the curves and markers of a panel.
fn curve_extent(panel: &Panel) -> Option<(f64, f64)> {
    style::finite_extent(
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(panel.markers.iter().chain(&panel.flags).map(|p| p.1)),
    )
}

/// The y range of a panel: set by its curves and markers; band values count only where they
/// lie within 10 % above the curves' largest value (wider bounds are clipped, and the legend
/// says so).
pub(crate) fn y_range(panel: &Panel) -> (f64, f64) {
    let curves = curve_extent(panel);
    let extent = match curves {
        Some((lo, hi)) => {
            let cap = band_cap(hi);
            let near = panel
                .bands
                .iter()
                .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2]))
                .filter(|v| v.is_finite() && *v <= cap);
            let (band_lo, band_hi) = style::finite_extent(near).unwrap_or((lo, hi));
            Some((lo.min(band_lo), hi.max(band_hi)))
        }
        None => style::finite_extent(
            panel
                .bands
                .iter()
                .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])),
        ),
    };
    style::padded_range(extent)
}

/// Whether some band of `panel` reaches beyond its y range (is drawn clipped).
pub(crate) fn bands_clipped(panel: &Panel) -> bool {
    let (lo, hi) = panel.y_range;
    panel
        .bands
        .iter()
        .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2]))
        .any(|v| v.is_finite() && (v > hi || v < lo))
}

/// The lines under the title: where the data come from, and the flagged samples, counted as
/// (infeasible, other, samples); `other` names the other status.
pub(crate) fn notes(
    solution: &Table,
    reference: Option<&Table>,
    (infeasible, others, samples): (usize, usize, usize),
    other: &str,
) -> Vec<(String, RGBColor)> {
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
        let text = format!(
            "{infeasible} of {samples} samples infeasible: \
             the muscles could not deliver the net torque there"
        );
        notes.push((text, style::INFEASIBLE));
    }
    if others > 0 {
        notes.push((format!("{others} of {samples} samples {other}"), style::FLAGGED));
    }
    notes
}
