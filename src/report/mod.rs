//! `cpsloop report` library side (being built).
