//! Forward simulation of the whole model from neural inputs: the continuous model of the paper
//! (Table 1, left column), integrated with the adaptive Kutta-Merson method.

mod inputs;
mod simulate;

pub use inputs::Inputs;
pub use simulate::{simulate, Simulation, SimulationOptions};
