//! Export of the head to glTF 2.0: the deformation as a skin and morph targets ([`rig`]) and the
//! .glb writer ([`gltf`]).

pub mod gltf;
pub mod rig;

#[cfg(test)]
mod eval;
