//! The Fig. 4-style figure: renders PNG and SVG files of the expected size from tables built
//! on the paper's reference movement, and reports a missing column by name.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use myoinverse::io::Table;
use myoinverse::plot::{plot_solution, ImageFormat, PlotOptions};
use myoinverse::Error;

/// The paper's reference movement (Happee 1994, Fig. 4; /work/shared/paper/reference_movement.csv
/// to 6 digits): angle (rad), net torque (N m), neural inputs and forces (N) of the two muscles.
const PAPER: &str = "\
time,theta,torque,u1,u2,F1,F2
0,0,0,0,0,12.5,12.5
0.01,0,0,0,0,12.5,12.5
0.02,0,0,0,0,12.5,12.5
0.03,0,0,0,0,12.5,12.5
0.04,0,0,0,0,12.5,12.5
0.05,0,0,0,0,12.5,12.5
0.06,0,0,0,0,12.5,12.5
0.07,0,0,0,0,12.5,12.5
0.08,0,0,0,0,12.5,12.5
0.09,0,0,0,0,12.5,12.5
0.1,0,0,0,0,12.5,12.5
0.11,0,0,0,0,12.5,12.5
0.12,0,0,0,0,12.5,12.5
0.13,0,0,0,0,12.5,12.5
0.14,0,0,0,0,12.5,12.5
0.15,0,0,0,0,12.5,12.5
0.16,0,0,0,0,12.5,12.5
0.17,0,0,0,0,12.5,12.5
0.18,0,0,0,0,12.5,12.5
0.19,0,0,0,0,12.5,12.5
0.2,0,0,0,0,12.5,12.5
0.21,3.55091e-05,1.51443,0.875606,0.00067604,50.4122,12.5514
0.22,0.000827092,7.41139,0.813962,2.76308e-05,198.081,12.796
0.23,0.0046815,16.6565,0.752557,0.00154666,429.611,13.1978
0.24,0.0151642,26.4959,0.687271,0.00238255,676.578,14.1803
0.25,0.036037,33.8775,0.577389,0.00373493,862.752,15.8161
0.26,0.0701106,37.3919,0.431661,2.62025e-05,952.572,17.7752
0.27,0.118687,37.2512,0.332479,1.41713e-07,950.103,18.8236
0.28,0.181647,34.9826,0.254982,0.00406552,894.171,19.6055
0.29,0.258,31.0591,6.98814e-06,0.299859,819.312,42.8337
0.3,0.34599,23.5156,1.85909e-06,0.455273,735.897,148.006
0.31,0.442528,12.4756,1.22438e-06,0.574231,652.856,340.966
0.32,0.543181,-1.01353,1.22724e-06,0.678365,580.079,605.417
0.33,0.642603,-15.0747,0.0189246,0.685762,523.139,900.008
0.34,0.735289,-27.2598,0.0183366,0.659442,482.96,1164.45
0.35,0.816494,-35.8057,0.0373006,0.560452,456.358,1351.5
0.36,0.882937,-39.74,0.239996,0.340035,438.769,1432.27
0.37,0.933199,-38.5818,0.356231,1.31627e-05,431.756,1396.3
0.38,0.967789,-34.2808,0.476488,6.25574e-07,441.195,1298.21
0.39,0.988534,-27.2247,0.602779,4.64237e-06,492.211,1172.83
0.4,0.998371,-17.3079,0.480638,0.00741348,610.456,1043.15
0.41,1.00124,-7.37518,0.161456,0.194135,740.165,924.544
0.42,1.00101,-1.29053,0.0428315,0.305106,798.129,830.392
0.43,1.00015,1.09748,4.86011e-06,0.294883,793.467,766.03
0.44,0.999655,1.22776,0.000223554,0.144937,755.541,724.846
0.45,0.999622,0.410317,0.292458,0.099564,702.007,691.749
0.46,0.999768,-0.0710022,0,0,654.137,655.912
0.47,0.999898,-0.122741,0,0,608.935,612.003
0.48,0.999981,-0.0929996,0,0,558.166,560.491
0.49,1.00003,-0.0613978,0,0,503.891,505.426
0.5,1.00005,-0.0381572,0,0,449.277,450.231
0.51,1.00005,-0.0222646,0,0,396.627,397.184
0.52,1.00005,-0.0116659,0,0,347.372,347.664
0.53,1.00004,-0.00473337,0,0,302.289,302.407
0.54,1.00002,-0.000313099,0,0,261.705,261.713
0.55,1.00001,0.00239582,0,0,225.65,225.59
0.56,1,0.0039477,0,0,193.958,193.859
0.57,0.999994,0.00472625,0,0,166.347,166.229
0.58,0.999987,0.00499715,0,0,142.474,142.349
0.59,0.999982,0.00494409,0,0,121.965,121.841
0.6,0.999979,0.00469357,0,0,104.444,104.326
0.61,0.999978,0.00433198,0,0,89.5475,89.4392
0.62,0.999979,0.00391754,0,0,76.9359,76.8379
0.63,0.999981,0.00348858,0,0,66.2963,66.2091
0.64,0.999984,0.00306948,0,0,57.3477,57.271
0.65,0.999989,0.00267488,0,0,49.8405,49.7736
0.66,0.999995,0.00231271,0,0,43.5561,43.4982
0.67,1,0.00198642,0,0,38.3046,38.255
0.68,1.00001,0.00169652,0,0,33.9231,33.8807
0.69,1.00002,0.00144172,0,0,30.2721,30.236
0.7,1.00003,0.00121967,0,0,27.2331,27.2026
";

