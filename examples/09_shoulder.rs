//! # Tutorial 9: the shoulder, with its contacts, a ligament and glenohumeral stability
//!
//! The shoulder is the model the inverse method was made for (Happee and Van der Helm 1995
//! solved the Delft shoulder with it). Its girdle is not held by joints alone: the scapula
//! glides on the thorax, the clavicle is tied to the scapula by the conoid ligament, and the
//! humeral head stays in the shallow glenoid only while the joint force points into it. This
//! example loads DAS3 (Chadwick et al. 2014, whose muscle elements are the Delft model's) with
//! those three things as *constraint elements* (`models/das3/das3_shoulder.ron`,
//! docs/shoulder.md):
//!
//! 1. **The model.** `myoinverse::shoulder::shoulder()`: 11 DOF, 138 muscle elements (the paper's
//!    excitation and active-state stages in front of DAS3's Schutte1993 fibre and tendon, the
//!    fibre's activation along the active state's path over each interval: `discrete: path`),
//!    the trigonum spinae (TS) and angulus inferior (AI) pressed on the thorax ellipsoid (normal
//!    forces >= 0, unknowns of the load sharing), the conoid as a tension-only unknown, and the
//!    GH reaction on the scapula inside an elliptic cone about the glenoid's axis.
//! 2. **The motion.** The bundled anteflexion (`models/das3/anteflexion.mot`): elevation 30 -> 90
//!    deg with a shoulder rhythm, minimum jerk over 0.6 s, held 0.2 s before and after, 100 Hz.
//!    The file is exact, so the quintic spline only interpolates and differentiates it.
//! 3. **The inverse** with full muscle dynamics at DT = 10 ms (each sample's 138 elements over
//!    the cores: `InverseOptions::parallel_muscles`, the same bits); the status of every sample, the
//!    contact and ligament forces, and where the GH reaction lies in its cone
//!    (`shoulder::gh_readings`: its angle from the axis, and its "usage", 1 on the rim).
//! 4. **Rotator cuff against deltoid.** Summed group forces (`shoulder::GROUPS`): the cuff
//!    compresses the head into the glenoid so the deltoid can lift the arm without pushing the
//!    reaction over the rim.
//! 5. **Two criteria**, the bundled sum of squared stresses (p = 2) and the sum of cubed
//!    stresses (p = 3, Crowninshield and Brand), on the same motion: group forces and cone
//!    usage side by side. DAS3 gives no PCSA; its Fmax is PCSA times one specific tension, so
//!    the stress F / PCSA is F / Fmax up to a constant and `normalise: fmax` is the stress
//!    criterion. Not squared activations (`normalise: activation`, what `myoinverse import`
//!    writes for an .osim, after OpenSim's static optimisation): with muscle dynamics an
//!    activation is measured from the element's dynamic bounds, so the sharing follows the
//!    elements' states and the inputs ring (138 spikes on the anteflexion against 13).
//! 6. **The muscle round trip** (`muscles`): the inputs found driven through the muscles alone
//!    along the motion (`compare::muscle_round_trip`), the torque error per DOF, its bias,
//!    without the skeleton's open-loop amplification of the whole round trip.
//!
//! Run: `cargo run --release --example 09_shoulder -- [OUT_DIR] [study] [sensitivity]` (default
//! out/tutorial9); `-- OUT_DIR muscles [paper]` for the muscle round trips alone, `-- OUT_DIR
//! round-trip [prescribed]` for the whole ones, `-- OUT_DIR criteria` for both motions under
//! both criteria. With `study`, also both bundled motions in both modes (muscle dynamics and
//! static), the round trip and the timings: the figures of docs/shoulder.md. The round trip
//! (7.) simulates the inputs found forward, with TS and AI as unilateral contacts and the
//! conoid's tension as the inverse found it, and compares the motion, the contact forces and
//! the GH cone usage (several minutes per motion).
//! Command line: `myoinverse solve models/das3/das3_shoulder.ron models/das3/anteflexion.mot
//! --smooth spline --lambda 1e-12 -o solution.csv`, or `myoinverse demo --model shoulder`.

