//! Head pack v1: see `formats/SPEC.md` for the bytes.

mod model;
pub use model::*;
