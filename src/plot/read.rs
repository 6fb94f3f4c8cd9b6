//! Reading the figure from the tables: which DOFs and muscles there are, and the panels' data.

use super::data::{Band, Figure, Key, Panel};
use plotters::style::RGBColor;

use super::style::{self, Stroke};
use crate::io::Table;
use crate::{Error, Location, Result};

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

/// Pairs `time` with `values`, cut to `range` (s): a line that leaves the range ends at its
/// edge (interpolated), so that a reference longer than the solution is drawn up to the edges.
fn pair(time: &[f64], values: &[f64], (lo, hi): (f64, f64)) -> Vec<(f64, f64)> {
    let at = |a: (f64, f64), b: (f64, f64), t: f64| (t, a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0));
    let mut out = Vec::with_capacity(time.len());
    let mut previous: Option<(f64, f64)> = None;
    for (&t, &v) in time.iter().zip(values) {
        if !t.is_finite() {
            out.push((f64::NAN, f64::NAN));
            previous = None;
            continue;
        }
        let p = (t, v);
        if let Some(a) = previous {
            if a.0 < lo && t > lo {
                out.push(at(a, p, lo));
            }
            if a.0 < hi && t > hi {
                out.push(at(a, p, hi));
            }
        }
        if (lo..=hi).contains(&t) {
            out.push(p);
        }
        previous = Some(p);
    }
    out
}

/// The error for a solution without any column ending in `suffix`.
fn no_columns(table: &Table, suffix: &str, what: &str) -> Error {
    Error::Data {
        location: Location::new(&table.source, 1, 0),
        message: format!(
            "no column `<{what}>{suffix}`: this does not look like a myoinverse solution \
             (the header has: {})",
            table.names.join(", ")
        ),
    }
}

/// A sample whose status is not `ok`: its row, the status word (`infeasible`, `inaccurate`,
/// ...) and the names in its parentheses (`infeasible(shoulder+elbow)`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Flagged<'a> {
    /// The row of the sample.
    pub row: usize,
    /// The status word, before any parenthesis.
    pub word: &'a str,
    /// The names in the parentheses.
    pub names: Vec<&'a str>,
}

impl Flagged<'_> {
    /// Whether the muscles could not deliver the net torque at this sample.
    pub fn infeasible(&self) -> bool {
        self.word == "infeasible"
    }
}

/// The status of `row` unless it is `ok` or empty.
fn flagged(row: usize, status: &str) -> Option<Flagged<'_>> {
    let status = status.trim();
    if status.is_empty() || status == "ok" {
        return None;
    }
    let (word, inside) = status.split_once('(').unwrap_or((status, ""));
    let inside = inside.trim_end_matches(')');
    let names = inside.split(['+', ',', ';', ' ']).filter(|s| !s.is_empty()).collect();
    Some(Flagged {
        row,
        word: word.trim(),
        names,
    })
}

/// The tables and what is read from them once.
struct Sources<'a> {
    /// The solution.
    solution: &'a Table,
    /// Its `time` (s).
    time: &'a [f64],
    /// The time range of the figure (s).
    range: (f64, f64),
    /// The reference table with its `time` (s), if given.
    reference: Option<(&'a Table, &'a [f64])>,
    /// Degrees of freedom, from the `<dof>.torque` columns.
    dofs: Vec<String>,
}

