//! Exosuit hardware: cables between straps, device controllers, actuator allocation.
