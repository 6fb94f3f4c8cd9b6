//! Muscle colours in a drawing: by group (the solution figure's palette), or by force on a
//! sequential colour map with a colour bar (N, or a fraction of Fmax).

use crate::plot::palette::{from_oklab, muscle_palette, to_oklab, Rgb};

/// The legend of a drawing.
#[derive(Debug, Clone, PartialEq)]
pub enum Legend {
    /// Muscle groups: name and the shades of its drawn members.
    Groups(Vec<(String, Vec<Rgb>)>),
    /// A colour bar from 0 to `max` (in the unit its label names).
    Bar {
        /// The bar's title with its unit.
        label: String,
        /// The value at the top of the bar.
        max: f64,
        /// The colour map's stops.
        stops: Vec<Rgb>,
    },
}

/// The force colour map: ochre (no force) through orange and red to dark purple.
pub const FORCE_STOPS: [Rgb; 4] = [(222, 190, 70), (240, 128, 30), (200, 30, 45), (80, 10, 80)];

/// The colour at `f` in [0, 1] of the map through `stops`, interpolated in OKLab.
pub fn colour_map(stops: &[Rgb], f: f64) -> Rgb {
    match stops {
        [] => (0, 0, 0),
        [one] => *one,
        _ => {
            let f = if f.is_finite() { f.clamp(0.0, 1.0) } else { 0.0 };
            let x = f * (stops.len() - 1) as f64;
            let k = (x.floor() as usize).min(stops.len() - 2);
            let t = x - k as f64;
            let (a, b) = (to_oklab(stops[k]), to_oklab(stops[k + 1]));
            from_oklab(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
        }
    }
}

/// A darker version of `c` (for text in the colour of a line).
pub fn darker(c: Rgb) -> Rgb {
    let (l, a, b) = to_oklab(c);
    from_oklab((l - 0.18).max(0.2), a, b)
}

/// The colours of the muscles by group, and the legend of the groups that have a selected
/// muscle.
pub fn by_group(names: &[String], selected: &[bool]) -> (Vec<Rgb>, Legend) {
    let palette = muscle_palette(names);
    let groups = palette
        .groups
        .iter()
        .filter_map(|g| {
            let shades: Vec<Rgb> = g
                .members
                .iter()
                .filter(|&&m| selected.get(m).copied().unwrap_or(true))
                .map(|&m| palette.colours[m])
                .collect();
            (!shades.is_empty()).then(|| (g.name.clone(), shades))
        })
        .collect();
    (palette.colours, Legend::Groups(groups))
}

/// The colours of the muscles for `forces` (per frame, per muscle, N): as a fraction of
/// `fmax` (N per muscle) when given, else in N up to the largest force drawn.
pub fn by_force(forces: &[Vec<f64>], fmax: Option<&[f64]>, selected: &[bool]) -> (Vec<Vec<Rgb>>, Legend) {
    let value = |m: usize, f: f64| match fmax {
        Some(fm) => f / fm.get(m).copied().unwrap_or(f64::NAN),
        None => f,
    };
    let largest = forces
        .iter()
        .flat_map(|frame| {
            frame
                .iter()
                .enumerate()
                .filter(|(m, _)| selected.get(*m).copied().unwrap_or(true))
        })
        .map(|(m, &f)| value(m, f))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let max = match fmax {
        Some(_) => 1.0,
        None if largest > 0.0 => nice_ceiling(largest),
        None => 1.0,
    };
    let colours = forces
        .iter()
        .map(|frame| {
            frame
                .iter()
                .enumerate()
                .map(|(m, &f)| colour_map(&FORCE_STOPS, value(m, f) / max))
                .collect()
        })
        .collect();
    let label = if fmax.is_some() {
        "force / Fmax (–)"
    } else {
        "muscle force (N)"
    };
    (
        colours,
        Legend::Bar {
            label: label.into(),
            max,
            stops: FORCE_STOPS.to_vec(),
        },
    )
}

/// The smallest of 1, 2, 2.5, 5 times a power of ten that is at least `v` (> 0).
fn nice_ceiling(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&c| c >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_force_map_runs_from_pale_to_dark() {
        assert_eq!(colour_map(&FORCE_STOPS, 0.0), FORCE_STOPS[0]);
        assert_eq!(colour_map(&FORCE_STOPS, 1.0), FORCE_STOPS[3]);
        let l = |f: f64| to_oklab(colour_map(&FORCE_STOPS, f)).0;
        assert!(l(0.0) > l(0.5) && l(0.5) > l(1.0));
        assert_eq!(nice_ceiling(173.0), 200.0);
        assert_eq!(nice_ceiling(2500.0), 2500.0);
        let (colours, legend) = by_force(&[vec![0.0, 50.0]], None, &[true, true]);
        assert_eq!(colours[0][0], FORCE_STOPS[0]);
        assert!(matches!(legend, Legend::Bar { max, .. } if max == 50.0));
    }
}
