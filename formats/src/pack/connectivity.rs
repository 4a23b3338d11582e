//! The triangle code of pack v2 (`INDX`, SPEC.md §B.5): an edge FIFO and a vertex FIFO in the
//! manner of Giesen's and Stokes' index-buffer codes (the idea behind EXT_meshopt_compression's
//! triangle mode), with every decision range coded instead of packed into bytes, and an
//! index-space parallelogram prediction that makes the vertex order of grid-like meshes free.
//!
//! The writer chooses the triangle order (a greedy walk across the most recently opened edges)
//! and each triangle's rotation; the vertex order is the caller's and is kept. [`EdgeFifo`] is
//! also what the attribute codes replay to find each new vertex's parallelogram.

use alloc::vec;
use alloc::vec::Vec;

use super::range::{BitTree, Coder, Decoder, Encoder, PROB_INIT, UintModel};

/// Entries of the edge FIFO and of the vertex FIFO.
pub const FIFO_LEN: usize = 16;

/// Directed edges of recent triangles, newest first: `(from, to, opposite)`, where `opposite`
/// is the triangle's third vertex. A triangle that comes next across the edge lists it as
/// `to → from`. (A ring buffer: pushing is O(1), removing slot `s` moves the `s` newer entries.)
#[derive(Clone, Debug, Default)]
pub struct EdgeFifo {
    entries: [(u32, u32, u32); FIFO_LEN],
    /// Where the next entry goes; slot `s` is at `head - 1 - s` (mod [`FIFO_LEN`]).
    head: usize,
    len: usize,
}

fn ring(head: usize, s: usize) -> usize {
    (head + 2 * FIFO_LEN - 1 - s) % FIFO_LEN
}

impl EdgeFifo {
    /// The entry in slot `s` (0 the newest).
    pub fn get(&self, s: usize) -> Option<(u32, u32, u32)> {
        (s < self.len).then(|| self.entries[ring(self.head, s)])
    }

    /// Makes `(from, to, opposite)` the newest entry; the oldest falls out when full.
    pub fn push(&mut self, from: u32, to: u32, opposite: u32) {
        self.entries[self.head] = (from, to, opposite);
        self.head = (self.head + 1) % FIFO_LEN;
        self.len = (self.len + 1).min(FIFO_LEN);
    }

    /// Removes slot `s` (the newer entries move down one slot).
    pub fn remove(&mut self, s: usize) {
        if s < self.len {
            for k in (1..=s).rev() {
                self.entries[ring(self.head, k)] = self.entries[ring(self.head, k - 1)];
            }
            self.head = (self.head + FIFO_LEN - 1) % FIFO_LEN;
            self.len -= 1;
        }
    }

    /// The newest slot holding the directed edge `from → to`.
    pub fn find(&self, from: u32, to: u32) -> Option<usize> {
        (0..self.len).find(|&s| {
            let e = self.entries[ring(self.head, s)];
            e.0 == from && e.1 == to
        })
    }

    /// The edges a triangle `(a, b, c)` leaves open after it was coded: `b → c` and `c → a` if
    /// it came across `a → b` (a *hit*), all three otherwise.
    pub fn push_triangle(&mut self, [a, b, c]: [u32; 3], hit: bool) {
        if !hit {
            self.push(a, b, c);
        }
        self.push(b, c, a);
        self.push(c, a, b);
    }

    /// Replays one triangle of a decoded index buffer (SPEC.md §B.6): if the FIFO holds
    /// `b → a`, the triangle came across that edge; the entry is removed and its opposite
    /// vertex returned. Then the triangle's open edges are pushed.
    pub fn replay(&mut self, t: [u32; 3]) -> Option<u32> {
        let across = self.find(t[1], t[0]).map(|s| {
            let o = self.entries[ring(self.head, s)].2;
            self.remove(s);
            o
        });
        self.push_triangle(t, across.is_some());
        across
    }
}

/// Recent vertices, newest first (a ring buffer like [`EdgeFifo`]'s).
#[derive(Clone, Debug, Default)]
struct VertexFifo {
    v: [u32; FIFO_LEN],
    head: usize,
    len: usize,
}

impl VertexFifo {
    fn push(&mut self, x: u32) {
        self.v[self.head] = x;
        self.head = (self.head + 1) % FIFO_LEN;
        self.len = (self.len + 1).min(FIFO_LEN);
    }
    fn get(&self, s: usize) -> Option<u32> {
        (s < self.len).then(|| self.v[ring(self.head, s)])
    }
    fn find(&self, x: u32) -> Option<usize> {
        (0..self.len).find(|&s| self.v[ring(self.head, s)] == x)
    }
}

