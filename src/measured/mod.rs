//! Measured data: sample tables and file formats.

pub mod samples;
