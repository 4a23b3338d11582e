//! visema-bake: head mesh in, head pack out.
pub mod headgen;
