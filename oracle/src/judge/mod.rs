//! Judgement: the derived float tolerance, the comparison of two runs, the negative controls, the
//! ladder and `check`.

pub mod check;
pub mod compare;
pub mod ladder;
pub mod negative;
pub mod shadow;
pub mod tolerance;