/// The paper's table.
fn paper() -> Table {
    Table::parse(PAPER, Path::new("reference_movement.csv")).expect("the paper's data parse")
}

/// A solution-like table made from the paper's data, as the inverse method would write it:
/// forces a little lower than the reference, bounds around them, inputs shifted by 1.5 DT with
/// missing cells at the end, and two infeasible samples.
fn solution(paper: &Table) -> Table {
    let col = |n: &str| paper.column(n).expect("paper column").to_vec();
    let (time, torque) = (col("time"), col("torque"));
    let muscles = [
        ("anteflexor", col("F1"), col("u1")),
        ("retroflexor", col("F2"), col("u2")),
    ];
    let mut names = vec![
        "time".to_string(),
        "input_time".into(),
        "shoulder.torque".into(),
        "shoulder.residual".into(),
    ];
    for (m, _, _) in &muscles {
        for s in ["force", "force_lb", "force_ub", "input"] {
            names.push(format!("{m}.{s}"));
        }
    }
    let mut table = Table::with_names(&names);
    table.source = PathBuf::from("paper_solution.csv");
    let n = time.len();
    let mut status = Vec::new();
    for k in 0..n {
        let bad = k == 33 || k == 34;
        let dt = 0.01;
        let last = k + 2 >= n;
        let input_time = if last { f64::NAN } else { time[k] + 1.5 * dt };
        let residual = if bad { 0.3 * torque[k] } else { 0.0 };
        let mut row = vec![time[k], input_time, torque[k], residual];
        for (_, force, input) in &muscles {
            let f = 0.97 * force[k];
            let u = if last {
                f64::NAN
            } else {
                0.5 * (input[k + 1] + input[k + 2])
            };
            row.extend([f, 0.55 * f, 1.3 * f + 40.0, u]);
        }
        table.push_row(&row);
        status.push(if bad {
            "infeasible(shoulder)".to_string()
        } else if k == 50 {
            "inaccurate(search)".to_string()
        } else {
            "ok".to_string()
        });
    }
    table.push_text_column("status", status);
    table
}

