//! The legend of a drawing: the muscle groups with their shades, or the colour bar of forces,
//! then keys for what else the figure shows (bodies, joints, axes, wrap surfaces, the parts of
//! a schematic).

use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::element::{Circle, DashedPathElement, PathElement, Rectangle, Text};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::Color;

use super::colour::Legend;
use super::render::{at, font, rgb};
use super::scene::{AXES, BONE, SURFACE};
use super::tagging::Tagging;
use crate::plot::palette::Rgb;

/// The legend: muscle groups (with their shades) or a colour bar, then the other keys.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<Tagging<DB>, Shift>,
    legend: &Legend,
    keys: Keys,
    (x, mut y): (f64, f64),
    width: f64,
    s: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = 15.0 * s;
    let row = 1.45 * text;
    let swatch = 34.0 * s;
    let left = Pos::new(HPos::Left, VPos::Center);
    let line = |a: (f64, f64), b: (f64, f64), c: Rgb, w: f64| {
        PathElement::new(vec![at(a), at(b)], rgb(c).stroke_width((w * s).round().max(1.0) as u32))
    };
    let put = |t: &str, y: f64| -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let room = width - swatch - 10.0 * s;
        let style = font(text).pos(left);
        let mut shown = t.to_string();
        let mut chars = t.chars().count();
        while chars > 3
            && root
                .estimate_text_size(&shown, &style)
                .is_ok_and(|(w, _)| f64::from(w) > room)
        {
            chars -= 1;
            shown = crate::plot::style::shorten(t, chars);
        }
        root.draw(&Text::new(shown, at((x + swatch + 8.0 * s, y)), style))
    };
    let heading = font(16.0 * s).pos(left);
    match legend {
        Legend::Groups(groups) => {
            root.draw(&Text::new("muscle groups".to_string(), at((x, y)), heading))?;
            y += row;
            for (name, shades) in groups {
                let n = shades.len().max(1) as f64;
                for (j, c) in shades.iter().enumerate() {
                    let a = x + swatch * j as f64 / n;
                    root.draw(&line((a, y), (a + swatch / n, y), *c, 6.0))?;
                }
                let count = if shades.len() > 1 {
                    format!(" ({})", shades.len())
                } else {
                    String::new()
                };
                put(&format!("{name}{count}"), y)?;
                y += row;
            }
        }
        Legend::Bar {
            label: title,
            max,
            stops,
        } => {
            root.draw(&Text::new(title.clone(), at((x, y)), heading))?;
            y += row;
            let height = 200.0 * s;
            let n = 60;
            for i in 0..n {
                let f = 1.0 - i as f64 / n as f64;
                let y0 = y + height * i as f64 / n as f64;
                let y1 = y + height * (i + 1) as f64 / n as f64 + 1.0;
                let c = rgb(super::colour::colour_map(stops, f));
                root.draw(&Rectangle::new([at((x, y0)), at((x + 22.0 * s, y1))], c.filled()))?;
            }
            for k in 0..=4 {
                let f = f64::from(k) / 4.0;
                let ty = y + height * (1.0 - f);
                root.draw(&line((x + 22.0 * s, ty), (x + 28.0 * s, ty), (40, 40, 40), 1.5))?;
                let value = bar_label(f * max);
                let style = font(13.0 * s).pos(left);
                root.draw(&Text::new(value, at((x + 32.0 * s, ty)), style))?;
            }
            y += height + row;
        }
    }
    y += 0.5 * row;
    root.draw(&Text::new("skeleton".to_string(), at((x, y)), font(16.0 * s).pos(left)))?;
    y += row;
    root.draw(&line((x, y), (x + swatch, y), BONE, 9.0))?;
    put(
        if keys.schematic {
            "limb (schematic)"
        } else {
            "body (joint to joint)"
        },
        y,
    )?;
    y += row;
    root.draw(&Circle::new(
        at((x + 0.5 * swatch, y)),
        (7.0 * s).round() as i32,
        rgb((20, 20, 20)).filled(),
    ))?;
    put("joint", y)?;
    y += row;
    if keys.schematic {
        root.draw(&line((x, y), (x + swatch, y), (150, 150, 150), 9.0))?;
        put("trunk", y)?;
        y += row;
        let dashed = rgb((150, 150, 150)).stroke_width((1.5 * s).round().max(1.0) as u32);
        let (dash, gap) = ((8.0 * s).round() as i32, (5.0 * s).round() as i32);
        root.draw(&DashedPathElement::new(
            vec![at((x, y)), at((x + swatch, y))],
            dash,
            gap,
            dashed,
        ))?;
        put("limb at q = 0", y)?;
        y += row;
        let r = 0.45 * text;
        let c = (x + 0.5 * swatch, y);
        let ring: Vec<(i32, i32)> = (0..=24)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 24.0;
                at((c.0 + r * a.cos(), c.1 + r * a.sin()))
            })
            .collect();
        let short = (3.0 * s).round() as i32;
        root.draw(&DashedPathElement::new(ring, short, short, dashed))?;
        put("moment arm", y)?;
        y += row;
    }
    if keys.axes {
        for (i, c) in AXES.iter().enumerate() {
            let a = x + swatch * i as f64 / 3.0;
            root.draw(&line((a, y), (a + swatch / 3.0 - 2.0 * s, y), *c, 3.0))?;
        }
        put("body axes x, y, z", y)?;
        y += row;
    }
    if keys.surfaces {
        let ring = rgb(SURFACE).stroke_width((1.5 * s).round().max(1.0) as u32);
        root.draw(&Circle::new(
            at((x + 0.5 * swatch, y)),
            (0.4 * text).round() as i32,
            ring,
        ))?;
        put("wrap surface", y)?;
    }
    Ok(())
}

/// Which keys the legend shows besides the muscles.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Keys {
    /// A schematic skeleton (trunk, limb, moment-arm circle).
    pub schematic: bool,
    /// Body frame axes.
    pub axes: bool,
    /// Wrap surfaces.
    pub surfaces: bool,
}

/// A colour-bar value: up to three decimals, without trailing zeros (0.25, 62.5, 1500).
fn bar_label(v: f64) -> String {
    let text = format!("{v:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::bar_label;

    #[test]
    fn colour_bar_values_keep_their_decimals() {
        assert_eq!(bar_label(0.25), "0.25");
        assert_eq!(bar_label(0.75), "0.75");
        assert_eq!(bar_label(62.5), "62.5");
        assert_eq!(bar_label(1500.0), "1500");
        assert_eq!(bar_label(0.0), "0");
    }
}
