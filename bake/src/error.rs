//! The bake's typed errors. Every variant names the file it is about, so that the CLI can print
//! the error as one line.

use thiserror::Error;

/// Why a bake failed. `Display` gives one line that starts with the file name.
#[derive(Debug, Error)]
pub enum BakeError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read: {source}")]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The mesh file's extension is not `.glb`, `.gltf` or `.obj`.
    #[error("{file}: unsupported mesh extension {ext:?} (expected .glb, .gltf or .obj)")]
    UnsupportedExtension { file: String, ext: String },
    /// The glTF (JSON, binary container, buffers or accessors) is malformed.
    #[error("{file}: corrupt glTF: {reason}")]
    CorruptGltf { file: String, reason: String },
    /// The OBJ text is malformed (with the line where tobj or the bake stopped, when known).
    #[error("{file}: corrupt OBJ: {reason}")]
    CorruptObj { file: String, reason: String },
    /// The file holds no triangle at all.
    #[error("{file}: no triangles in the mesh")]
    NoTriangles { file: String },
    /// A vertex coordinate is NaN or infinite.
    #[error("{file}: vertex {vertex} of part {part:?} has a NaN or infinite coordinate")]
    NonFinite {
        file: String,
        part: String,
        vertex: usize,
    },
    /// The head is flat, a point, or has no usable face.
    #[error("{file}: degenerate head: {reason}")]
    Degenerate { file: String, reason: String },
    /// Counts beyond what a head pack can hold or what makes sense for a head.
    #[error("{file}: absurd size: {reason}")]
    TooLarge { file: String, reason: String },
    /// The landmarks file is unreadable or malformed.
    #[error("{file}: bad landmarks file: {reason}")]
    LandmarksFile { file: String, reason: String },
    /// One landmark is missing, off the mesh, in an impossible place, or could not be detected.
    #[error("{file}: landmark {name}: {reason}")]
    Landmark {
        file: String,
        name: &'static str,
        reason: String,
    },
    /// The mouth (the line where the lips meet) could not be found.
    #[error("{file}: no mouth found: {reason}")]
    NoMouth { file: String, reason: String },
    /// A command-line or API option does not make sense for this mesh.
    #[error("{file}: {reason}")]
    Option { file: String, reason: String },
    /// The pack could not be encoded.
    #[error("{file}: cannot encode the head pack: {reason}")]
    Pack { file: String, reason: String },
    /// An output could not be written.
    #[error("{file}: cannot write: {source}")]
    Write {
        file: String,
        #[source]
        source: std::io::Error,
    },
}