impl Sources<'_> {
    /// Panel 1: the joint angle of each DOF, from the reference motion, else from the solution.
    fn angle(&self) -> Option<Panel> {
        let mut panel = Panel::new("joint angle (rad)");
        for (d, dof) in self.dofs.iter().enumerate() {
            let from_reference = self.reference.and_then(|(r, t)| r.column(dof).map(|v| (t, v)));
            let from_solution = || self.solution.column(dof).map(|v| (self.time, v));
            if let Some((t, v)) = from_reference.or_else(from_solution) {
                let colour = style::dof_colour(d);
                panel.curve(colour, Stroke::Solid, pair(t, v, self.range));
                panel.entry(dof.clone(), colour, Key::Line(Stroke::Solid));
            }
        }
        (!panel.curves.is_empty()).then_some(panel)
    }

    /// Panel 2: the net torque and the muscles' torque of each DOF, with the samples whose
    /// status is not `ok` marked: infeasible ones with a red cross and shade, others (such as
    /// `inaccurate`) with an orange triangle.
    fn torque(&self, flags: &[Flagged]) -> Result<Panel> {
        let (time, dofs) = (self.time, &self.dofs);
        let mut panel = Panel::new("joint torque (N m)");
        for (d, dof) in dofs.iter().enumerate() {
            let why = "(N m): the net torque of a DOF";
            let net = self.solution.require(&format!("{dof}.torque"), why)?;
            let why = format!("(N m): the torque of DOF `{dof}` the muscles could not deliver");
            let residual = self.solution.require(&format!("{dof}.residual"), &why)?;
            let delivered: Vec<f64> = net.iter().zip(residual).map(|(t, r)| t - r).collect();
            let colour = style::dof_colour(d);
            panel.curve(colour, Stroke::Wide, pair(time, net, self.range));
            panel.curve(colour, Stroke::Solid, pair(time, &delivered, self.range));
            let suffix = if dofs.len() > 1 {
                format!(" ({dof})")
            } else {
                String::new()
            };
            panel.entry(format!("net torque{suffix}"), colour, Key::Line(Stroke::Wide));
            panel.entry(format!("muscles' torque{suffix}"), colour, Key::Line(Stroke::Solid));
            for flag in flags {
                // a status that names DOFs marks those; one that names none marks all
                let marks =
                    flag.names.contains(&dof.as_str()) || !flag.names.iter().any(|n| dofs.iter().any(|d| d == n));
                if let (true, Some(&t), Some(&v)) = (marks, time.get(flag.row), net.get(flag.row)) {
                    if !v.is_finite() {
                        continue;
                    }
                    match flag.infeasible() {
                        true => panel.markers.push((t, v)),
                        false => panel.flags.push((t, v)),
                    }
                }
            }
        }
        let infeasible = flags.iter().filter(|f| f.infeasible()).count();
        for k in flags.iter().filter(|f| f.infeasible()).map(|f| f.row) {
            let before = time[k.saturating_sub(1)];
            let after = time.get(k + 1).copied().unwrap_or(time[k]);
            panel.spans.push((0.5 * (before + time[k]), 0.5 * (time[k] + after)));
        }
        if infeasible > 0 {
            panel.entry(format!("infeasible ({infeasible})"), style::INFEASIBLE, Key::Marker);
        }
        let others = flags.len() - infeasible;
        if others > 0 {
            panel.entry(format!("{} ({others})", other_word(flags)), style::FLAGGED, Key::Flag);
        }
        Ok(panel)
    }

    /// Panels 3 and 4: the force of each muscle (or group, summed) in its bounds, and its
    /// neural input (or the group's mean) at `input_time`, each with the reference dashed
    /// when the reference has it.
    fn muscles(&self, muscles: &[String], input_time: &[f64], elements: bool) -> Result<(Panel, Panel)> {
        let (time, range) = (self.time, self.range);
        let palette = super::palette::muscle_palette(muscles);
        let colour = |c: super::palette::Rgb| RGBColor(c.0, c.1, c.2);
        // (label, colour, members) per curve
        let series: Vec<(String, RGBColor, Vec<usize>)> = if elements {
            let each = muscles.iter().enumerate();
            each.map(|(m, name)| (name.clone(), colour(palette.colours[m]), vec![m]))
                .collect()
        } else {
            let groups = palette.groups.iter();
            groups
                .map(|g| {
                    let label = match g.members.len() {
                        1 => muscles[g.members[0]].clone(),
                        n => format!("{} ({n})", g.name),
                    };
                    (label, colour(g.colour), g.members.clone())
                })
                .collect()
        };
        let (force_label, input_label) = if elements || series.len() == muscles.len() {
            ("muscle force (N)", "neural input (–)")
        } else {
            ("force of each group (N)", "mean input of each group (–)")
        };
        let mut forces = Panel::new(force_label);
        let mut inputs = Panel::new(input_label);
        let (mut reference_forces, mut reference_inputs) = (false, false);
        let column = |m: usize, suffix: &str, why: &str| {
            let muscle = &muscles[m];
            let why = format!("{why} of muscle `{muscle}`");
            self.solution.require(&format!("{muscle}.{suffix}"), &why)
        };
        // the sum (or mean) over `members` of a column per row; NaN where a member has none
        let combine = |columns: &[&[f64]], mean: bool| -> Vec<f64> {
            let rows = columns.iter().map(|c| c.len()).min().unwrap_or(0);
            let scale = if mean { 1.0 / columns.len().max(1) as f64 } else { 1.0 };
            (0..rows)
                .map(|j| scale * columns.iter().map(|c| c[j]).sum::<f64>())
                .collect()
        };
        for (label, colour, members) in &series {
            let mut parts: [Vec<&[f64]>; 4] = Default::default();
            for &m in members {
                parts[0].push(column(m, "force", "(N): the force")?);
                parts[1].push(column(m, "force_lb", "(N): the lower force bound")?);
                parts[2].push(column(m, "force_ub", "(N): the upper force bound")?);
                parts[3].push(column(m, "input", "(-): the neural input")?);
            }
            let [force, lower, upper, input] = [
                combine(&parts[0], false),
                combine(&parts[1], false),
                combine(&parts[2], false),
                combine(&parts[3], true),
            ];
            let band = time.iter().zip(&lower).zip(&upper);
            let points = band.map(|((&t, &l), &u)| (t, l, u)).collect();
            forces.bands.push(Band {
                colour: *colour,
                points,
            });
            forces.curve(*colour, Stroke::Solid, pair(time, &force, range));
            inputs.curve(*colour, Stroke::Solid, pair(input_time, &input, range));
            if let Some((r, t)) = self.reference {
                let found = |suffix: &str| -> Option<Vec<&[f64]>> {
                    members
                        .iter()
                        .map(|&m| r.column(&format!("{}{suffix}", muscles[m])))
                        .collect()
                };
                if let Some(v) = found(".force") {
                    forces.curve(*colour, Stroke::Dashed, pair(t, &combine(&v, false), range));
                    reference_forces = true;
                }
                if let Some(v) = found("").or_else(|| found(".input")) {
                    inputs.curve(*colour, Stroke::Dashed, pair(t, &combine(&v, true), range));
                    reference_inputs = true;
                }
            }
            forces.entry(label.clone(), *colour, Key::Line(Stroke::Solid));
            inputs.entry(label.clone(), *colour, Key::Line(Stroke::Solid));
        }
        let reference = Key::Line(Stroke::Dashed);
        if reference_forces {
            forces.entry("reference", style::KEY_GREY, reference);
        }
        forces.entry("[F_lb, F_ub]", style::KEY_GREY, Key::Band);
        if reference_inputs {
            inputs.entry("reference", style::KEY_GREY, reference);
        }
        Ok((forces, inputs))
    }
}

