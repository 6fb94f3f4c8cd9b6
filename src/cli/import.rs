//! `myoinverse import`: an OpenSim model written as a RON model file.

use std::path::PathBuf;

use myoinverse::osim::{import_file, ImportOptions};
use myoinverse::{Model, Result};

/// Arguments of `import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The OpenSim model (.osim, file version 30000 or 40000).
    pub model: PathBuf,
    /// The RON model file to write.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Reads the model, checks that it compiles, writes the RON file (atomically) and prints the
/// notes and warnings of the import.
pub fn run(args: Args, options: &ImportOptions) -> Result<()> {
    let import = import_file(&args.model, options)?;
    // a model that does not compile is not written
    let model = Model::from_spec(import.spec.clone(), &args.model)?;
    let text = import.to_ron()?;
    myoinverse::io::write_atomic(&args.output, text.as_bytes())?;
    for w in &import.warnings {
        eprintln!("warning: {w}");
    }
    for n in &import.notes {
        eprintln!("note: {n}");
    }
    println!(
        "{}: {} DOF, {} muscles, {} wrap objects -> {}",
        args.model.display(),
        model.dof_names().len(),
        model.muscles.len(),
        import.spec.obstacles.len(),
        args.output.display()
    );
    Ok(())
}