/// A reference motion made from the paper's data: angle, forces and inputs per muscle.
fn reference(paper: &Table) -> Table {
    let pairs = [
        ("time", "time"),
        ("shoulder", "theta"),
        ("anteflexor.force", "F1"),
        ("retroflexor.force", "F2"),
        ("anteflexor.input", "u1"),
        ("retroflexor", "u2"),
    ];
    let mut table = Table::with_names(&pairs.map(|p| p.0));
    table.source = PathBuf::from("reference_movement.csv");
    for k in 0..paper.rows() {
        let row: Vec<f64> = pairs
            .iter()
            .map(|p| paper.column(p.1).expect("paper column")[k])
            .collect();
        table.push_row(&row);
    }
    table
}

/// A fresh directory under the system's temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let nanos = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("myoinverse-plot-{name}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir
}

/// The width and height of a PNG file, after checking its signature and IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "a PNG of {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "the first chunk is IHDR");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    assert_eq!(be(8), 13, "IHDR length");
    (be(16), be(20))
}

/// The value of attribute `name` of the `<svg>` element.
fn svg_attribute(svg: &str, name: &str) -> u32 {
    let start = svg.find("<svg").expect("an <svg> element");
    let element = &svg[start..start + svg[start..].find('>').expect("the end of <svg>")];
    let key = format!(" {name}=\"");
    let at = element.find(&key).unwrap_or_else(|| panic!("no {name} in {element}")) + key.len();
    let value = &element[at..at + element[at..].find('"').expect("a closing quote")];
    value.parse().unwrap_or_else(|_| panic!("{name}=\"{value}\""))
}

/// The texts of the `<text>` elements of an SVG.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|s| s.split_once('>'))
        .map(|(_, rest)| rest.split("</text>").next().unwrap_or("").trim().to_string())
        .collect()
}

#[test]
fn renders_the_paper_movement_as_png_of_the_expected_size() {
    let paper = paper();
    let dir = temp_dir("png");
    let out = dir.join("fig4.png");
    plot_solution(
        &solution(&paper),
        Some(&reference(&paper)),
        &out,
        &PlotOptions::default(),
    )
    .expect("a PNG");
    let bytes = std::fs::read(&out).expect("the PNG file");
    assert_eq!(png_size(&bytes), (1200, 1400));
    assert!(bytes.len() > 20_000, "a PNG of only {} bytes", bytes.len());
    println!("figure: {}", out.display());
}

#[test]
fn renders_svg_with_its_size_and_axis_labels() {
    let paper = paper();
    let out = temp_dir("svg").join("fig4.svg");
    let options = PlotOptions::default()
        .with_size(1000, 1200)
        .with_title("Happee (1994) Fig. 4");
    plot_solution(&solution(&paper), Some(&reference(&paper)), &out, &options).expect("an SVG");
    let svg = std::fs::read_to_string(&out).expect("the SVG file");
    assert_eq!(
        (svg_attribute(&svg, "width"), svg_attribute(&svg, "height")),
        (1000, 1200)
    );
    let texts = svg_texts(&svg);
    for label in [
        "time (s)",
        "joint angle (rad)",
        "joint torque (N m)",
        "muscle force (N)",
        "neural input (–)",
        "anteflexor",
        "retroflexor",
        "Happee (1994) Fig. 4",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "no text `{label}` in the SVG; texts: {texts:?}"
        );
    }
    assert!(
        texts.iter().any(|t| t == "infeasible (2)"),
        "the infeasible samples are in the legend"
    );
}

