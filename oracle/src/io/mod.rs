//! Formats and I/O: the mission and state formats, fixtures and their truth, gains, the simulators,
//! and the write-all-or-nothing machinery every command writes through.

pub mod atomic;
pub mod bounded;
pub mod cleanup;
pub mod gains;
pub mod io_plan;
pub mod lines;
pub mod manifest;
pub mod mission;
pub mod recycled;
pub mod segments;
pub mod simulate;
pub mod states;
pub mod truth;
