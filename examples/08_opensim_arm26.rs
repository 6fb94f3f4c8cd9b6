//! # An OpenSim model, solved both ways and checked against OpenSim's own results
//!
//! Biomechanists keep their models in OpenSim's `.osim` files and their motions in `.mot`
//! files. This tutorial takes OpenSim's arm26 (2 DOF, 6 Thelen 2003 muscles on paths that wrap
//! over cylinders and ellipsoids) as an OpenSim user has it, and:
//!
//! 1. **imports it** (`myoinverse::osim::import_file`): bodies, custom joints, coordinates, wrap
//!    objects, OpenSim's own path algorithms and its muscle classes become this crate's model
//!    format; `Import::to_ron` would write it as a RON file (`myoinverse import`), and the notes
//!    say what the import changed;
//! 2. **reads OpenSim's inverse-kinematics result** (`io::Storage`, degrees converted for the
//!    angular coordinates) and preprocesses it as OpenSim's AnalyzeTool does: padded, low-pass
//!    filtered at 6 Hz, fitted by quintic splines for velocities and accelerations, then
//!    cut to the analysis range 0.25-0.75 s (`Motion::window`);
//! 3. solves it in **static mode** (`InverseOptions::static_mode`): OpenSim's static
//!    optimisation (sum of squared activations, each muscle's force a * F_opt at its current
//!    fibre length and velocity), compared column by column with OpenSim's regression standards
//!    (which OpenSim's test makes with the muscles as `Thelen2003Muscle_Deprecated`: so do we,
//!    on a renamed copy of the file);
//! 4. solves it **with muscle dynamics** (the paper's method on the same muscles: activation
//!    dynamics, compliant tendon, dynamic bounds), which OpenSim's static optimisation cannot
//!    give: each muscle's force is bounded by what its activation can reach from its state one
//!    sample earlier, and the passive fibre force that static optimisation leaves out is in the
//!    force (the triceps, stretched as the elbow flexes, pull with it; the flexors carry it);
//! 5. draws the forces of both against OpenSim's (`out/arm26_forces.png`).
//!
//! The same from the command line:
//! `myoinverse solve arm26.osim arm26_InverseKinematics.mot --static --start 0.25 --end 0.75
//! --lowpass 6 -o so.sto` writes `so_force.sto` and `so_activation.sto` in OpenSim's layout.
//!
//! Run: `cargo run --release --example 08_opensim_arm26`

use std::path::{Path, PathBuf};

use myoinverse::inverse::{solve, InverseOptions, Solution};
use myoinverse::io::Storage;
use myoinverse::osim::{import_file, import_str, ImportOptions};
use myoinverse::smoothing::{smooth_motion, SmoothingSpec};
use myoinverse::{Error, Model, Motion, Result};
use plotters::prelude::*;
use plotters::style::register_font;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim")
        .join(name)
}

/// OpenSim's IK motion as its AnalyzeTool preprocesses it, over 0.25-0.75 s.
fn motion(model: &Model) -> Result<Motion> {
    let storage = Storage::read(&data("arm26_InverseKinematics.mot"))?;
    let table = storage.motion_table(model.dof_names(), &model.angular_dofs())?;
    let positions = Motion::coordinates_from_table(&table, model.dof_names())?;
    let smoother = SmoothingSpec {
        method: "lowpass".into(),
        cutoff: Some(6.0),
        ..Default::default()
    }
    .build()?;
    let (smooth, _report) = smooth_motion(smoother.as_ref(), &positions)?;
    smooth.window(Some(0.25), Some(0.75))
}

/// Per muscle, the RMS over time of the solution's `values` (samples x muscles) minus the
/// standard's column.
fn rms(solution: &Solution, values: &[f64], standard: &Storage) -> Result<Vec<f64>> {
    let n = solution.muscle_names.len();
    solution
        .muscle_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let want = standard.table.require(name, "a muscle of the standard")?;
            let sum: f64 = want
                .iter()
                .enumerate()
                .map(|(j, w)| (values[j * n + i] - w).powi(2))
                .sum();
            Ok((sum / want.len() as f64).sqrt())
        })
        .collect()
}

