//! Studies: sweeps, tuning, the paired statistics and the thesis's claims (`reproduce`).

pub mod appendix_a;
pub mod chapter_five;
pub mod claims;
pub mod paired;
pub mod reproduce;
pub mod sweep;
pub mod tune;
pub mod unseen;
