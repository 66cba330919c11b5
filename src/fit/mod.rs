//! Fitting (placeholder).
