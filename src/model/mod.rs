//! The physical parts of the model, each free of I/O: the beam, the dyad or gear, and the generator.

pub mod beam;
pub mod dyad;
pub mod generator;
pub mod mechanism;
