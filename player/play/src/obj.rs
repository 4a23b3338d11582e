//! Wavefront OBJ output of a (deformed) mesh: one object per sub-mesh, positions and normals in
//! the mesh frame and units, with fixed-precision numbers (deterministic text).

use std::fmt::Write;

use visema_formats::pack::HeadPack;

/// The mesh with the given positions and normals (mesh frame) as OBJ text. Triangles whose
/// indices fall outside the vertex list are left out. Cost: O(vertices + triangles).
pub fn write(pack: &HeadPack, positions: &[[f32; 3]], normals: &[[f32; 3]]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# visema-play {}: deformed head, mesh frame, mesh units",
        env!("CARGO_PKG_VERSION")
    );
    for p in positions {
        let _ = writeln!(s, "v {} {} {}", num(p[0]), num(p[1]), num(p[2]));
    }
    for n in normals {
        let _ = writeln!(s, "vn {} {} {}", num(n[0]), num(n[1]), num(n[2]));
    }
    let nv = positions.len().min(normals.len());
    let face = |s: &mut String, tri: &[u32]| {
        if tri.iter().all(|&i| (i as usize) < nv) {
            let (a, b, c) = (tri[0] + 1, tri[1] + 1, tri[2] + 1);
            let _ = writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}");
        }
    };
    if pack.mesh.submeshes.is_empty() {
        for t in pack.mesh.indices.chunks_exact(3) {
            face(&mut s, t);
        }
    }
    for sm in &pack.mesh.submeshes {
        let name: String = sm
            .name
            .chars()
            .map(|c| if c.is_whitespace() { '_' } else { c })
            .collect();
        let _ = writeln!(
            s,
            "o {}",
            if name.is_empty() {
                sm.role.name().to_string()
            } else {
                name
            }
        );
        let a = (sm.first_index as usize).min(pack.mesh.indices.len());
        let b = a
            .saturating_add(sm.index_count as usize)
            .min(pack.mesh.indices.len());
        for t in pack.mesh.indices[a..b].chunks_exact(3) {
            face(&mut s, t);
        }
    }
    s
}

/// Up to 7 decimals, trailing zeros removed.
fn num(v: f32) -> String {
    let s = format!("{v:.7}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[cfg(test)]
mod tests {
    #[test]
    fn objects_vertices_and_faces() {
        let pack = crate::testmesh::sphere_head(4);
        let s = super::write(&pack, &pack.mesh.positions, &pack.mesh.normals);
        assert_eq!(
            s.lines().filter(|l| l.starts_with("v ")).count(),
            pack.mesh.positions.len()
        );
        assert_eq!(
            s.lines().filter(|l| l.starts_with("f ")).count(),
            pack.mesh.indices.len() / 3
        );
        assert!(s.contains("\no face\n") && s.contains("\no teeth_lower\n"));
        assert_eq!(super::num(-0.00000001), "0");
        assert_eq!(super::num(1.5), "1.5");
    }
}
