//! The command line on OpenSim's files: an .osim wherever a model is taken, `import` to RON,
//! `--skip-unsupported`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/opensim")
        .join(name)
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_myoinverse"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("myoinverse_cli_opensim_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn an_osim_model_solves_directly_and_as_its_imported_ron_with_the_same_numbers() {
    let osim = data("arm26.osim");
    let mot = data("arm26_InverseKinematics.mot");
    let ron = temp("arm26.ron");
    let out = run(&["import", osim.to_str().unwrap(), "-o", ron.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out));
    let header = std::fs::read_to_string(&ron).unwrap();
    assert!(header.starts_with("// Imported by myoinverse"), "{header}");
    assert!(header.contains("arm26.osim"));
    let (a, b) = (temp("direct.csv"), temp("via_ron.csv"));
    for (model, target) in [(osim.to_str().unwrap(), &a), (ron.to_str().unwrap(), &b)] {
        let out = run(&[
            "solve",
            model,
            mot.to_str().unwrap(),
            "--static",
            "--start",
            "0.25",
            "--end",
            "0.75",
            "--lowpass",
            "6",
            "-o",
            target.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", text(&out));
    }
    let (x, y) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
    );
    assert_eq!(x.lines().count(), 62, "61 frames and the header");
    assert_eq!(x, y, "the RON form solves bit for bit as the .osim");
    // geometry and draw take it too
    let g = temp("geometry.csv");
    let out = run(&[
        "geometry",
        osim.to_str().unwrap(),
        mot.to_str().unwrap(),
        "-o",
        g.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let d = temp("arm26.svg");
    let out = run(&["draw", osim.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn unsupported_parts_stop_the_import_unless_skipped() {
    let original = std::fs::read_to_string(data("arm26.osim")).unwrap();
    // a kind of path point the importer does not read, in the first muscle's path
    let marked = original.replacen(
        "<PathPoint name=\"TRIlong-P2\">",
        "<ConditionalPathPoint name=\"TRIlong-P2\">",
        1,
    );
    let marked = marked.replacen(
        "</PathPoint>\n\t\t\t\t\t\t\t\t<PathPoint name=\"TRIlong-P3\">",
        "</ConditionalPathPoint>\n\t\t\t\t\t\t\t\t<PathPoint name=\"TRIlong-P3\">",
        1,
    );
    assert_ne!(marked, original);
    let file = temp("marked.osim");
    std::fs::write(&file, &marked).unwrap();
    let ron = temp("marked.ron");
    let out = run(&["import", file.to_str().unwrap(), "-o", ron.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out));
    assert!(
        text(&out).contains("ConditionalPathPoint 'TRIlong-P2'"),
        "{}",
        text(&out)
    );
    assert!(!ron.exists(), "nothing written on an error");
    let out = run(&[
        "--skip-unsupported",
        "import",
        file.to_str().unwrap(),
        "-o",
        ron.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("warning: skipped"), "{}", text(&out));
    assert!(ron.exists());
}

/// `solve --search newton|secant` reaches the OpenSim muscles' active-state search: on the first
/// 0.1 s of DAS3's anteflexion, with the paper's discrete analogue and with the bundled path
/// one (dA(t)/dA along the path), the Newton search reports fewer CE/SE simulations per search
/// than the default secant; an unknown search is refused.
#[test]
fn the_search_option_reaches_the_opensim_muscles() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = root.join("models/das3/das3_shoulder.ron");
    let motion = root.join("models/das3/anteflexion.mot");
    let per_search = |search: &str, discrete: &str| {
        let out = temp(&format!("das3_{search}_{discrete}.csv"));
        let o = run(&[
            "solve",
            model.to_str().unwrap(),
            motion.to_str().unwrap(),
            "--smooth",
            "spline",
            "--lambda",
            "1e-12",
            "--end",
            "0.1",
            "--search",
            search,
            "--discrete",
            discrete,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let t = text(&o);
        let line = t
            .lines()
            .find(|l| l.starts_with("active-state search"))
            .unwrap_or_else(|| panic!("{t}"));
        line.split_whitespace().nth(2).unwrap().parse::<f64>().unwrap()
    };
    let (secant, newton) = (per_search("secant", "paper"), per_search("newton", "paper"));
    assert!(newton < 0.7 * secant, "newton {newton} against secant {secant}");
    let (secant, newton) = (per_search("secant", "path"), per_search("newton", "path"));
    assert!(
        newton < 0.7 * secant,
        "along the path: newton {newton} against secant {secant}"
    );
    let refused = run(&["solve", "x.ron", "y.csv", "--search", "bisection", "-o", "z.csv"]);
    assert!(!refused.status.success());
}
