//! Literal ports of the SANS code printed in Steven (1996), *thesis* appendices B (Common LISP)
//! and C (C++).
//!
//! One module per original file, one function per original function, in the original order and
//! named after it. Quirks are kept and marked `QUIRK(id)` in place; `port/QUIRKS.md` lists them.
//! This crate depends on nothing but `std`: the two language runtimes the originals relied on
//! (Common Lisp single-float arithmetic, C++ iostreams and `printf`-style formatting) are modelled
//! in [`common_lisp`] and [`cpp_runtime`].

#![forbid(unsafe_code)]

pub mod common_lisp;
pub mod cpp_runtime;

// Appendix B (LISP), in the order the files are loaded.
pub mod euler_angle_rigid_body;
pub mod navigation_filter;
pub mod perfect_autopilot;
pub mod robot_kinematics;

// Appendix C (C++).
pub mod postfish;
pub mod postins;
pub mod postnav;
pub mod toetypes;

/// Which variant of the filter a port runs (chapter III C.2); both originals carry both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Figure 2, as Appendices B and C print it ("This is the NEW version of the filter"):
    /// the current is added to the position rate.
    New,
    /// Figure 1 (chapter III C.2): the current is added to the water-relative velocity inside
    /// the K3 feedback (the C++'s water-speed correction), not to the position rate.
    Original,
}
