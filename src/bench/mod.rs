//! `cpsloop bench` library side (being built).
