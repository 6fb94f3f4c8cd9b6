//! Figures: the paper's Fig. 4 as a stacked SVG or PNG.
//!
//! [`plot_solution`] draws, over one time axis (s): the joint angle (rad) of each degree of
//! freedom, the net torque with the torque the muscles deliver (N m) and the infeasible samples,
//! the force of each muscle (N) inside its dynamic bounds [F_lb, F_ub], and the neural inputs
//! (dimensionless, at `input_time`), each with the reference data dashed when given. A muscle
//! has the same colour in every panel. Text uses an embedded DejaVu Sans, so that rendering
//! needs no system font library. See `docs/plots.md`.

mod data;
mod figure;
pub(crate) mod font;
mod legend;
pub mod palette;
mod read;
pub(crate) mod style;

use std::path::Path;

use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};

use crate::io::Table;
use crate::{Error, Result};

/// How a figure is drawn: its size in pixels and its title.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotOptions {
    /// Width of the image (pixels; SVG user units).
    pub width: u32,
    /// Height of the image (pixels; SVG user units).
    pub height: u32,
    /// The title at the top; empty for none.
    pub title: String,
    /// One curve per muscle (`Some(true)`), one per muscle group, summed (`Some(false)`), or
    /// groups when there are more than [`GROUP_ABOVE`] muscles (`None`).
    pub elements: Option<bool>,
}

/// With more muscles than this, the figure draws muscle groups unless asked for elements.
pub const GROUP_ABOVE: usize = 12;

impl Default for PlotOptions {
    /// 1200 x 1400 pixels, titled "Muscle forces and neural inputs from movement".
    fn default() -> Self {
        Self {
            width: 1200,
            height: 1400,
            title: "Muscle forces and neural inputs from movement".into(),
            elements: None,
        }
    }
}

impl PlotOptions {
    /// These options with another size (pixels).
    pub fn with_size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// These options with another title (empty for none).
    pub fn with_title(mut self, title: impl Into<String>) -> Self {
        self.title = title.into();
        self
    }

    /// These options drawing every muscle (`true`) or muscle groups (`false`).
    pub fn with_elements(mut self, elements: bool) -> Self {
        self.elements = Some(elements);
        self
    }

    /// Checks the size: at least 400 x 400 pixels (smaller leaves no room for the panels), at
    /// most 16384 x 16384.
    fn check(&self) -> Result<()> {
        let fits = |v: u32| (400..=16384).contains(&v);
        if fits(self.width) && fits(self.height) {
            Ok(())
        } else {
            Err(Error::invalid(format!(
                "a figure of {} x {} pixels: width and height must be between 400 and 16384",
                self.width, self.height
            )))
        }
    }
}

/// The image formats [`plot_solution`] writes, chosen by the output file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Scalable vector graphics (`.svg`); text stays text.
    Svg,
    /// Portable network graphics (`.png`).
    Png,
}

impl ImageFormat {
    /// The format of `path` from its extension (`.svg` or `.png`, any case).
    pub fn from_path(path: &Path) -> Result<Self> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("svg") => Ok(Self::Svg),
            Some("png") => Ok(Self::Png),
            _ => Err(Error::invalid(format!(
                "{}: the figure's file name must end in .svg or .png",
                path.display()
            ))),
        }
    }
}

/// The y-axis label and range of each panel of the figure of `solution` (for checks: the
/// force panel's range follows the forces, not wide bounds).
pub fn panel_ranges(
    solution: &Table,
    reference: Option<&Table>,
    options: &PlotOptions,
) -> Result<Vec<(String, (f64, f64))>> {
    let figure = read::describe(solution, reference, options)?;
    Ok(figure.panels.iter().map(|p| (p.y_label.clone(), p.y_range)).collect())
}

/// Draws the Fig. 4-style figure of a `solution` (with the `reference` motion or inputs dashed
/// when given) to `out`, as SVG or PNG by its extension.
///
/// The solution needs `time`, `input_time`, and per DOF `<dof>.torque` and `<dof>.residual`,
/// per muscle `<muscle>.force`, `.force_lb`, `.force_ub` and `.input`; a missing one is an
/// [`Error::Data`] naming it. With more than [`GROUP_ABOVE`] muscles the force and input
/// panels show muscle groups (forces and bounds summed, inputs averaged) unless
/// `options.elements` asks for every muscle. A `status` column marks the samples whose text is not `ok`. The
/// reference may hold `<dof>` (angle, rad), `<muscle>.force` (N) and `<muscle>` or
/// `<muscle>.input` (neural input); what it lacks is not drawn.
pub fn plot_solution(solution: &Table, reference: Option<&Table>, out: &Path, options: &PlotOptions) -> Result<()> {
    let format = ImageFormat::from_path(out)?;
    options.check()?;
    font::ensure_registered()?;
    let figure = read::describe(solution, reference, options)?;
    render(&figure, format, out, options)
}

