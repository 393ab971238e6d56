//! Idiomatic reimplementation (issue 5): not yet written.
