//! Rendering: the plots, the report pages, the machine-readable results and the snapshot review.

pub mod appendix_figures;
pub mod check_plots;
pub mod json;
pub mod plots;
pub mod report;
pub mod reproduce_page;
pub mod review;
pub mod review_sizes;
pub mod snapshot_file;
pub mod tables;