/// One panel of [`plot_series`]: a y-axis label (with its unit) and named curves, each with one
/// value per time (NaN breaks the line).
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesPanel {
    /// The y-axis label, with the unit, e.g. `force (N)`.
    pub y_label: String,
    /// (legend label, values), one value per time.
    pub series: Vec<(String, Vec<f64>)>,
}

/// A stacked figure of named time series over one time axis (s): one panel per entry of
/// `panels`, lines in the DOF colours, a legend to the right of each panel, the format by
/// the extension of `out` (`.svg` or `.png`); after six curves the colours repeat dashed. For figures of quantities that are not in a
/// solution table (sums over muscle groups, constraint forces, cone angles). Errors: a series
/// of another length than `time`, no panels, a bad size or extension, a file that cannot be
/// written.
pub fn plot_series(time: &[f64], panels: &[SeriesPanel], out: &Path, options: &PlotOptions) -> Result<()> {
    plot_curves("time (s)", time, panels, out, options)
}

/// [`plot_series`] over another x axis than time: `x` (one value per point of each series,
/// increasing) labelled `x_label` with its unit, e.g. `log10 muscles` for a log-log figure of
/// log10 values.
pub fn plot_curves(
    x_label: &str,
    time: &[f64],
    panels: &[SeriesPanel],
    out: &Path,
    options: &PlotOptions,
) -> Result<()> {
    let format = ImageFormat::from_path(out)?;
    options.check()?;
    font::ensure_registered()?;
    if panels.is_empty() || time.is_empty() {
        return Err(Error::invalid("a series figure needs at least one panel and one time"));
    }
    let mut figure_panels = Vec::with_capacity(panels.len());
    for p in panels {
        let mut panel = data::Panel::new(&p.y_label);
        for (k, (label, values)) in p.series.iter().enumerate() {
            if values.len() != time.len() {
                return Err(Error::invalid(format!(
                    "series `{label}`: {} values for {} times",
                    values.len(),
                    time.len()
                )));
            }
            // six colours, solid, then the same six dashed
            let colour = style::dof_colour(k);
            let stroke = if (k / 6) % 2 == 0 {
                style::Stroke::Solid
            } else {
                style::Stroke::Dashed
            };
            let points = time.iter().zip(values).map(|(&t, &v)| (t, v)).collect();
            panel.curve(colour, stroke, points);
            panel.entry(label.clone(), colour, data::Key::Line(stroke));
        }
        panel.y_range = data::y_range(&panel);
        figure_panels.push(panel);
    }
    let (lo, hi) = style::finite_extent(time.iter().copied()).unwrap_or((0.0, 1.0));
    let figure = data::Figure {
        title: options.title.clone(),
        notes: Vec::new(),
        time: (lo, if hi > lo { hi } else { lo + 1.0 }),
        panels: figure_panels,
        x_label: x_label.to_string(),
    };
    render(&figure, format, out, options)
}

fn render(figure: &data::Figure, format: ImageFormat, out: &Path, options: &PlotOptions) -> Result<()> {
    let size = (options.width, options.height);
    let scale = (f64::from(options.width) / 1200.0)
        .min(f64::from(options.height) / 1400.0)
        .clamp(0.5, 8.0);
    let drawing = |e: &dyn std::fmt::Display| Error::invalid(format!("{}: drawing the figure: {e}", out.display()));
    match format {
        ImageFormat::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                figure::draw(&root, figure, scale).map_err(|e| drawing(&e))?;
                root.present().map_err(|e| drawing(&e))?;
            }
            crate::io::write_atomic(out, text.as_bytes())
        }
        ImageFormat::Png => {
            // drawn into a temporary .png beside the output (the encoder goes by the extension),
            // then renamed over it: a failed drawing leaves no partial figure
            crate::io::write_through_temporary(out, |temp| {
                let root = BitMapBackend::new(temp, size).into_drawing_area();
                figure::draw(&root, figure, scale).map_err(|e| drawing(&e))?;
                root.present().map_err(|e| drawing(&e))
            })
        }
    }
}
