//! What to draw: poses from a motion or from `dof=value` pairs, the muscles a pattern selects,
//! and the forces of a solution at a time. Every bad name or time is an error value that says
//! what exists.

use crate::io::Table;
use crate::{Error, Motion, Result};

/// The coordinates (rad or m) of `motion` at time `t` (s), linear between samples; an error
/// when `t` lies outside the motion.
pub fn pose_at(motion: &Motion, t: f64) -> Result<Vec<f64>> {
    let time = &motion.time;
    let (first, last) = match (time.first(), time.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => return Err(Error::invalid("the motion has no samples")),
    };
    if !(t >= first && t <= last) {
        return Err(Error::invalid(format!(
            "time {t} s is outside the motion, which runs from {first} s to {last} s"
        )));
    }
    let j = time.partition_point(|&x| x <= t).clamp(1, time.len().max(2) - 1);
    if time.len() == 1 {
        return Ok(motion.q(0).to_vec());
    }
    let (t0, t1) = (time[j - 1], time[j]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    let (a, b) = (motion.q(j - 1), motion.q(j));
    Ok(a.iter().zip(b).map(|(x, y)| x + w * (y - x)).collect())
}

/// `n` evenly spaced times (s) from the motion's first to its last sample (the first alone
/// for n = 1); an error for n = 0.
pub fn frame_times(motion: &Motion, n: usize) -> Result<Vec<f64>> {
    let (Some(&first), Some(&last)) = (motion.time.first(), motion.time.last()) else {
        return Err(Error::invalid("the motion has no samples"));
    };
    match n {
        0 => Err(Error::invalid("--frames must be at least 1")),
        1 => Ok(vec![first]),
        _ => Ok((0..n)
            .map(|k| first + (last - first) * k as f64 / (n - 1) as f64)
            .collect()),
    }
}

/// Parses `dof=value,dof=value` (rad or m) against the model's DOFs: pairs of (DOF index,
/// value). An unknown DOF or a bad number is an error that lists the DOFs.
pub fn parse_coordinates(text: &str, dofs: &[String]) -> Result<Vec<(usize, f64)>> {
    let mut out = Vec::new();
    for pair in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = pair.split_once('=').ok_or_else(|| {
            let example = dofs.first().map_or("q", String::as_str);
            Error::invalid(format!("`{pair}`: expected DOF=VALUE, e.g. {example}=0.5"))
        })?;
        let name = name.trim();
        let k = dofs.iter().position(|d| d == name).ok_or_else(|| {
            Error::invalid(format!(
                "`{name}` is not a DOF of the model (its DOFs: {})",
                dofs.join(", ")
            ))
        })?;
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| Error::invalid(format!("`{}` is not a number (the value of `{name}`)", value.trim())))?;
        out.push((k, value));
    }
    Ok(out)
}

/// True where `pattern` matches a name: patterns separated by commas, `*` for any text and
/// `?` for one character, matched against the whole name or its group. An error when a
/// pattern matches no muscle.
pub fn select_muscles(pattern: &str, names: &[String]) -> Result<Vec<bool>> {
    let mut selected = vec![false; names.len()];
    for p in pattern.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let mut any = false;
        for (i, name) in names.iter().enumerate() {
            if glob(p, name) || glob(p, crate::plot::palette::muscle_group(name)) {
                selected[i] = true;
                any = true;
            }
        }
        if !any {
            return Err(Error::invalid(format!(
                "--muscles `{p}` matches no muscle (the muscles: {})",
                names.join(", ")
            )));
        }
    }
    Ok(selected)
}

/// Whether `pattern` (with `*` and `?`) matches all of `text`.
fn glob(pattern: &str, text: &str) -> bool {
    let (p, t): (Vec<char>, Vec<char>) = (pattern.chars().collect(), text.chars().collect());
    let (mut i, mut j) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while j < t.len() {
        if i < p.len() && (p[i] == '?' || p[i] == t[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

/// The force (N) of each muscle in a solution table at time `t` (s), linear between rows;
/// an error for a missing `<muscle>.force` column or a time outside the solution.
pub fn forces_at(solution: &Table, muscles: &[String], t: f64) -> Result<Vec<f64>> {
    let time = solution.require_time()?;
    let (Some(&first), Some(&last)) = (time.first(), time.last()) else {
        return Err(Error::invalid(format!(
            "{}: the solution has no rows",
            solution.source.display()
        )));
    };
    if !(t >= first && t <= last) {
        return Err(Error::invalid(format!(
            "{}: time {t} s is outside the solution, which runs from {first} s to {last} s",
            solution.source.display()
        )));
    }
    let j = time.partition_point(|&x| x <= t).clamp(1, time.len().max(2) - 1);
    muscles
        .iter()
        .map(|m| {
            let f = solution.require(&format!("{m}.force"), &format!("(N): the force of muscle `{m}`"))?;
            if time.len() == 1 {
                return Ok(f[0]);
            }
            let (t0, t1) = (time[j - 1], time[j]);
            let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
            Ok(f[j - 1] + w * (f[j] - f[j - 1]))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_and_coordinates() {
        assert!(glob("tri*", "triceps_long") && glob("*_l?ng", "triceps_long") && !glob("bi*", "triceps"));
        assert!(glob("*", "") && !glob("a", ""));
        let names: Vec<String> = ["biceps", "triceps_long", "triceps_lateral"].map(String::from).to_vec();
        assert_eq!(select_muscles("triceps", &names).unwrap(), [false, true, true]);
        assert_eq!(select_muscles("bi*,*long", &names).unwrap(), [true, true, false]);
        assert!(select_muscles("deltoid", &names).is_err());
        let dofs = vec!["shoulder".to_string(), "elbow".to_string()];
        assert_eq!(parse_coordinates("elbow=1.5", &dofs).unwrap(), [(1, 1.5)]);
        let e = parse_coordinates("knee=1", &dofs).unwrap_err().to_string();
        assert!(e.contains("knee") && e.contains("shoulder, elbow"), "{e}");
        assert!(parse_coordinates("elbow=x", &dofs).is_err());
    }
}
