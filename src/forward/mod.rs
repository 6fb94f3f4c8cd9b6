//! Forward simulation of the whole model from neural inputs: the continuous model of the paper
//! (Table 1, left column), integrated with the adaptive Kutta-Merson method; constraint elements
//! act as unilateral contacts, ties at a length limit, prescribed or known forces, and cones read
//! along the way.

mod along_motion;
mod constraints;
mod contact_lcp;
mod inputs;
mod length_limit;
mod prescribed;
mod simulate;

pub use along_motion::{simulate_muscles_along, MuscleSimulation};
pub use constraints::unknowns_without_law;
pub use inputs::Inputs;
pub use length_limit::LengthLimit;
pub use prescribed::PrescribedForce;
pub use simulate::{simulate, Simulation, SimulationOptions};
