//! The reference head generator (in progress).
