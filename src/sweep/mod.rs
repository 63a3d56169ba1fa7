//! `cpsloop sweep` library side (being built).
