//! Drawing a [`Figure`] on any plotters backend: the title, then the panels stacked over the
//! shared time axis, each with its legend to the right.

use plotters::chart::ChartBuilder;
use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::element::{Circle, Cross, PathElement, Polygon, Rectangle, Text, TriangleMarker};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::series::{DashedLineSeries, LineSeries};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, IntoFont, TextStyle, BLACK, WHITE};

use super::data::{Figure, Panel};
use super::font::FAMILY;
use super::legend;
use super::style::{self, Stroke};

/// At most this many ticks on the time axis.
const TIME_TICKS: usize = 12;
/// At most this many ticks on a y axis.
const VALUE_TICKS: usize = 6;

/// The runs of finite points of `points`: a non-finite coordinate breaks the line.
fn runs<T: Copy>(points: &[T], finite: impl Fn(&T) -> bool) -> Vec<Vec<T>> {
    let mut out: Vec<Vec<T>> = vec![Vec::new()];
    for p in points {
        if finite(p) {
            if let Some(last) = out.last_mut() {
                last.push(*p);
            }
        } else if out.last().is_some_and(|l| !l.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// Draws `figure` on `root`; `scale` multiplies every size (1 at 1200 x 1400 pixels).
pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    scale: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let px = |v: f64| (v * scale).round().max(1.0);
    let text = |v: f64| (v * scale).round().max(12.0);
    let (width, _) = root.dim_in_pixel();
    let title_font = text(30.0);
    let note_font = text(16.0);
    let mut header = px(14.0);
    if !figure.title.is_empty() {
        header += 1.4 * title_font;
    }
    header += 1.4 * note_font * figure.notes.len() as f64 + px(6.0);
    let (top, body) = root.split_vertically(header.round() as u32);
    let centre = Pos::new(HPos::Center, VPos::Top);
    let mut y = px(12.0);
    if !figure.title.is_empty() {
        let style = TextStyle::from((FAMILY, title_font).into_font())
            .color(&BLACK)
            .pos(centre);
        top.draw(&Text::new(figure.title.clone(), ((width / 2) as i32, y as i32), style))?;
        y += 1.4 * title_font;
    }
    for (note, colour) in &figure.notes {
        let style = TextStyle::from((FAMILY, note_font).into_font())
            .color(colour)
            .pos(centre);
        top.draw(&Text::new(note.clone(), ((width / 2) as i32, y as i32), style))?;
        y += 1.4 * note_font;
    }
    if figure.panels.is_empty() {
        return Ok(());
    }
    let legend_width = legend::width(root, figure, text(17.0), scale)
        .min(0.4 * f64::from(width))
        .round() as u32;
    let areas = body.split_evenly((figure.panels.len(), 1));
    for (i, (panel, area)) in figure.panels.iter().zip(&areas).enumerate() {
        let (chart_area, legend_area) = area.split_horizontally(width.saturating_sub(legend_width));
        let letter = char::from(b'A' + (i % 26) as u8);
        draw_panel(&chart_area, panel, figure.time, &figure.x_label, letter, scale)?;
        legend::draw(&legend_area, &panel.legend, text(17.0), px(14.0) as i32)?;
    }
    Ok(())
}

/// Draws one panel: mesh and axes, infeasible spans, bands, curves, markers.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    time: (f64, f64),
    x_desc: &str,
    letter: char,
    scale: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let px = |v: f64| (v * scale).round().max(1.0);
    let text = |v: f64| (v * scale).round().max(12.0);
    let (y0, y1) = panel.y_range;
    let mut chart = ChartBuilder::on(area)
        .margin_top(px(14.0))
        .margin_left(px(10.0))
        .margin_right(px(26.0))
        .x_label_area_size((1.3 * text(17.0) + 1.3 * text(21.0) + px(6.0)).round())
        .y_label_area_size((3.4 * text(17.0) + 1.6 * text(21.0) + px(6.0)).round())
        .build_cartesian_2d(time.0..time.1, y0..y1)?;
    let x_label = |v: &f64| style::tick_label(*v, time, TIME_TICKS);
    let y_label = |v: &f64| style::tick_label(*v, (y0, y1), VALUE_TICKS);
    chart
        .configure_mesh()
        .x_labels(TIME_TICKS)
        .y_labels(VALUE_TICKS)
        .max_light_lines(1)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .x_desc(x_desc)
        .y_desc(panel.y_label.as_str())
        .axis_desc_style((FAMILY, text(21.0)))
        .label_style((FAMILY, text(17.0)))
        .bold_line_style(BLACK.mix(0.09))
        .light_line_style(BLACK.mix(0.03))
        .axis_style(BLACK.mix(0.8))
        .draw()?;

    let clip = |v: f64| v.clamp(y0, y1);
    for &(t0, t1) in &panel.spans {
        let (t0, t1) = (t0.max(time.0), t1.min(time.1));
        chart.draw_series(std::iter::once(Rectangle::new(
            [(t0, y0), (t1, y1)],
            style::INFEASIBLE.mix(0.1).filled(),
        )))?;
    }
    if y0 < 0.0 && y1 > 0.0 {
        let zero = PathElement::new(vec![(time.0, 0.0), (time.1, 0.0)], BLACK.mix(0.35).stroke_width(1));
        chart.draw_series(std::iter::once(zero))?;
    }
    for band in &panel.bands {
        let fill = band.colour.mix(0.16).filled();
        for run in runs(&band.points, |p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite()) {
            let mut outline: Vec<(f64, f64)> = run.iter().map(|p| (p.0, clip(p.1))).collect();
            outline.extend(run.iter().rev().map(|p| (p.0, clip(p.2))));
            chart.draw_series(std::iter::once(Polygon::new(outline, fill)))?;
        }
    }
    let line = px(2.0).max(2.0) as u32;
    // wide lines first, so that thin lines are read on top of them
    let mut curves: Vec<_> = panel.curves.iter().collect();
    curves.sort_by_key(|c| c.stroke != Stroke::Wide);
    for curve in curves {
        for run in runs(&curve.points, |p| p.0.is_finite() && p.1.is_finite()) {
            let run: Vec<(f64, f64)> = run.into_iter().map(|(t, v)| (t, clip(v))).collect();
            if let [point] = run[..] {
                // a single sample between gaps: a dot, so that it is not lost
                let dot = Circle::new(point, line + 1, curve.colour.filled());
                chart.draw_series(std::iter::once(dot))?;
                continue;
            }
            match curve.stroke {
                Stroke::Solid => {
                    chart.draw_series(LineSeries::new(run, curve.colour.stroke_width(line)))?;
                }
                Stroke::Wide => {
                    chart.draw_series(LineSeries::new(run, curve.colour.mix(0.3).stroke_width(4 * line)))?;
                }
                Stroke::Dashed => {
                    let style = curve.colour.stroke_width(line);
                    chart.draw_series(DashedLineSeries::new(run, px(9.0) as i32, px(6.0) as i32, style))?;
                }
            }
        }
    }
    let size = px(6.0) as i32;
    let cross = style::INFEASIBLE.stroke_width(px(2.0) as u32);
    chart.draw_series(
        panel
            .markers
            .iter()
            .map(|&(t, v)| Cross::new((t, clip(v)), size, cross)),
    )?;
    let flag = style::FLAGGED.stroke_width(px(2.0) as u32);
    let triangles = panel.flags.iter();
    chart.draw_series(triangles.map(|&(t, v)| TriangleMarker::new((t, clip(v)), size, flag)))?;

    let letter_style = TextStyle::from((FAMILY, px(22.0)).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Top));
    area.draw(&Text::new(
        letter.to_string(),
        (px(4.0) as i32, px(4.0) as i32),
        letter_style,
    ))?;
    Ok(())
}