/// The word for the flagged samples that are not infeasible: their status word when they
/// share one (`inaccurate`), else `status not ok`.
fn other_word(flags: &[Flagged]) -> String {
    let mut words = flags.iter().filter(|f| !f.infeasible()).map(|f| f.word);
    match words.next() {
        Some(first) if words.all(|w| w == first) => first.to_string(),
        _ => "status not ok".into(),
    }
}

/// Reads the figure from a solution and, optionally, a reference (motion or inputs).
pub(crate) fn describe(solution: &Table, reference: Option<&Table>, options: &super::PlotOptions) -> Result<Figure> {
    let time = solution.require_time()?;
    let dofs = prefixes(solution, ".torque");
    if dofs.is_empty() {
        return Err(no_columns(solution, ".torque", "dof"));
    }
    let muscles = prefixes(solution, ".force");
    if muscles.is_empty() {
        return Err(no_columns(solution, ".force", "muscle"));
    }
    let why = "(s): the times of the neural inputs (1.5 DT after `time`)";
    let input_time = solution.require("input_time", why)?;
    let extent = style::finite_extent(time.iter().chain(input_time).copied());
    let reference = match reference {
        Some(r) => Some((r, r.require_time()?)),
        None => None,
    };
    let sources = Sources {
        solution,
        time,
        range: style::time_range(extent),
        reference,
        dofs,
    };
    let flags: Vec<Flagged> = solution
        .text_column("status")
        .unwrap_or_default()
        .iter()
        .enumerate()
        .filter_map(|(k, s)| flagged(k, s))
        .collect();

    let mut panels: Vec<Panel> = sources.angle().into_iter().collect();
    panels.push(sources.torque(&flags)?);
    let elements = options.elements.unwrap_or(muscles.len() <= super::GROUP_ABOVE);
    let (forces, inputs) = sources.muscles(&muscles, input_time, elements)?;
    panels.extend([forces, inputs]);
    for panel in &mut panels {
        panel.y_range = super::data::y_range(panel);
        if super::data::bands_clipped(panel) {
            for e in panel.legend.iter_mut().filter(|e| e.key == Key::Band) {
                e.label.push_str(" (clipped)");
            }
        }
    }
    let infeasible = flags.iter().filter(|f| f.infeasible()).count();
    let counts = (infeasible, flags.len() - infeasible, time.len());
    let others = other_word(&flags);
    let notes = super::data::notes(solution, reference.map(|r| r.0), counts, &others);
    Ok(Figure {
        title: options.title.clone(),
        notes,
        time: sources.range,
        panels,
        x_label: "time (s)".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn lines_are_cut_at_the_edges_of_the_time_range() {
        let t = [0.0, 0.5, 1.0, f64::NAN, 1.5];
        let v = [0.0, 5.0, 10.0, 1.0, 15.0];
        let cut = pair(&t, &v, (0.25, 0.75));
        let inside: Vec<_> = cut.into_iter().filter(|p| p.0.is_finite()).collect();
        assert_eq!(inside, [(0.25, 2.5), (0.5, 5.0), (0.75, 7.5)]);
        assert_eq!(pair(&t[..2], &v[..2], (0.1, 0.2)), [(0.1, 1.0), (0.2, 2.0)]);
        let cut = pair(&t, &v, (0.0, 2.0));
        assert!(cut[3].0.is_nan() && cut[4] == (1.5, 15.0));
    }

    #[test]
    fn names_come_from_the_suffixes_and_statuses_name_their_dofs() {
        let t = Table::with_names(&["time", "a.torque", "a.torque_ext", "m.force", "m.force_lb", ".force"]);
        assert_eq!(prefixes(&t, ".torque"), ["a"]);
        assert_eq!(prefixes(&t, ".force"), ["m"]);
        assert_eq!(flagged(0, "ok"), None);
        assert_eq!(flagged(0, ""), None);
        let f = flagged(3, "infeasible(shoulder+elbow)").expect("flagged");
        assert!(f.infeasible() && f.row == 3 && f.names == ["shoulder", "elbow"]);
        let f = flagged(0, "inaccurate(search did not converge)").expect("flagged");
        assert!(!f.infeasible() && f.word == "inaccurate");
        assert_eq!(flagged(0, "failed").expect("flagged").names, Vec::<&str>::new());
    }

    #[test]
    fn infeasible_samples_are_marked_on_the_dofs_they_name() {
        let text = "time,input_time,a.torque,a.residual,b.torque,b.residual,\
                    m.force,m.force_lb,m.force_ub,m.input,status\n\
                    0,0.015,1,0,2,0,5,0,9,0.1,ok\n\
                    0.01,0.025,1,0.5,2,0,5,0,9,0.1,infeasible(a)\n\
                    0.02,0.035,1,0.5,2,0.5,5,0,9,0.1,infeasible(a+b)\n\
                    0.03,,1,0,2,0,5,0,9,,inaccurate(search)\n";
        let t = Table::parse(text, Path::new("s.csv")).expect("a table");
        let options = crate::plot::PlotOptions::default().with_title("");
        let figure = describe(&t, None, &options).expect("a figure");
        assert_eq!(figure.panels.len(), 3, "no angle without a reference or `<dof>` column");
        let torque = &figure.panels[0];
        assert_eq!(torque.markers, [(0.01, 1.0), (0.02, 1.0), (0.02, 2.0)]);
        assert_eq!(torque.flags, [(0.03, 1.0), (0.03, 2.0)]);
        assert_eq!(torque.spans.len(), 2);
        assert_eq!(figure.time, (0.0, 0.035));
        let labels: Vec<&str> = torque.legend.iter().map(|e| e.label.as_str()).collect();
        assert!(
            labels.contains(&"infeasible (2)") && labels.contains(&"inaccurate (1)"),
            "{labels:?}"
        );
        assert!(
            figure.notes.iter().any(|n| n.0 == "1 of 4 samples inaccurate"),
            "{:?}",
            figure.notes
        );
    }
}
