//! # myoinverse
//!
//! Muscle forces, muscle states and neural inputs from a measured movement, by inverse dynamics
//! plus per-sample load sharing under *dynamic* muscle constraints (Happee 1994, "Inverse
//! dynamic optimization including muscular dynamics").

#![warn(missing_docs)]

pub mod compare;
pub mod constraint;
pub mod criterion;
pub mod draw;
pub mod error;
pub mod forward;
pub mod geometry;
mod hermite;
pub mod integrate;
pub mod inverse;
pub mod io;
pub mod linalg;
pub mod load_sharing;
pub mod model;
pub mod motion;
pub mod muscle;
pub mod optimise;
pub mod osim;
pub mod plot;
pub mod shoulder;
pub mod skeleton;
pub mod smoothing;

pub use error::{Error, Location, Result};
pub use model::Model;
pub use motion::Motion;
