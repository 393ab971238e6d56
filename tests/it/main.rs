//! The conformance tests: one test crate (one link of the workspace), a module per concern,
//! the shared helpers in `common`. `tests/allocations.rs` stays a crate of its own: it counts
//! the process's allocations with its own global allocator, which the other tests' threads
//! would disturb.

mod common;

mod cli;
mod conformance;
mod cross_check;
mod fixtures;
mod formats;
mod gate;
mod negative_controls;
mod originals;
mod outside;
mod properties;
mod quirks;
mod recorded;
mod reference;
mod reproduce;
mod robustness;
mod simulation;
mod snapshots;
mod sweep;
mod trial_data;
mod unseen;