fn main() -> Result<()> {
    // 1. the model as OpenSim has it, imported; the notes say what changed
    let import = import_file(data("arm26.osim"), &ImportOptions::default())?;
    println!(
        "arm26.osim (OpenSim {}): {} bodies, {} muscles, {} wrap objects",
        import.version,
        match &import.spec.skeleton {
            myoinverse::model::spec::SkeletonSpec::Tree(t) => t.bodies.len(),
            _ => 0,
        },
        import.spec.muscles.len(),
        import.spec.obstacles.len()
    );
    for note in &import.notes {
        println!("  note: {note}");
    }
    let thelen = Model::from_spec(import.spec, data("arm26.osim"))?;

    // the muscles as Thelen2003Muscle_Deprecated, as OpenSim's regression test reads them
    let text = std::fs::read_to_string(data("arm26.osim")).map_err(|e| Error::io(data("arm26.osim"), e))?;
    let renamed = text.replace("Thelen2003Muscle", "Thelen2003Muscle_Deprecated");
    let deprecated = Model::from_spec(
        import_str(&renamed, data("arm26.osim"), &ImportOptions::default())?.spec,
        data("arm26.osim"),
    )?;

    // 2. OpenSim's motion, preprocessed as OpenSim does
    let motion = motion(&deprecated)?;
    println!(
        "motion: {} frames, {:.3}-{:.3} s",
        motion.samples(),
        motion.time[0],
        motion.time[motion.samples() - 1]
    );

    // 3. static mode, against OpenSim's standards
    let static_options = InverseOptions {
        static_mode: true,
        ..Default::default()
    };
    let so = solve(&deprecated, &motion, &static_options)?;
    let force_std = Storage::read(&data(
        "std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_force.sto",
    ))?;
    let activation_std = Storage::read(&data(
        "std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_activation.sto",
    ))?;
    let f_rms = rms(&so, &so.force, &force_std)?;
    let a_rms = rms(&so, &so.input, &activation_std)?;
    println!("\nstatic mode against OpenSim's standards (its test allows 1 N and 0.005):");
    println!("{:10} {:>14} {:>16}", "muscle", "force RMS (N)", "activation RMS");
    for (i, m) in so.muscle_names.iter().enumerate() {
        println!("{m:10} {:14.3} {:16.2e}", f_rms[i], a_rms[i]);
    }
    // the plain Thelen2003Muscle of the file: OpenSim's other muscle class, a rigid tendon
    let plain = solve(&thelen, &motion, &static_options)?;
    let p_rms = rms(&plain, &plain.force, &force_std)?;
    println!(
        "Thelen2003Muscle (the file's own class) lies {:.1} N RMS from the deprecated class's standard at worst",
        p_rms.iter().fold(0.0f64, |m, r| m.max(*r))
    );

    // 4. the paper's method on the same muscles: dynamics, bounds from each muscle's state
    let dynamic = solve(&deprecated, &motion, &InverseOptions::default())?;
    println!(
        "\nwith muscle dynamics: {} infeasible frames; each muscle's force and its dynamic lower bound \
         (the force u = 0 reaches from its state one sample earlier: passive fibre force plus decaying activation) at the last frame:",
        dynamic.diagnostics.infeasible.len()
    );
    let last = dynamic.time.len() - 1;
    let n = dynamic.muscle_names.len();
    for (i, m) in dynamic.muscle_names.iter().enumerate() {
        println!(
            "{m:10} {:7.1} N (lower bound {:6.1} N; static mode {:6.1} N)",
            dynamic.force[last * n + i],
            dynamic.force_lb[last * n + i],
            so.force[last * n + i]
        );
    }
    println!(
        "OpenSim's static optimisation leaves the passive fibre force out; with the muscles' dynamics \
         it is in the force (the triceps, stretched as the elbow flexes), the flexors carry it too, and no \
         muscle can let go faster than its activation decays."
    );

    // 5. the figure
    std::fs::create_dir_all("out").map_err(|e| Error::io("out", e))?;
    let figure = Path::new("out/arm26_forces.png");
    plot(&so, &dynamic, &force_std, figure)?;
    println!("wrote {}", figure.display());
    Ok(())
}

/// A curve of a panel: label, colour, line width (px), points (s, N).
type Curve<'a> = (&'a str, RGBColor, u32, Vec<(f64, f64)>);

/// One panel per muscle: OpenSim's standard (black), static mode, muscle dynamics.
fn plot(so: &Solution, dynamic: &Solution, standard: &Storage, path: &Path) -> Result<()> {
    let failed = |e: &dyn std::fmt::Display| Error::invalid(format!("figure {}: {e}", path.display()));
    register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/DejaVuSans.ttf"),
    )
    .map_err(|_| failed(&"the embedded font could not be read"))?;
    let root = BitMapBackend::new(path, (1050, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| failed(&e))?;
    let panels = root.split_evenly((2, 3));
    let n = so.muscle_names.len();
    let t_std = standard.table.require_time()?;
    for (i, (panel, name)) in panels.iter().zip(&so.muscle_names).enumerate() {
        let want = standard.table.require(name, "a muscle of the standard")?;
        let curves: [Curve; 3] = [
            (
                "OpenSim 4 standard",
                BLACK,
                3,
                t_std.iter().copied().zip(want.iter().copied()).collect(),
            ),
            (
                "static mode",
                RGBColor(31, 119, 180),
                2,
                (0..so.time.len()).map(|j| (so.time[j], so.force[j * n + i])).collect(),
            ),
            (
                "muscle dynamics",
                RGBColor(214, 39, 40),
                2,
                (0..dynamic.time.len())
                    .map(|j| (dynamic.time[j], dynamic.force[j * n + i]))
                    .collect(),
            ),
        ];
        let hi = curves
            .iter()
            .flat_map(|c| c.3.iter().map(|p| p.1))
            .fold(1.0f64, f64::max);
        let mut chart = ChartBuilder::on(panel)
            .caption(name.as_str(), ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.25..0.75, 0.0..hi * 1.08)
            .map_err(|e| failed(&e))?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc("time (s)")
            .y_desc("force (N)")
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(|e| failed(&e))?;
        for (label, colour, width, points) in curves {
            let drawn = chart
                .draw_series(LineSeries::new(points, colour.stroke_width(width)))
                .map_err(|e| failed(&e))?;
            if i == 0 {
                drawn
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            }
        }
        if i == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font(("sans-serif", 11))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| failed(&e))?;
        }
    }
    root.present().map_err(|e| failed(&e))?;
    Ok(())
}
