//! Closed-loop orchestration, scenarios and the paper's study.
