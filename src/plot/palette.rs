//! Muscle colours by group and shade, shared by the solution figure and the model drawing.
//!
//! A muscle's group is its name's prefix before the first `_` (`deltoid_anterior` ->
//! `deltoid`), or the name without trailing digits (`m12` -> `m`), or the name itself. Each
//! group has one hue (the Tableau 10 set for up to ten groups, the Tableau 20 set up to twenty,
//! then hues evenly spaced round the OKLCH circle at three lightnesses); the members of a group
//! are shades of it, from dark to light in OKLab lightness. So colours stay distinct beyond
//! twenty muscles and synergists read as one family.

/// A colour as 8-bit sRGB.
pub type Rgb = (u8, u8, u8);

/// The Tableau 10 set, then its lighter partners (Tableau 20).
const TABLEAU: [Rgb; 20] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (174, 199, 232),
    (255, 187, 120),
    (152, 223, 138),
    (255, 152, 150),
    (197, 176, 213),
    (196, 156, 148),
    (247, 182, 210),
    (199, 199, 199),
    (219, 219, 141),
    (158, 218, 229),
];

/// One group of muscles with its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The group's name (the muscles' common prefix).
    pub name: String,
    /// The group's own colour (its members are shades of it).
    pub colour: Rgb,
    /// Indices of its muscles, in model order.
    pub members: Vec<usize>,
}

/// Colours of a model's muscles, by group and shade.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    /// The colour of each muscle, in the order of the names given.
    pub colours: Vec<Rgb>,
    /// The groups, in order of their first muscle.
    pub groups: Vec<Group>,
    /// The group (index into `groups`) of each muscle.
    pub group_of: Vec<usize>,
}

/// The group of a muscle called `name`: its prefix before the first `_`, else the name without
/// trailing digits (and a `-` before them), else the name.
pub fn muscle_group(name: &str) -> &str {
    if let Some((prefix, _)) = name.split_once('_') {
        if !prefix.is_empty() {
            return prefix;
        }
    }
    let stripped = name
        .trim_end_matches(|c: char| c.is_ascii_digit())
        .trim_end_matches('-');
    if stripped.is_empty() || stripped.len() == name.len() {
        name
    } else {
        stripped
    }
}

/// The palette of the muscles `names`: one hue per group, one shade per member.
pub fn muscle_palette(names: &[String]) -> Palette {
    let mut groups: Vec<Group> = Vec::new();
    let mut group_of = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let g = muscle_group(name);
        match groups.iter().position(|x| x.name == g) {
            Some(k) => {
                groups[k].members.push(i);
                group_of.push(k);
            }
            None => {
                group_of.push(groups.len());
                groups.push(Group {
                    name: g.to_string(),
                    colour: (0, 0, 0),
                    members: vec![i],
                });
            }
        }
    }
    let count = groups.len();
    let mut colours = vec![(0, 0, 0); names.len()];
    for (k, group) in groups.iter_mut().enumerate() {
        group.colour = group_colour(k, count);
        let n = group.members.len();
        for (j, &m) in group.members.iter().enumerate() {
            colours[m] = shade(group.colour, j, n);
        }
    }
    Palette {
        colours,
        groups,
        group_of,
    }
}

