//! The DAS3 shoulder with its constraints (`models/das3/das3_shoulder.ron`, docs/shoulder.md):
//! the bundled model and motions, the muscle groups of its figures, and the reading of the
//! glenohumeral reaction's place in its cone.
//!
//! DAS3: Chadwick, Blana, Kirsch, van den Bogert (2014), IEEE Trans Biomed Eng 61(7):
//! 1947-1956 (dasproject/DAS3, Apache-2.0).

use std::path::Path;

use crate::inverse::Solution;
use crate::io::Storage;
use crate::model::ModelSpec;
use crate::plot::{plot_series, PlotOptions, SeriesPanel};
use crate::smoothing::{Positions, QuinticSpline, Selection};
use crate::{Error, Model, Motion, Result};

/// The text of `models/das3/das3_shoulder.ron`: DAS3 as imported, plus the scapulothoracic
/// contacts TS and AI, the conoid ligament and the glenohumeral cone `GH`.
pub const SHOULDER_RON: &str = include_str!("../models/das3/das3_shoulder.ron");

/// The text of `models/das3/anteflexion.mot`: elevation 30 -> 90 deg in the sagittal plane,
/// minimum jerk over 0.6 s, held 0.2 s before and after, 100 Hz, rad.
pub const ANTEFLEXION_MOT: &str = include_str!("../models/das3/anteflexion.mot");

/// The text of `models/das3/abduction.mot`: as the anteflexion, in the frontal plane.
pub const ABDUCTION_MOT: &str = include_str!("../models/das3/abduction.mot");

/// The smoothing weight of the bundled motions' quintic spline (s^5): the motions are exact
/// (no noise), so the spline interpolates them; 1e-12 leaves RMS residuals below 1e-6 rad.
pub const MOTION_LAMBDA: f64 = 1e-12;

/// The spec of the bundled shoulder (to filter it into a reduced model).
pub fn shoulder_spec() -> Result<ModelSpec> {
    ModelSpec::from_ron(SHOULDER_RON, Path::new("<bundled das3_shoulder.ron>"))
}

/// The bundled shoulder model.
pub fn shoulder() -> Result<Model> {
    Model::from_ron(SHOULDER_RON, "<bundled das3_shoulder.ron>")
}

/// A motion of `model` from storage text (`.mot`, `.sto`), its positions smoothed (and
/// differentiated) by the quintic spline with smoothing weight `lambda` (s^5).
pub fn motion_from_storage(model: &Model, text: &str, source: &str, lambda: f64) -> Result<Motion> {
    let storage = Storage::parse(text, Path::new(source))?;
    let table = storage.motion_table(model.dof_names(), &model.angular_dofs())?;
    let positions = Positions::from_table(&table, model.dof_names(), None)?;
    let smoother = QuinticSpline {
        selection: Selection::Lambda(lambda),
    };
    let smoothed = positions.smooth(&smoother)?;
    positions.motion(&smoothed, &table)
}

/// The bundled anteflexion ([`ANTEFLEXION_MOT`]) as a motion of `model` (the bundled shoulder
/// or a model with its DOFs), smoothed by [`MOTION_LAMBDA`] as `demo --model shoulder` does.
pub fn anteflexion(model: &Model) -> Result<Motion> {
    motion_from_storage(model, ANTEFLEXION_MOT, "<bundled anteflexion.mot>", MOTION_LAMBDA)
}

/// The bundled abduction ([`ABDUCTION_MOT`]), as [`anteflexion`].
pub fn abduction(model: &Model) -> Result<Motion> {
    motion_from_storage(model, ABDUCTION_MOT, "<bundled abduction.mot>", MOTION_LAMBDA)
}

/// The muscle groups of the shoulder's figures: a name and the DAS3 element-name prefixes of
/// its elements (an element belongs to a group when its name is a prefix followed by `_` or a
/// digit).
pub const GROUPS: &[(&str, &[&str])] = &[
    ("deltoid, clavicular", &["delt_clav"]),
    ("deltoid, scapular", &["delt_scap"]),
    ("rotator cuff", &["supra", "infra", "subscap", "ter_min"]),
    ("pectoralis major", &["pect_maj_t", "pect_maj_c"]),
    ("latissimus dorsi", &["lat_dorsi"]),
    ("trapezius", &["trap_scap", "trap_clav"]),
    ("serratus anterior", &["serr_ant"]),
];

/// The indices of the muscles in `names` that belong to a group of `prefixes`.
pub fn group_members(names: &[String], prefixes: &[&str]) -> Vec<usize> {
    names
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            prefixes.iter().any(|p| {
                n.strip_prefix(p)
                    .and_then(|rest| rest.chars().next())
                    .is_some_and(|c| c == '_' || c.is_ascii_digit())
            })
        })
        .map(|(i, _)| i)
        .collect()
}

/// Per sample, the sum over `members` of a samples x muscles series of `solution` (forces in
/// N, inputs -): `values` is `solution.force`, `solution.input` or another of that shape.
pub fn group_sum(solution: &Solution, values: &[f64], members: &[usize]) -> Vec<f64> {
    (0..solution.samples())
        .map(|j| members.iter().map(|&i| solution.at(values, j, i)).sum())
        .collect()
}

/// Where a joint reaction lies in its elliptic cone at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeReading {
    /// The reaction's component along the cone's axis (N; > 0 into the joint surface).
    pub axial: f64,
    /// Its components along d1 and d2 (N).
    pub tangential: [f64; 2],
    /// Its magnitude (N).
    pub magnitude: f64,
    /// Its angle from the axis (rad).
    pub angle: f64,
    /// `|(f.d1 / tan alpha1, f.d2 / tan alpha2)| / f.a`: below 1 inside the cone, 1 on its rim
    /// (the tangent of the angle over that of the rim's half-angle in the same direction).
    pub usage: f64,
}

