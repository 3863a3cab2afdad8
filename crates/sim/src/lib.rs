//! Closed-loop orchestration, scenarios and the paper's study.

pub mod results;