/// The colour of group `k` of `count`.
fn group_colour(k: usize, count: usize) -> Rgb {
    if count <= 20 {
        return TABLEAU[k];
    }
    // evenly spaced hues at three lightnesses; neighbours in model order differ in lightness,
    // and the tiers' hues interleave
    let hues = count.div_ceil(3);
    let stride = (1..hues)
        .rev()
        .find(|s| gcd(*s, hues) == 1 && *s <= hues / 2 + 1)
        .unwrap_or(1);
    let (tier, step) = (k % 3, 360.0 / hues as f64);
    let hue = 25.0 + step * ((k / 3 * stride) % hues) as f64 + step * tier as f64 / 3.0;
    from_oklch([0.5, 0.64, 0.78][tier], 0.15, hue)
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Shade `j` of `n` of `base`: the base itself for a group of one, else OKLab lightnesses
/// 0.16 apart (at most 0.42 in all) around the base's, dark to light, hue and chroma kept
/// where in gamut.
pub(crate) fn shade(base: Rgb, j: usize, n: usize) -> Rgb {
    if n <= 1 {
        return base;
    }
    let (l, a, b) = to_oklab(base);
    let spread = (0.16 * (n - 1) as f64).min(0.42);
    let centre = l.clamp(0.3 + 0.5 * spread, 0.86 - 0.5 * spread);
    let target = centre - 0.5 * spread + spread * j as f64 / (n - 1) as f64;
    from_oklab(target, a, b)
}

/// sRGB (0-255) to OKLab (L in [0, 1]).
pub(crate) fn to_oklab((r, g, b): Rgb) -> (f64, f64, f64) {
    let linear = |c: u8| {
        let c = f64::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let (r, g, b) = (linear(r), linear(g), linear(b));
    let l = (0.412_221_470_8 * r + 0.536_332_536_3 * g + 0.051_445_992_9 * b).cbrt();
    let m = (0.211_903_498_2 * r + 0.680_699_545_1 * g + 0.107_396_956_6 * b).cbrt();
    let s = (0.088_302_461_9 * r + 0.281_718_837_6 * g + 0.629_978_700_5 * b).cbrt();
    (
        0.210_454_255_3 * l + 0.793_617_785_0 * m - 0.004_072_046_8 * s,
        1.977_998_495_1 * l - 2.428_592_205_0 * m + 0.450_593_709_9 * s,
        0.025_904_037_1 * l + 0.782_771_766_2 * m - 0.808_675_766_0 * s,
    )
}

/// Linear sRGB of an OKLab colour (components may leave [0, 1]: out of gamut).
fn oklab_linear(l: f64, a: f64, b: f64) -> [f64; 3] {
    let l_ = (l + 0.396_337_777_4 * a + 0.215_803_757_3 * b).powi(3);
    let m_ = (l - 0.105_561_345_8 * a - 0.063_854_172_8 * b).powi(3);
    let s_ = (l - 0.089_484_177_5 * a - 1.291_485_548_0 * b).powi(3);
    [
        4.076_741_662_1 * l_ - 3.307_711_591_3 * m_ + 0.230_969_929_2 * s_,
        -1.268_438_004_6 * l_ + 2.609_757_401_1 * m_ - 0.341_319_396_5 * s_,
        -0.004_196_086_3 * l_ - 0.703_418_614_7 * m_ + 1.707_614_701_0 * s_,
    ]
}

/// The sRGB colour of OKLab (l, a, b); the chroma is reduced until the colour is in gamut.
pub(crate) fn from_oklab(l: f64, a: f64, b: f64) -> Rgb {
    let (mut a, mut b) = (a, b);
    let mut rgb = oklab_linear(l, a, b);
    for _ in 0..40 {
        if rgb.iter().all(|c| (-1e-9..=1.0 + 1e-9).contains(c)) {
            break;
        }
        a *= 0.9;
        b *= 0.9;
        rgb = oklab_linear(l, a, b);
    }
    let encode = |c: f64| {
        let c = c.clamp(0.0, 1.0);
        let v = if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (v * 255.0).round().clamp(0.0, 255.0) as u8
    };
    (encode(rgb[0]), encode(rgb[1]), encode(rgb[2]))
}

/// The sRGB colour of OKLCH (lightness, chroma, hue in degrees), chroma reduced into gamut.
pub(crate) fn from_oklch(l: f64, c: f64, hue: f64) -> Rgb {
    let h = hue.to_radians();
    from_oklab(l, c * h.cos(), c * h.sin())
}

/// The distance of two colours in OKLab (about 0.02 is just noticeable side by side).
pub fn colour_distance(x: Rgb, y: Rgb) -> f64 {
    let (a, b) = (to_oklab(x), to_oklab(y));
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) + (a.2 - b.2).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_come_from_name_prefixes() {
        assert_eq!(muscle_group("deltoid_anterior"), "deltoid");
        assert_eq!(muscle_group("m12"), "m");
        assert_eq!(muscle_group("anteflexor"), "anteflexor");
        assert_eq!(muscle_group("_x"), "_x");
        assert_eq!(muscle_group("42"), "42");
        let names: Vec<String> = ["deltoid_a", "biceps", "deltoid_p"].map(String::from).to_vec();
        let p = muscle_palette(&names);
        assert_eq!(p.group_of, [0, 1, 0]);
        assert_eq!(p.groups[0].members, [0, 2]);
        assert_eq!(p.colours[1], TABLEAU[1], "a group of one keeps its Tableau colour");
        let back = to_oklab(from_oklab(0.6, 0.05, -0.02));
        assert!((back.0 - 0.6).abs() < 0.01 && (back.1 - 0.05).abs() < 0.01);
    }
}
