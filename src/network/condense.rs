//! Per-roller condensation of the thread network into interface laws for the dynamic model.
