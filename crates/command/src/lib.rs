//! Muscle command generation: tracking inverse dynamics, static optimisation, activation-dynamics inversion.