/// The reading of a joint-reaction cone's `s = (f.a, f.d1 / tan alpha1, f.d2 / tan alpha2)`
/// (N, as in [`Solution::cone`]) with the cone's half-angles (rad).
pub fn cone_reading(s: &[f64], half_angles: (f64, f64)) -> Result<ConeReading> {
    if s.len() != 3 {
        return Err(Error::invalid(format!(
            "a joint-reaction cone has 3 rows, got {}",
            s.len()
        )));
    }
    let tangential = [s[1] * half_angles.0.tan(), s[2] * half_angles.1.tan()];
    let across = tangential[0].hypot(tangential[1]);
    Ok(ConeReading {
        axial: s[0],
        tangential,
        magnitude: s[0].hypot(across),
        angle: across.atan2(s[0]),
        usage: s[1].hypot(s[2]) / s[0],
    })
}

/// The half-angles (rad) of the joint-reaction cone `name` in `spec`.
pub fn half_angles(spec: &ModelSpec, name: &str) -> Result<(f64, f64)> {
    spec.constraints
        .iter()
        .find_map(|c| match c {
            crate::constraint::ConstraintSpec::JointReaction {
                name: n, half_angles, ..
            } if n == name => Some(*half_angles),
            _ => None,
        })
        .ok_or_else(|| Error::invalid(format!("no joint-reaction cone `{name}` in the model")))
}

/// Per sample, the GH reaction's reading in its cone (cone `GH` of the bundled shoulder):
/// NaN readings where the solution has no cone values.
pub fn gh_readings(solution: &Solution, half_angles: (f64, f64)) -> Result<Vec<ConeReading>> {
    let c = solution
        .cone_names
        .iter()
        .position(|n| n == "GH")
        .ok_or_else(|| Error::invalid("the solution has no cone `GH` (not the bundled shoulder?)"))?;
    (0..solution.samples())
        .map(|j| cone_reading(solution.cone(j, c), half_angles))
        .collect()
}

/// The shoulder's figure of a solution: the muscle groups' summed forces (N) and inputs (-),
/// the constraint forces (TS, AI, conoid) with the GH reaction's magnitude (N), and the GH
/// reaction's angle from the glenoid axis (deg) with its cone usage (percent of the rim).
pub fn plot_shoulder(solution: &Solution, half_angles: (f64, f64), out: &Path, options: &PlotOptions) -> Result<()> {
    let names = &solution.muscle_names;
    let mut forces = Vec::new();
    let mut inputs = Vec::new();
    for (group, prefixes) in GROUPS {
        let members = group_members(names, prefixes);
        forces.push((group.to_string(), group_sum(solution, &solution.force, &members)));
        inputs.push((group.to_string(), group_sum(solution, &solution.input, &members)));
    }
    let readings = gh_readings(solution, half_angles)?;
    let u = solution.constraint_names.len();
    let mut reactions: Vec<(String, Vec<f64>)> = solution
        .constraint_names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let values = (0..solution.samples())
                .map(|j| solution.constraint_force[j * u + c])
                .collect();
            (name.clone(), values)
        })
        .collect();
    reactions.push(("GH reaction |f|".into(), readings.iter().map(|r| r.magnitude).collect()));
    let angles = vec![
        (
            "angle from the glenoid axis (deg)".to_string(),
            readings.iter().map(|r| r.angle.to_degrees()).collect(),
        ),
        (
            "cone usage x 100 (100 = rim)".to_string(),
            readings.iter().map(|r| 100.0 * r.usage).collect(),
        ),
    ];
    let panels = [
        SeriesPanel {
            y_label: "group force (N)".into(),
            series: forces,
        },
        SeriesPanel {
            y_label: "group input, summed (-)".into(),
            series: inputs,
        },
        SeriesPanel {
            y_label: "contact, ligament, GH (N)".into(),
            series: reactions,
        },
        SeriesPanel {
            y_label: "GH reaction in its cone".into(),
            series: angles,
        },
    ];
    // the inputs belong to input_time; the figure shares one axis, the sample times
    plot_series(&solution.time, &panels, out, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_take_whole_prefixes_only() {
        let names: Vec<String> = ["supra_1", "supinator_1", "subscap11", "infra_6", "delt_scap10"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(group_members(&names, &["supra", "subscap", "infra"]), vec![0, 2, 3]);
        assert_eq!(group_members(&names, &["delt_scap"]), vec![4]);
    }

    #[test]
    fn a_reaction_on_the_rim_reads_usage_one() {
        let (a1, a2) = (0.7f64, 0.5f64);
        // 100 N along the axis and the rim's tangential part towards d1: angle a1
        let s = [100.0, 100.0, 0.0];
        let r = cone_reading(&s, (a1, a2)).unwrap();
        assert!((r.usage - 1.0).abs() < 1e-12 && (r.angle - a1).abs() < 1e-12);
        let r = cone_reading(&[100.0, 0.0, 0.5], (a1, a2)).unwrap();
        assert!((r.angle - (0.5 * a2.tan()).atan2(100.0)).abs() < 1e-12);
        assert!((r.usage - 0.005).abs() < 1e-12);
        assert!(cone_reading(&[1.0, 2.0], (a1, a2)).is_err());
    }
}
