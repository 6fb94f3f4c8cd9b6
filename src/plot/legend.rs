//! The legend of a panel, drawn beside it so that it never hides a curve; compact (smaller
//! text, then more columns) when a model has many muscles.

use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::element::{Cross, DashedPathElement, PathElement, Rectangle, Text, TriangleMarker};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, IntoFont, TextStyle, BLACK, WHITE};

use super::data::{Entry, Key};
use super::font::FAMILY;
use super::style::{self, Stroke};

/// The height of a legend row, in units of the text size.
const ROW: f64 = 1.35;

/// `label`, shortened with an ellipsis until it is at most `room` pixels wide in `style`.
fn fit<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, label: &str, style: &TextStyle, room: f64) -> String {
    let wide = |text: &str| {
        area.estimate_text_size(text, style)
            .map_or(true, |(w, _)| f64::from(w) > room)
    };
    let mut chars = label.chars().count();
    let mut text = label.to_string();
    while chars > 1 && wide(&text) {
        chars -= 1;
        text = style::shorten(label, chars);
    }
    text
}

/// The width (pixels) a legend beside the panels needs so that its longest label fits at
/// `font` pixels in one column: at least 230 pixels at scale 1.
pub(crate) fn width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: &super::data::Figure,
    font: f64,
    scale: f64,
) -> f64 {
    let style = TextStyle::from((FAMILY, font).into_font());
    let widest = figure
        .panels
        .iter()
        .flat_map(|p| p.legend.iter())
        .filter_map(|e| area.estimate_text_size(&e.label, &style).ok())
        .map(|(w, _)| f64::from(w))
        .fold(0.0, f64::max);
    let pad = (0.5 * font).round();
    let swatch = 2.2 * font;
    // box padding on both sides, the swatch and the gap after it, a little slack
    (widest + swatch + 3.5 * pad + 4.0).max((230.0 * scale).round())
}

/// Draws `entries` in `area`, starting `top` pixels down, with text of `font` pixels.
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    font: f64,
    top: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if entries.is_empty() {
        return Ok(());
    }
    let (width, height) = area.dim_in_pixel();
    let (width, height) = (f64::from(width), f64::from(height));
    let pad = (0.5 * font).round();
    let usable = (height - f64::from(top) - 2.0 * pad).max(font);
    // shrink the text (down to 60 %, at least 9 px) before adding columns
    let smallest = (0.6 * font).max(9.0).min(font);
    let n = entries.len() as f64;
    let font = (usable / (ROW * n)).clamp(smallest, font).floor();
    let row = ROW * font;
    let rows_fit = ((usable / row).floor() as usize).max(1);
    let columns = entries.len().div_ceil(rows_fit);
    let rows = entries.len().div_ceil(columns);
    let box_width = width - 2.0 * pad;
    let column_width = (box_width - 0.5 * pad) / columns as f64;
    let swatch = (2.2 * font).min(0.3 * column_width);
    let room = column_width - swatch - pad;
    let (x0, y0) = (pad, f64::from(top));
    let box_height = rows as f64 * row + pad;
    let corner = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    area.draw(&Rectangle::new(
        [corner(x0, y0), corner(x0 + box_width, y0 + box_height)],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [corner(x0, y0), corner(x0 + box_width, y0 + box_height)],
        BLACK.mix(0.25).stroke_width(1),
    ))?;
    let text_style = TextStyle::from((FAMILY, font).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let line = (font / 8.0).max(1.5).round() as u32;
    for (i, entry) in entries.iter().enumerate() {
        let (column, r) = (i / rows, i % rows);
        let x = x0 + 0.5 * pad + column as f64 * column_width;
        let y = y0 + 0.5 * pad + (r as f64 + 0.5) * row;
        let (a, b) = (corner(x, y), corner(x + swatch, y));
        let colour = entry.colour;
        match entry.key {
            Key::Line(Stroke::Solid) => area.draw(&PathElement::new(vec![a, b], colour.stroke_width(line)))?,
            Key::Line(Stroke::Dashed) => {
                let dash = (0.55 * font).round() as i32;
                let gap = (0.35 * font).round() as i32;
                area.draw(&DashedPathElement::new(
                    vec![a, b],
                    dash,
                    gap,
                    colour.stroke_width(line),
                ))?
            }
            Key::Line(Stroke::Wide) => {
                area.draw(&PathElement::new(vec![a, b], colour.mix(0.35).stroke_width(3 * line)))?
            }
            Key::Band => area.draw(&Rectangle::new(
                [corner(x, y - 0.35 * font), corner(x + swatch, y + 0.35 * font)],
                colour.mix(0.2).filled(),
            ))?,
            Key::Flag => {
                let size = (0.4 * font).round() as i32;
                let at = corner(x + 0.5 * swatch, y);
                area.draw(&TriangleMarker::new(at, size, colour.stroke_width(line)))?
            }
            Key::Marker => {
                let size = (0.35 * font).round() as i32;
                area.draw(&Rectangle::new(
                    [corner(x, y - 0.5 * font), corner(x + swatch, y + 0.5 * font)],
                    colour.mix(0.12).filled(),
                ))?;
                area.draw(&Cross::new(
                    corner(x + 0.5 * swatch, y),
                    size,
                    colour.stroke_width(line),
                ))?
            }
        }
        let label = fit(area, &entry.label, &text_style, room);
        area.draw(&Text::new(label, corner(x + swatch + 0.5 * pad, y), text_style.clone()))?;
    }
    Ok(())
}