use std::path::PathBuf;
use std::time::Instant;

use myoinverse::compare::{muscle_round_trip, round_trip_set_up, round_trip_with, Ties};
use myoinverse::criterion::CriterionSpec;
use myoinverse::forward::simulate;
use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::plot::{plot_series, PlotOptions, SeriesPanel};
use myoinverse::shoulder::{self, gh_readings, group_members, group_sum, plot_shoulder, GROUPS};
use myoinverse::{Model, Motion, Result};

/// One line of the study: feasibility, residual, constraints, cone, time.
fn summarise(label: &str, model: &Model, solution: &Solution, alphas: (f64, f64), seconds: f64) -> Result<()> {
    let s = solution.samples();
    let d = &solution.diagnostics;
    let feasible = s - d.infeasible.len();
    let u = solution.constraint_names.len();
    let least_contact = (0..s)
        .flat_map(|j| solution.constraint_force[j * u..j * u + 2].to_vec())
        .fold(f64::INFINITY, f64::min);
    let readings = gh_readings(solution, alphas)?;
    let usage = readings.iter().map(|r| r.usage).fold(0.0, f64::max);
    let outside = readings
        .iter()
        .filter(|r| !(r.usage <= 1.0 + 1e-6) || r.axial <= 0.0)
        .count();
    println!(
        "{label:<28} feasible {feasible}/{s} ({:.0} %), max |residual| {:.1e} N m (feasible), faults {}, inaccurate {}, \
         least contact force {least_contact:.2e} N, GH usage <= {usage:.4} ({outside} outside), {seconds:.2} s",
        100.0 * feasible as f64 / s as f64,
        d.max_residual,
        d.faults.len(),
        d.inaccurate,
    );
    for (j, t, dofs) in &d.infeasible {
        let worst = (0..model.dof_names().len())
            .map(|k| solution.residual[j * model.dof_names().len() + k].abs())
            .fold(0.0, f64::max);
        println!(
            "    infeasible #{j} t = {t:.2} s at {} (largest reserve {worst:.3} N m)",
            dofs.join("+")
        );
    }
    for f in d.faults.iter().take(3) {
        println!("    fault #{} {} ({:?})", f.sample, f.muscle, f.stage);
    }
    Ok(())
}

