//! Wavefront OBJ output of the head: one object (`o`) per part, positions and normals in metres
//! (mesh frame), faces `v//vn` with 1-based indices.

use std::fmt::Write;

use super::Head;

/// The head as OBJ text. Deterministic (fixed 7-decimal formatting: 0.1 micrometre).
pub fn write_obj(head: &Head) -> String {
    let mut s = String::new();
    // Writing into a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(
        s,
        "# visema reference head (visema-headgen); metres, +Y up, facing +Z"
    );
    let mut base = 1usize;
    for part in &head.parts {
        let m = &part.mesh;
        let _ = writeln!(s, "o {}", part.name);
        for p in &m.positions {
            let _ = writeln!(s, "v {:.7} {:.7} {:.7}", p[0], p[1], p[2]);
        }
        for n in &m.normals {
            let _ = writeln!(s, "vn {:.6} {:.6} {:.6}", n[0], n[1], n[2]);
        }
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| i as usize + base);
            let _ = writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}");
        }
        base += m.positions.len();
    }
    s
}
