//! The SANS navigation filter and mission simulator as a navigation engineer would maintain
//! them: the equations of the thesis's chapter III (equations 1–20, Figures 1 and 2) on
//! nalgebra, with every structural difference between the two 1996 implementations exposed as
//! a named switch ([`filter::Semantics`]) instead of being baked in.
//!
//! Nothing here does I/O or knows the literal ports; the oracle compares them.

#![forbid(unsafe_code)]

pub mod filter;
pub mod noise;
pub mod simulator;

pub use filter::{
    Factors, Fault, Filter, Gains, Measurement, Profile, Semantics, State, StepError, StepKind,
    Variant,
};