/// The round trip of a solution: its inputs and the conoid's tension simulated forward with TS
/// and AI as unilateral contacts, from the motion's start; the errors printed and a figure of
/// the motion against the simulation, the contact forces and the GH cone usage, inverse
/// against forward.
#[allow(clippy::too_many_arguments)]
fn round_trip_study(
    name: &str,
    model: &Model,
    motion: &Motion,
    solution: &Solution,
    alphas: (f64, f64),
    out: &std::path::Path,
    sensitivity: bool,
    ties: Ties,
) -> Result<()> {
    let start = Instant::now();
    let trip = round_trip_with(model, solution, motion, ties)?;
    let sim = &trip.simulation;
    let seconds = start.elapsed().as_secs_f64();
    let dofs = model.dof_names();
    println!(
        "    round trip, ties as {ties:?} ({:.2} s of motion, {seconds:.0} s, {} evaluations): largest error {:.2} deg",
        motion.time[motion.samples() - 1] - motion.time[0],
        sim.evaluations,
        trip.max_position_error.to_degrees()
    );
    for (k, dof) in dofs.iter().enumerate() {
        println!(
            "      {dof:>6}: RMS {:6.2} deg, max {:6.2} deg",
            trip.dof_rms_error[k].to_degrees(),
            trip.dof_max_error[k].to_degrees()
        );
    }
    // how the error grows: the largest over the DOFs at a few times
    let m = dofs.len();
    let growth: Vec<String> = [0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
        .iter()
        .filter_map(|&t| {
            let j = sim.motion.time.iter().position(|&x| x >= motion.time[0] + t - 1e-9)?;
            let e = (0..m)
                .map(|k| (sim.motion.q(j)[k] - motion.q(j.min(motion.samples() - 1))[k]).abs())
                .fold(0.0f64, f64::max);
            Some(format!("{t:.2} s: {:.2} deg", e.to_degrees()))
        })
        .collect();
    println!("      largest error by time: {}", growth.join(", "));
    let u = solution.constraint_names.len();
    for (i, c) in solution.constraint_names.iter().enumerate() {
        let peak = (0..solution.samples())
            .map(|j| solution.constraint_force[j * u + i])
            .fold(0.0f64, f64::max);
        println!(
            "      {c}: forward - inverse RMS {:.2} N (inverse peak {peak:.1} N)",
            trip.constraint_rms[i]
        );
    }
    let forward_usage: Vec<f64> = (0..sim.motion.samples())
        .map(|j| shoulder::cone_reading(sim.cone(j, 0), alphas).map(|r| r.usage))
        .collect::<Result<_>>()?;
    println!(
        "      contacts: {} switch(es), {} inexact contact solves; forward GH usage max {:.2}, gaps within {:.1e} m",
        sim.contact_switches,
        sim.contact_inexact,
        forward_usage.iter().cloned().fold(0.0f64, f64::max),
        sim.contact_gap.iter().fold(0.0f64, |a, g| a.max(g.abs()))
    );
    // the figure, on the simulation's grid (the motion's times for these uniform motions)
    let shown = ["SC_y", "AC_y", "GH_y", "GH_z", "EL_x"];
    let mut angles = Vec::new();
    for dof in shown {
        if let Some(k) = dofs.iter().position(|d| d == dof) {
            let at = |mo: &Motion| (0..mo.samples()).map(|j| mo.q(j)[k].to_degrees()).collect::<Vec<_>>();
            angles.push((format!("{dof} motion"), at(motion)));
            angles.push((format!("{dof} forward"), at(&sim.motion)));
        }
    }
    let v = sim.constraint_names.len();
    let mut contacts = Vec::new();
    for (i, c) in solution.constraint_names.iter().take(3).enumerate() {
        contacts.push((
            format!("{c} inverse"),
            (0..solution.samples())
                .map(|j| solution.constraint_force[j * u + i])
                .collect(),
        ));
        contacts.push((
            format!("{c} forward"),
            (0..sim.motion.samples())
                .map(|j| sim.constraint_force[j * v + i])
                .collect(),
        ));
    }
    let inverse_usage = gh_readings(solution, alphas)?.iter().map(|r| r.usage).collect();
    let panels = [
        SeriesPanel {
            y_label: "angle (deg)".into(),
            series: angles,
        },
        SeriesPanel {
            y_label: "contact, conoid force (N)".into(),
            series: contacts,
        },
        SeriesPanel {
            y_label: "GH cone usage (1 = rim)".into(),
            series: vec![("inverse".into(), inverse_usage), ("forward".into(), forward_usage)],
        },
    ];
    let file = match ties {
        Ties::Length => out.join(format!("shoulder_round_trip_{name}.png")),
        Ties::Force => out.join(format!("shoulder_round_trip_{name}_prescribed.png")),
    };
    plot_series(
        &sim.motion.time,
        &panels,
        &file,
        &PlotOptions::default().with_size(1200, 1100).with_title(format!(
            "Round trip of the {name}: the inputs found, simulated forward (conoid: {})",
            match ties {
                Ties::Length => "tie at its length in the motion",
                Ties::Force => "tension prescribed",
            }
        )),
    )?;
    println!("      wrote {}", file.display());
    if sensitivity {
        // the open loop's own amplification: the same inputs and conoid tension from a start
        // 1e-4 rad off in the clavicle's axial rotation (SC_x), against the round trip's run
        let (inputs, mut options) = round_trip_set_up(model, solution, motion, ties)?;
        let k = dofs.iter().position(|d| d == "SC_x").unwrap_or(0);
        options.initial_position[k] += 1e-4;
        let other = simulate(model, &inputs, &options)?;
        let apart: Vec<String> = [0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
            .iter()
            .filter_map(|&t| {
                let j = sim.motion.time.iter().position(|&x| x >= motion.time[0] + t - 1e-9)?;
                let d = (0..m)
                    .map(|k| (sim.motion.q(j)[k] - other.motion.q(j)[k]).abs())
                    .fold(0.0f64, f64::max);
                Some(format!("{t:.2} s: {d:.1e} rad"))
            })
            .collect();
        println!(
            "      sensitivity: a start 1e-4 rad off in SC_x, largest difference {}",
            apart.join(", ")
        );
    }
    Ok(())
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().map_or("out/tutorial9", String::as_str));
    let study = args.iter().any(|a| a == "study");
    // with `sensitivity` as well: the anteflexion's forward run again from a start 1e-4 rad off
    let sensitivity = args.iter().any(|a| a == "sensitivity");
    std::fs::create_dir_all(&out).map_err(|e| myoinverse::Error::io(&out, e))?;
    // `round-trip`: only the round trips of both motions (with `prescribed` as well: the
    // conoid's tension prescribed, for comparison)
    if args.iter().any(|a| a == "criteria") {
        return criteria_figures(&out);
    }
    if args.iter().any(|a| a == "muscles") {
        return muscle_round_trips(args.iter().any(|a| a == "paper"));
    }
    if args.iter().any(|a| a == "round-trip") {
        let prescribed = args.iter().any(|a| a == "prescribed");
        return round_trips(&out, sensitivity, prescribed);
    }

    // 1.-2. the model with its constraints, and the bundled anteflexion
    let model = shoulder::shoulder()?;
    let alphas = shoulder::half_angles(&shoulder::shoulder_spec()?, "GH")?;
    let motion = shoulder::anteflexion(&model)?;
    let elements: Vec<&str> = model.constraints.iter().map(|c| c.name()).collect();
    println!("constraint elements: {}", elements.join(", "));

    // 3. the inverse with muscle dynamics; one trial of 138 elements has each sample's muscles
    // over the cores (`parallel_muscles`: the same bits as in order, about 1.6 times as fast on
    // two cores; a trial is sequential in time, its muscles within a sample are not)
    let start = Instant::now();
    let parallel = InverseOptions {
        parallel_muscles: true,
        ..InverseOptions::default()
    };
    let p2 = solve(&model, &motion, &parallel)?;
    let seconds = start.elapsed().as_secs_f64();
    println!("{p2}");
    summarise("anteflexion, p = 2 stress", &model, &p2, alphas, seconds)?;
    plot_shoulder(
        &p2,
        alphas,
        &out.join("shoulder_anteflexion.png"),
        &PlotOptions::default().with_title("DAS3 anteflexion, muscle dynamics, p = 2 on stresses"),
    )?;

    // 4.-5. rotator cuff against deltoid, under two criteria (stress = F / Fmax times a
    // constant for DAS3, which has no PCSA of its own)
    let stress = shoulder::shoulder()?.with_criterion(CriterionSpec::parse("power(p: 3.0, normalise: fmax)")?)?;
    let start = Instant::now();
    let p3 = solve(&stress, &motion, &InverseOptions::default())?;
    summarise(
        "anteflexion, p = 3 stress",
        &stress,
        &p3,
        alphas,
        start.elapsed().as_secs_f64(),
    )?;
    let figure = out.join("cuff_deltoid_criteria.png");
    plot_side_by_side(
        &[("p = 2 stress", &p2), ("p = 3 stress", &p3)],
        &["deltoid, clavicular", "deltoid, scapular", "rotator cuff"],
        alphas,
        &figure,
        "Rotator cuff and deltoid, two criteria",
    )?;
    println!(
        "wrote {} and {}",
        out.join("shoulder_anteflexion.png").display(),
        figure.display()
    );

    if study {
        criteria_figures(&out)?;
        for (name, text) in [
            ("anteflexion", shoulder::ANTEFLEXION_MOT),
            ("abduction", shoulder::ABDUCTION_MOT),
        ] {
            let motion = shoulder::motion_from_storage(&model, text, name, shoulder::MOTION_LAMBDA)?;
            let mut modes = Vec::new();
            for static_mode in [false, true] {
                let options = InverseOptions {
                    static_mode,
                    ..InverseOptions::default()
                };
                let start = Instant::now();
                let solution = solve(&model, &motion, &options)?;
                let label = format!("{name}, {}", if static_mode { "static" } else { "muscle dynamics" });
                summarise(&label, &model, &solution, alphas, start.elapsed().as_secs_f64())?;
                let file = out.join(format!(
                    "shoulder_{name}_{}.png",
                    if static_mode { "static" } else { "dynamic" }
                ));
                plot_shoulder(&solution, alphas, &file, &PlotOptions::default().with_title(label))?;
                modes.push(solution.clone());
                if !static_mode {
                    // the round trip, on the part the inverse solved without reserves (the
                    // simulation has no reserve torques): up to the first infeasible sample
                    let end = solution
                        .diagnostics
                        .infeasible
                        .first()
                        .map(|&(j, _, _)| solution.time[j]);
                    match end {
                        None => round_trip_study(
                            name,
                            &model,
                            &motion,
                            &solution,
                            alphas,
                            &out,
                            sensitivity && name == "anteflexion",
                            Ties::Length,
                        )?,
                        Some(t_end) => {
                            let part = motion.window(None, Some(t_end - 0.015))?;
                            println!("    round trip on the feasible part, to {:.2} s", t_end - 0.015);
                            let solution = solve(&model, &part, &options)?;
                            round_trip_study(name, &model, &part, &solution, alphas, &out, false, Ties::Length)?;
                        }
                    }
                }
            }
            // muscle dynamics against static mode, side by side
            let file = out.join(format!("shoulder_{name}_modes.png"));
            plot_side_by_side(
                &[("dynamic", &modes[0]), ("static", &modes[1])],
                &["deltoid, scapular", "rotator cuff", "trapezius", "serratus anterior"],
                alphas,
                &file,
                &format!("DAS3 {name}: muscle dynamics against static mode"),
            )?;
            println!("wrote {}", file.display());
        }
    }
    Ok(())
}

/// Both bundled motions with muscle dynamics under the two criteria, p = 2 (bundled) and p = 3
/// on stress, side by side: `shoulder_<motion>_criteria.png`.
fn criteria_figures(out: &std::path::Path) -> Result<()> {
    let p2 = shoulder::shoulder()?;
    let p3 = shoulder::shoulder()?.with_criterion(CriterionSpec::parse("power(p: 3.0, normalise: fmax)")?)?;
    let alphas = shoulder::half_angles(&shoulder::shoulder_spec()?, "GH")?;
    for (name, text) in [
        ("anteflexion", shoulder::ANTEFLEXION_MOT),
        ("abduction", shoulder::ABDUCTION_MOT),
    ] {
        let motion = shoulder::motion_from_storage(&p2, text, name, shoulder::MOTION_LAMBDA)?;
        let mut solutions = Vec::new();
        for (label, model) in [("p = 2 stress", &p2), ("p = 3 stress", &p3)] {
            let start = Instant::now();
            let solution = solve(model, &motion, &InverseOptions::default())?;
            summarise(
                &format!("{name}, {label}"),
                model,
                &solution,
                alphas,
                start.elapsed().as_secs_f64(),
            )?;
            solutions.push(solution);
        }
        let file = out.join(format!("shoulder_{name}_criteria.png"));
        plot_side_by_side(
            &[("p = 2 stress", &solutions[0]), ("p = 3 stress", &solutions[1])],
            &["deltoid, scapular", "rotator cuff", "trapezius", "serratus anterior"],
            alphas,
            &file,
            &format!("DAS3 {name}: p = 2 against p = 3 on stress"),
        )?;
        println!("wrote {}", file.display());
    }
    Ok(())
}

/// Solutions of one motion side by side (`runs`: label and solution): the summed forces of the
/// muscle `groups` (names of `GROUPS`) and the GH cone usage, in one figure.
fn plot_side_by_side(
    runs: &[(&str, &Solution)],
    groups: &[&str],
    alphas: (f64, f64),
    file: &std::path::Path,
    title: &str,
) -> Result<()> {
    let mut series = Vec::new();
    let mut usage = Vec::new();
    for &(label, solution) in runs {
        for (group, prefixes) in GROUPS.iter().filter(|(g, _)| groups.contains(g)) {
            let members = group_members(&solution.muscle_names, prefixes);
            series.push((
                format!("{group}, {label}"),
                group_sum(solution, &solution.force, &members),
            ));
        }
        usage.push((
            label.to_string(),
            gh_readings(solution, alphas)?.iter().map(|r| r.usage).collect(),
        ));
    }
    let panels = [
        SeriesPanel {
            y_label: "group force (N)".into(),
            series,
        },
        SeriesPanel {
            y_label: "GH cone usage (1 = rim)".into(),
            series: usage,
        },
    ];
    plot_series(
        &runs[0].1.time,
        &panels,
        file,
        &PlotOptions::default().with_size(1200, 900).with_title(title),
    )
}

/// The round trips of both bundled motions with muscle dynamics, the conoid as a tie at its
/// length in the motion, and with `prescribed` also with its tension prescribed.
fn round_trips(out: &std::path::Path, sensitivity: bool, prescribed: bool) -> Result<()> {
    let model = shoulder::shoulder()?;
    let alphas = shoulder::half_angles(&shoulder::shoulder_spec()?, "GH")?;
    for (name, text) in [
        ("anteflexion", shoulder::ANTEFLEXION_MOT),
        ("abduction", shoulder::ABDUCTION_MOT),
    ] {
        let motion = shoulder::motion_from_storage(&model, text, name, shoulder::MOTION_LAMBDA)?;
        let solution = solve(&model, &motion, &InverseOptions::default())?;
        println!("{name}: {} infeasible samples", solution.diagnostics.infeasible.len());
        let check = sensitivity && name == "anteflexion";
        round_trip_study(name, &model, &motion, &solution, alphas, out, check, Ties::Length)?;
        if prescribed {
            round_trip_study(name, &model, &motion, &solution, alphas, out, false, Ties::Force)?;
        }
    }
    Ok(())
}

/// The muscle round trips of both bundled motions: the inputs found simulated through the
/// muscles alone along the motion, and the torque error that makes per DOF (with `paper`: the
/// paper's discrete analogue instead of the bundled path one).
fn muscle_round_trips(paper: bool) -> Result<()> {
    let model = if paper {
        Model::load_with_discrete_and(
            "models/das3/das3_shoulder.ron",
            myoinverse::muscle::DiscreteAnalogue::Paper,
            &Default::default(),
        )?
    } else {
        shoulder::shoulder()?
    };
    for (name, text) in [
        ("anteflexion", shoulder::ANTEFLEXION_MOT),
        ("abduction", shoulder::ABDUCTION_MOT),
    ] {
        let motion = shoulder::motion_from_storage(&model, text, name, shoulder::MOTION_LAMBDA)?;
        let solution = solve(&model, &motion, &InverseOptions::default())?;
        let start = Instant::now();
        let trip = muscle_round_trip(&model, &solution, &motion)?;
        println!(
            "{name}: muscles along the motion ({} samples compared, {:.0} s): torque error per DOF",
            trip.samples,
            start.elapsed().as_secs_f64()
        );
        for (k, dof) in model.dof_names().iter().enumerate() {
            println!(
                "  {dof:>6}: RMS {:.2e}, mean {:+.2e}, max {:.2e} N m (muscle torque RMS {:.2} N m)",
                trip.torque_rms[k], trip.torque_mean[k], trip.torque_max[k], trip.muscle_torque_rms[k]
            );
        }
        let mut worst: Vec<(f64, &String)> = trip.force_rms.iter().cloned().zip(&solution.muscle_names).collect();
        worst.sort_by(|a, b| b.0.total_cmp(&a.0));
        let top: Vec<String> = worst.iter().take(5).map(|(f, m)| format!("{m} {f:.3} N")).collect();
        println!("  largest force RMS: {}", top.join(", "));
    }
    Ok(())
}
