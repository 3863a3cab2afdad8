//! Typed ids of model elements.
