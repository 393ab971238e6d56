//! The SANS oracle: mission and trajectory I/O, the registry of implementations, the
//! generators, and the `sans` command line.

#![forbid(unsafe_code)]
#![warn(clippy::too_many_lines)]

pub mod cli;
pub mod implementations;
pub mod io;
pub mod judge;
pub mod recorded;
pub mod registry;
pub mod render;
pub mod robustness;
pub mod studies;
