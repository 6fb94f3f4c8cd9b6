//! The embedded font: DejaVu Sans, registered with plotters so that text renders on a machine
//! without any system font library (no fontconfig, no freetype).
//!
//! DejaVu Sans is free to embed and redistribute (Bitstream Vera licence and public-domain
//! changes; see `assets/DejaVu-LICENSE.txt`).

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

use crate::{Error, Result};

/// The font family name every text of the figure uses.
pub(crate) const FAMILY: &str = "sans-serif";

/// DejaVu Sans (Book), embedded in the binary.
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the embedded font under [`FAMILY`] once per process.
pub(crate) fn ensure_registered() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            "the embedded font assets/DejaVuSans.ttf could not be read as a TrueType font",
        ))
    }
}
