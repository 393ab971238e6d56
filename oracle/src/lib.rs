//! The SANS oracle: mission and trajectory I/O, the registry of implementations, the
//! generators, and the `sans` command line.

#![forbid(unsafe_code)]
#![warn(clippy::too_many_lines)]

pub mod atomic;
pub mod bounded;
pub mod chapter_five;
pub mod check;
pub mod claims;
pub mod cleanup;
pub mod cli;
pub mod compare;
pub mod gains;
pub mod implementations;
pub mod io_plan;
pub mod json;
pub mod ladder;
pub mod manifest;
pub mod mission;
pub mod negative;
pub mod paired;
pub mod plots;
pub mod recorded;
pub mod recycled;
pub mod registry;
pub mod report;
pub mod reproduce;
pub mod reproduce_page;
pub mod review;
pub mod robustness;
pub mod segments;
pub mod shadow;
pub mod simulate;
pub mod states;
pub mod sweep;
pub mod tolerance;
pub mod truth;
pub mod tune;
