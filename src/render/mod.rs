//! Rendering: spheres, plots and reports (placeholder).
