//! An import written as a RON model file, commented with its source.

use super::Import;
use crate::{Error, Result};

impl Import {
    /// The model as RON text: a header naming the `.osim` file, its version, the notes and
    /// warnings of the import and where each muscle came from, then the model.
    pub fn to_ron(&self) -> Result<String> {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(6)
            .struct_names(false)
            .separate_tuple_members(false)
            .compact_arrays(true)
            .indentor("    ".to_string())
            .extensions(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
        let body = ron::ser::to_string_pretty(&self.spec, config)
            .map_err(|e| Error::invalid(format!("writing the model as RON: {e}")))?;
        let mut out = String::new();
        out.push_str(&format!(
            "// Imported by myoinverse {} (`myoinverse import`) from {} (OpenSim file version {}).\n",
            env!("CARGO_PKG_VERSION"),
            self.source.file_name().map_or_else(
                || self.source.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            ),
            self.version
        ));
        out.push_str("// Lengths in m, angles in rad, forces in N, orientations as roll-pitch-yaw (rad).\n");
        for n in &self.notes {
            out.push_str(&format!("// note: {n}\n"));
        }
        for w in &self.warnings {
            out.push_str(&format!("// warning: {w}\n"));
        }
        if !self.origins.is_empty() {
            out.push_str("// muscles (name: OpenSim class, line in the .osim file):\n");
            for (name, class, line) in &self.origins {
                out.push_str(&format!("//   {name}: {class}, line {line}\n"));
            }
        }
        out.push_str(&body);
        out.push('\n');
        Ok(out)
    }
}