#[test]
fn many_muscles_two_dofs_and_no_reference_still_render() {
    let names: Vec<String> = (0..14).map(|m| format!("muscle_{m:02}")).collect();
    let mut columns = vec!["time".to_string(), "input_time".into()];
    for d in ["shoulder", "elbow"] {
        columns.extend([format!("{d}.torque"), format!("{d}.residual"), d.to_string()]);
    }
    for m in &names {
        columns.extend(["force", "force_lb", "force_ub", "input"].map(|s| format!("{m}.{s}")));
    }
    let mut table = Table::with_names(&columns);
    for k in 0..200 {
        let t = k as f64 * 0.005;
        let mut row = vec![t, t + 0.0075];
        for d in 0..2 {
            let w = 6.0 + d as f64;
            row.extend([30.0 * (w * t).sin(), 0.0, 0.8 * (w * t).cos()]);
        }
        for m in 0..names.len() {
            let f = 100.0 + 80.0 * m as f64 * (1.0 + (3.0 * t + m as f64).sin());
            let u = if (90..100).contains(&k) {
                f64::NAN
            } else {
                0.5 + 0.4 * (5.0 * t + m as f64).sin()
            };
            row.extend([f, 0.8 * f, if k == 50 { f64::INFINITY } else { 1.2 * f }, u]);
        }
        table.push_row(&row);
    }
    let dir = temp_dir("many");
    let out = dir.join("many.PNG");
    plot_solution(&table, None, &out, &PlotOptions::default().with_size(900, 1000)).expect("a PNG");
    assert_eq!(png_size(&std::fs::read(&out).expect("the PNG file")), (900, 1000));
    println!("figure: {}", out.display());
}

#[test]
fn a_missing_column_is_an_error_that_names_it() {
    let paper = paper();
    let mut table = solution(&paper);
    let i = table.index("retroflexor.force_ub").expect("the column");
    table.names.remove(i);
    table.columns.remove(i);
    table.text.remove(i);
    let out = temp_dir("missing").join("fig.svg");
    let error = plot_solution(&table, None, &out, &PlotOptions::default()).expect_err("a missing column");
    assert!(matches!(error, Error::Data { .. }), "{error:?}");
    assert!(error.to_string().contains("`retroflexor.force_ub`"), "{error}");
    assert!(!out.exists(), "no figure is written");

    let motion = Table::parse("t,shoulder\n0,0\n", Path::new("motion.csv")).expect("a table");
    let error = plot_solution(&solution(&paper), Some(&motion), &out, &PlotOptions::default()).expect_err("no time");
    assert!(
        error.to_string().contains("motion.csv") && error.to_string().contains("`time`"),
        "{error}"
    );
}

#[test]
fn bad_paths_sizes_and_tables_are_errors_not_panics() {
    let paper = paper();
    let table = solution(&paper);
    let dir = temp_dir("bad");
    let error = plot_solution(&table, None, &dir.join("fig.pdf"), &PlotOptions::default()).expect_err("pdf");
    assert!(
        matches!(error, Error::Invalid(_)) && error.to_string().contains(".svg or .png"),
        "{error}"
    );
    assert!(ImageFormat::from_path(Path::new("fig")).is_err());
    let missing_dir = dir.join("no/such/dir/fig.png");
    let error = plot_solution(&table, None, &missing_dir, &PlotOptions::default()).expect_err("no directory");
    assert!(matches!(error, Error::Io { .. }), "{error:?}");
    let tiny = PlotOptions::default().with_size(10, 10);
    assert!(matches!(
        plot_solution(&table, None, &dir.join("f.png"), &tiny),
        Err(Error::Invalid(_))
    ));
    let motion = Table::parse("time,shoulder\n0,0\n0.01,0.1\n", Path::new("motion.csv")).expect("a table");
    let error = plot_solution(&motion, None, &dir.join("f.png"), &PlotOptions::default()).expect_err("not a solution");
    assert!(error.to_string().contains(".torque"), "{error}");
    // one sample, all inputs missing, no status: still a figure
    let one = Table::parse(
        "time,input_time,a.torque,a.residual,m.force,m.force_lb,m.force_ub,m.input\n0,,1,0,5,,,\n",
        Path::new("one.csv"),
    )
    .expect("a table");
    plot_solution(&one, None, &dir.join("one.svg"), &PlotOptions::default()).expect("a figure of one sample");
}
