//! A small glTF 2.0 binary (.glb) writer: the container framing, and the static head as one node
//! and one mesh per part.

use serde_json::{Value, json};

use super::Head;

/// `glTF` magic, little-endian.
const MAGIC: u32 = 0x4654_6C67;
/// Chunk type `JSON`.
const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type `BIN\0`.
const CHUNK_BIN: u32 = 0x004E_4942;

/// Frames a glTF document and its binary buffer as a .glb file.
///
/// `json` is the glTF JSON document; when `bin` is not empty it must declare `buffers[0]` without a
/// `uri` and with `byteLength` = `bin.len()`. The JSON chunk is padded with spaces and the BIN
/// chunk with zeros to 4-byte boundaries, as the specification requires; an empty `bin` writes no
/// BIN chunk. The output is a deterministic function of the inputs.
pub fn write_glb_container(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = json.to_string().into_bytes();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let bin_padded = bin.len().div_ceil(4) * 4;
    let mut total = 12 + 8 + text.len();
    if !bin.is_empty() {
        total += 8 + bin_padded;
    }
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&text);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin_padded as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(bin);
        out.resize(total, 0);
    }
    out
}

/// glTF component types and targets used here.
const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Accumulates the binary buffer, its views and accessors.
struct BinBuilder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl BinBuilder {
    /// Adds a 4-byte aligned buffer view holding `bytes`; returns its index.
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": bytes.len(),
            "target": target,
        }));
        self.views.len() - 1
    }

    /// Adds an accessor; returns its index.
    fn accessor(&mut self, accessor: Value) -> usize {
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn vec3(&mut self, data: &[[f32; 3]], bounds: bool) -> usize {
        let mut bytes = Vec::with_capacity(data.len() * 12);
        for v in data {
            for c in v {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        let view = self.view(&bytes, ARRAY_BUFFER);
        let mut acc = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": "VEC3",
        });
        if bounds {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for v in data {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            acc["min"] = json!(lo.map(f64::from));
            acc["max"] = json!(hi.map(f64::from));
        }
        self.accessor(acc)
    }
}

/// Writes the head as a .glb: one node and one mesh per part, named after the part, each with
/// POSITION (with min/max), NORMAL, COLOR_0 (normalised bytes) and indices (16-bit when the part
/// has fewer than 65 536 vertices, 32-bit otherwise), and one material per part.
pub fn write_glb(head: &Head) -> Vec<u8> {
    let mut b = BinBuilder {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    let mut materials = Vec::new();
    for (i, part) in head.parts.iter().enumerate() {
        let m = &part.mesh;
        let pos = b.vec3(&m.positions, true);
        let nrm = b.vec3(&m.normals, false);
        let colors: Vec<u8> = m.colors.iter().flatten().copied().collect();
        let cview = b.view(&colors, ARRAY_BUFFER);
        let col = b.accessor(json!({
            "bufferView": cview,
            "componentType": UNSIGNED_BYTE,
            "normalized": true,
            "count": m.colors.len(),
            "type": "VEC4",
        }));
        let small = m.positions.len() <= usize::from(u16::MAX);
        let mut ibytes = Vec::new();
        for &i in m.triangles.iter().flatten() {
            if small {
                ibytes.extend_from_slice(&(i as u16).to_le_bytes());
            } else {
                ibytes.extend_from_slice(&i.to_le_bytes());
            }
        }
        let iview = b.view(&ibytes, ELEMENT_ARRAY_BUFFER);
        let (ilo, ihi) = m
            .triangles
            .iter()
            .flatten()
            .fold((u32::MAX, 0), |(lo, hi), &i| (lo.min(i), hi.max(i)));
        let idx = b.accessor(json!({
            "bufferView": iview,
            "componentType": if small { UNSIGNED_SHORT } else { UNSIGNED_INT },
            "count": m.triangles.len() * 3,
            "type": "SCALAR",
            "min": [ilo],
            "max": [ihi],
        }));
        let roughness = match part.name {
            "skin" => 0.6,
            "tongue" => 0.45,
            "eye_left" | "eye_right" => 0.15,
            _ => 0.3,
        };
        let c = part.base_color;
        materials.push(json!({
            "name": part.name,
            "pbrMetallicRoughness": {
                "baseColorFactor": [f64::from(c[0]), f64::from(c[1]), f64::from(c[2]), 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": roughness,
            },
        }));
        meshes.push(json!({
            "name": part.name,
            "primitives": [{
                "attributes": {"POSITION": pos, "NORMAL": nrm, "COLOR_0": col},
                "indices": idx,
                "material": i,
                "mode": 4,
            }],
        }));
        nodes.push(json!({"name": part.name, "mesh": i}));
    }
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    let node_ids: Vec<usize> = (0..nodes.len()).collect();
    let doc = json!({
        "asset": {"version": "2.0", "generator": "visema-headgen"},
        "scene": 0,
        "scenes": [{"name": "reference_head", "nodes": node_ids}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    write_glb_container(&doc, &b.bin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn container_is_aligned_and_sized() {
        let doc = json!({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 5}]});
        let out = write_glb_container(&doc, &[1, 2, 3, 4, 5]);
        assert_eq!(&out[0..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes([out[8], out[9], out[10], out[11]]) as usize,
            out.len()
        );
        let jlen = u32::from_le_bytes([out[12], out[13], out[14], out[15]]) as usize;
        assert_eq!(jlen % 4, 0);
        let text = std::str::from_utf8(&out[20..20 + jlen]).unwrap();
        let back: Value = serde_json::from_str(text.trim_end()).unwrap();
        assert_eq!(back, doc);
        let at = 20 + jlen;
        let blen = u32::from_le_bytes([out[at], out[at + 1], out[at + 2], out[at + 3]]) as usize;
        assert_eq!(blen, 8);
        assert_eq!(&out[at + 4..at + 8], b"BIN\0");
        assert_eq!(&out[at + 8..], &[1, 2, 3, 4, 5, 0, 0, 0]);
    }

    #[test]
    fn empty_bin_writes_no_bin_chunk() {
        let doc = json!({"asset": {"version": "2.0"}});
        let out = write_glb_container(&doc, &[]);
        let jlen = u32::from_le_bytes([out[12], out[13], out[14], out[15]]) as usize;
        assert_eq!(out.len(), 20 + jlen);
    }
}