/// How one vertex reference is coded (the probabilities of one kind of reference).
#[derive(Clone, Debug)]
struct RefModel {
    predicted: u16,
    next: u16,
    in_fifo: u16,
    slot: BitTree<15>,
    explicit: UintModel,
}

impl Default for RefModel {
    fn default() -> Self {
        RefModel {
            predicted: PROB_INIT,
            next: PROB_INIT,
            in_fifo: PROB_INIT,
            slot: BitTree::default(),
            explicit: UintModel::default(),
        }
    }
}

/// The adaptive models of one `INDX` stream (shared by all its sub-meshes).
#[derive(Clone, Debug)]
pub struct IndexModels {
    hit: [u16; 2],
    slot: BitTree<15>,
    third: RefModel,
    corner: RefModel,
    previous_hit: usize,
}

impl Default for IndexModels {
    fn default() -> Self {
        IndexModels {
            hit: [PROB_INIT; 2],
            slot: BitTree::default(),
            third: RefModel::default(),
            corner: RefModel::default(),
            previous_hit: 0,
        }
    }
}

/// The state of one sub-mesh: its vertex range, the FIFOs and `next`, one past the largest
/// vertex referenced so far.
struct SubMeshState {
    first: u64,
    end: u64,
    next: u64,
    edges: EdgeFifo,
    recent: VertexFifo,
}

/// What went wrong in a stream: a description, the offending value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StreamError {
    /// What is wrong.
    pub what: &'static str,
    /// The offending value.
    pub value: u64,
}

impl StreamError {
    /// `Err(what)` at the decoder's byte position when it has read past the end of its stream
    /// (the range decoder pads with zeros, so a short stream decodes without failing).
    #[inline]
    pub(crate) fn if_overrun(d: &Decoder<'_>, what: &'static str) -> Result<(), StreamError> {
        if d.overrun() {
            return Err(StreamError {
                what,
                value: d.position() as u64,
            });
        }
        Ok(())
    }
}

impl SubMeshState {
    fn new(first: u32, count: u32) -> Self {
        SubMeshState {
            first: first as u64,
            end: first as u64 + count as u64,
            next: first as u64,
            edges: EdgeFifo::default(),
            recent: VertexFifo::default(),
        }
    }

    fn in_range(&self, x: i64) -> bool {
        x >= self.first as i64 && (x as u64) < self.end
    }

    /// Codes vertex `x` (ignored by the decoder) with model `m`; `pred` is the index-space
    /// parallelogram prediction when there is one inside the sub-mesh.
    fn code_ref<C: Coder>(
        &mut self,
        c: &mut C,
        m: &mut RefModel,
        pred: Option<u32>,
        x: u32,
    ) -> Result<u32, StreamError> {
        let x = self.code_ref_value(c, m, pred, x)?;
        self.next = self.next.max(x as u64 + 1);
        Ok(x)
    }

    fn code_ref_value<C: Coder>(
        &mut self,
        c: &mut C,
        m: &mut RefModel,
        pred: Option<u32>,
        x: u32,
    ) -> Result<u32, StreamError> {
        if let Some(p) = pred
            && c.bit(&mut m.predicted, (x != p) as u32) == 0
        {
            self.recent.push(p);
            return Ok(p);
        }
        // `next` is < end unless the sub-mesh's vertices are all used; then the flag is 0.
        let next_ok = self.next < self.end;
        if next_ok && c.bit(&mut m.next, (x as u64 != self.next) as u32) == 0 {
            let v = self.next as u32;
            self.recent.push(v);
            return Ok(v);
        }
        let slot = self.recent.find(x);
        if c.bit(&mut m.in_fifo, slot.is_none() as u32) == 0 {
            let s = m.slot.code(c, slot.unwrap_or(0) as u32) as usize;
            return self.recent.get(s).ok_or(StreamError {
                what: "vertex reference to an empty FIFO slot",
                value: s as u64,
            });
        }
        let base = self.next as i64;
        let d = m.explicit.code_signed(c, x as i64 - base);
        let v = base.checked_add(d).filter(|&v| self.in_range(v));
        match v {
            Some(v) => {
                self.recent.push(v as u32);
                Ok(v as u32)
            }
            None => Err(StreamError {
                what: "vertex index outside its sub-mesh",
                value: base.wrapping_add(d) as u64,
            }),
        }
    }

    /// The index-space parallelogram `a + b - opposite`, if inside the sub-mesh.
    fn parallelogram(&self, a: u32, b: u32, opposite: u32) -> Option<u32> {
        let p = a as i64 + b as i64 - opposite as i64;
        self.in_range(p).then_some(p as u32)
    }
}

