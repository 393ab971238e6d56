//! Literal ports of the SANS code printed in Steven (1996), *thesis* appendices B (Common LISP)
//! and C (C++).
//!
//! One module per original file, one function per original function, in the original order and
//! named after it. Quirks are kept and marked `QUIRK(id)` in place; `port/QUIRKS.md` lists them.
//! This crate depends on nothing but `std`: the two language runtimes the originals relied on
//! (Common Lisp single-float arithmetic, C++ iostreams and `printf`-style formatting) are modelled
//! in [`common_lisp`] and [`cpp_runtime`].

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