/// Directed edges of a sub-mesh's triangles, sorted, for the walk's "which triangle is across
/// this edge" look-ups.
struct EdgeIndex {
    edges: Vec<(u32, u32, u32)>,
}

impl EdgeIndex {
    fn new(tris: &[[u32; 3]]) -> Self {
        let mut edges = Vec::with_capacity(3 * tris.len());
        for (t, v) in tris.iter().enumerate() {
            for k in 0..3 {
                edges.push((v[k], v[(k + 1) % 3], t as u32));
            }
        }
        edges.sort_unstable();
        EdgeIndex { edges }
    }

    /// The first (lowest-numbered) unvisited triangle containing the directed edge `from → to`.
    fn first_unvisited(&self, from: u32, to: u32, visited: &[bool]) -> Option<usize> {
        let start = self.edges.partition_point(|e| (e.0, e.1) < (from, to));
        self.edges[start..]
            .iter()
            .take_while(|e| e.0 == from && e.1 == to)
            .map(|e| e.2 as usize)
            .find(|&t| !visited[t])
    }
}

/// Encodes the triangles of one sub-mesh (vertices `first..first + count`, every index already
/// validated to lie there) and returns them in the order and rotation the stream gives them.
///
/// The walk (SPEC.md §B.5, "Writer rule"): the next triangle is the first not yet coded across
/// the newest edge FIFO entry that has one (the lowest-numbered such triangle, rotated so that
/// the shared edge comes first); when no entry has one, the first triangle not yet coded, as
/// given. Cost: O(T log T) for T triangles.
pub fn encode_submesh(
    e: &mut Encoder,
    m: &mut IndexModels,
    first: u32,
    count: u32,
    indices: &[u32],
) -> Vec<[u32; 3]> {
    let tris: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let index = EdgeIndex::new(&tris);
    let mut visited = vec![false; tris.len()];
    let mut seed = 0usize;
    let mut st = SubMeshState::new(first, count);
    let mut out = Vec::with_capacity(tris.len());
    for _ in 0..tris.len() {
        let mut across = None;
        for s in 0..st.edges.len {
            let (f, t, _) = st.edges.entries[ring(st.edges.head, s)];
            if let Some(k) = index.first_unvisited(t, f, &visited) {
                across = Some((s, k));
                break;
            }
        }
        let tri = match across {
            Some((s, k)) => {
                let (f, t, _) = st.edges.entries[ring(st.edges.head, s)];
                let v = tris[k];
                // The rotation that starts with t → f (the first one, for degenerate triangles).
                let r = (0..3)
                    .find(|&r| v[r] == t && v[(r + 1) % 3] == f)
                    .unwrap_or(0);
                visited[k] = true;
                [v[r], v[(r + 1) % 3], v[(r + 2) % 3]]
            }
            None => {
                while visited[seed] {
                    seed += 1;
                }
                visited[seed] = true;
                tris[seed]
            }
        };
        // The coder finds the same slot: no newer entry has an uncoded triangle across it.
        let coded = code_triangle(e, m, &mut st, across.map(|a| a.0), tri);
        debug_assert_eq!(coded, Ok(tri));
        out.push(tri);
    }
    out
}

/// Codes one triangle: the edge FIFO slot it comes across (or a miss), then the vertices not
/// given by the edge. Returns the triangle (decoded on the decoder side).
fn code_triangle<C: Coder>(
    c: &mut C,
    m: &mut IndexModels,
    st: &mut SubMeshState,
    slot: Option<usize>,
    tri: [u32; 3],
) -> Result<[u32; 3], StreamError> {
    let hit = c.bit(&mut m.hit[m.previous_hit], slot.is_none() as u32) == 0;
    m.previous_hit = hit as usize;
    let out = if hit {
        let s = m.slot.code(c, slot.unwrap_or(0) as u32) as usize;
        let (f, t, o) = st.edges.get(s).ok_or(StreamError {
            what: "triangle across an empty edge FIFO slot",
            value: s as u64,
        })?;
        st.edges.remove(s);
        let (a, b) = (t, f);
        let pred = st.parallelogram(a, b, o);
        let third = st.code_ref(c, &mut m.third, pred, tri[2])?;
        [a, b, third]
    } else {
        let a = st.code_ref(c, &mut m.corner, None, tri[0])?;
        let b = st.code_ref(c, &mut m.corner, None, tri[1])?;
        let third = st.code_ref(c, &mut m.corner, None, tri[2])?;
        [a, b, third]
    };
    st.edges.push_triangle(out, hit);
    Ok(out)
}

/// Decodes the `out.len() / 3` triangles of one sub-mesh (vertices `first..first + count`) into
/// `out`, checking every index against the sub-mesh as it is decoded.
pub fn decode_submesh(
    d: &mut Decoder<'_>,
    m: &mut IndexModels,
    first: u32,
    count: u32,
    out: &mut [u32],
) -> Result<(), StreamError> {
    let mut st = SubMeshState::new(first, count);
    for t in out.chunks_exact_mut(3) {
        let tri = code_triangle(d, m, &mut st, None, [0; 3])?;
        t.copy_from_slice(&tri);
        StreamError::if_overrun(d, "index stream ends early")?;
    }
    Ok(())
}

/// A `w × h` vertex grid in row-major order, two counter-clockwise triangles per quad (tests).
#[cfg(test)]
pub(crate) fn grid(w: u32, h: u32) -> Vec<u32> {
    let mut idx = Vec::new();
    for j in 0..h - 1 {
        for i in 0..w - 1 {
            let a = j * w + i;
            let (b, c, d) = (a + 1, a + w, a + w + 1);
            idx.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    idx
}

/// [`grid`] in the order and rotation the writer's walk gives it (tests).
#[cfg(test)]
pub(crate) fn walked_grid(w: u32, h: u32) -> Vec<u32> {
    let mut e = Encoder::new();
    let mut m = IndexModels::default();
    let tris = encode_submesh(&mut e, &mut m, 0, w * h, &grid(w, h));
    tris.iter().flatten().copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(first: u32, count: u32, idx: &[u32]) -> (Vec<u32>, usize) {
        let mut e = Encoder::new();
        let mut m = IndexModels::default();
        let order = encode_submesh(&mut e, &mut m, first, count, idx);
        let bytes = e.finish();
        let mut d = Decoder::new(&bytes);
        let mut m = IndexModels::default();
        let mut out = vec![0u32; idx.len()];
        decode_submesh(&mut d, &mut m, first, count, &mut out).unwrap();
        assert!(d.exhausted_exactly());
        let flat: Vec<u32> = order.iter().flatten().copied().collect();
        assert_eq!(out, flat);
        (out, bytes.len())
    }

    use super::super::model::canonical_triangles as canonical;

    #[test]
    fn a_grid_codes_to_a_few_bits_per_triangle_and_keeps_every_triangle() {
        let idx = grid(101, 80);
        let (out, len) = round_trip(0, 101 * 80, &idx);
        assert_eq!(canonical(&out), canonical(&idx));
        let bits = 8.0 * len as f64 / (idx.len() / 3) as f64;
        assert!(bits < 1.5, "{bits} bits per triangle");
    }

    #[test]
    fn the_walk_is_idempotent() {
        let idx = grid(23, 17);
        let (once, _) = round_trip(0, 23 * 17, &idx);
        let (twice, _) = round_trip(0, 23 * 17, &once);
        assert_eq!(once, twice);
    }

    #[test]
    fn shuffled_degenerate_and_offset_triangles_round_trip() {
        // A shuffled grid, some degenerate and duplicated triangles, a sub-mesh at an offset.
        let mut idx = grid(15, 9);
        let n = idx.len() / 3;
        let mut s = 99u64;
        for i in (1..n).rev() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            let j = (s >> 33) as usize % (i + 1);
            for k in 0..3 {
                idx.swap(3 * i + k, 3 * j + k);
            }
        }
        idx.extend_from_slice(&[3, 3, 4, 7, 7, 7, 0, 1, 16, 0, 1, 16, 134, 0, 5]);
        let shifted: Vec<u32> = idx.iter().map(|i| i + 1000).collect();
        let (out, _) = round_trip(1000, 135, &shifted);
        assert_eq!(canonical(&out), canonical(&shifted));
        let (again, _) = round_trip(1000, 135, &out);
        assert_eq!(again, out);
    }

    #[test]
    fn hostile_streams_are_errors_not_panics() {
        let mut errors = 0;
        for len in 0..200usize {
            let bytes = super::super::range::noise(5 + len as u64, len);
            let mut d = Decoder::new(&bytes);
            let mut m = IndexModels::default();
            let mut out = vec![0u32; 300];
            if decode_submesh(&mut d, &mut m, 10, 20, &mut out).is_err() {
                errors += 1;
            } else {
                assert!(out.iter().all(|&i| (10..30).contains(&i)));
            }
        }
        assert!(errors > 100);
    }

    #[test]
    fn the_fifo_replay_finds_the_coded_edges() {
        let idx = grid(12, 12);
        let (out, _) = round_trip(0, 144, &idx);
        let mut f = EdgeFifo::default();
        let hits = out
            .chunks_exact(3)
            .filter(|t| f.replay([t[0], t[1], t[2]]).is_some())
            .count();
        assert!(hits * 10 > 9 * (out.len() / 3), "{hits}");
    }
}
