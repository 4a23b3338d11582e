// visema.mjs: the visema runtime for JavaScript (browsers and Node), a thin layer over the C ABI
// of its wasm32 build (include/visema.h documents every call). Types: visema.d.ts.
//
//   import { Visema, readTranscript } from "./visema.mjs";
//   const v = await Visema.load(packBytes);                 // ./visema.wasm next to this file
//   for (const p of (await readTranscript(bytes, "a.TextGrid")).phones) v.push(p.phone, p.start, p.end);
//   v.finish();
//   const pos = v.restPositions(), nrm = v.restNormals();   // the caller's buffers, once
//   const pose = v.poseAt(t);                               // or { needsUntil } while phones are missing
//   if (!("needsUntil" in pose)) v.deform(pos, nrm);        // rewrites the rig's vertex range
//
// Times are seconds, poses millimetres in the head frame (x right, y forward, z up), vertex
// buffers the pack's mesh frame and unit. The transcription readers are a second wasm module
// (./visema-readers.wasm), fetched the first time readTranscript is called, so a page that only
// plays does not download them.

const OK = 0;
const NOT_YET = 1;
const NONE = 2;

/** Pose floats (VISEMA_POSE_FLOATS), rig floats per vertex, head floats, mouth floats. */
const POSE_FLOATS = 24;
const RIG_FLOATS = 5;
const HEAD_FLOATS = 29;

const ALPHABETS = ["ipa", "xsampa", "espeak", "arpabet"];
const WARNING_KINDS = { 1: "unknown-phone", 2: "zero-duration", 3: "unknown-label" };
const LOAD_IF_PACK_HAS_NONE = 1;
const LOAD_STRICT = 2;
const LOAD_HERMITE = 4;
const READ_STRICT = 1;

/** Layouts of the C structs on wasm32 (4-byte pointers and size_t). */
const ERROR_INFO = { size: 296, code: 0, line: 4, column: 8, kind: 12, offset: 16, section: 24, message: 40 };
const SCRATCH_BYTES = 512;

/** An error of the runtime: `code` is the C status (VISEMA_ERR_*). */
export class VisemaError extends Error {
  constructor(message, code) {
    super(message);
    this.name = "VisemaError";
    this.code = code;
  }
}

/** A head pack the reader refused: where (`section`, `sectionKind`, byte `offset`) and what. */
export class VisemaPackError extends VisemaError {
  constructor(message, code, section, sectionKind, offset) {
    super(message, code);
    this.name = "VisemaPackError";
    this.section = section;
    this.sectionKind = sectionKind;
    this.offset = offset;
  }
}

/** A transcription the readers refused: `line` and `column` (1-based; 0 when none). */
export class VisemaTranscriptError extends VisemaError {
  constructor(message, code, line, column) {
    super(message, code);
    this.name = "VisemaTranscriptError";
    this.line = line;
    this.column = column;
  }
}

/** A phone the stream refused (bad or overlapping times, after finish, unknown when strict). */
export class VisemaPhoneError extends VisemaError {
  constructor(message, code) {
    super(message, code);
    this.name = "VisemaPhoneError";
  }
}

const utf8 = new TextEncoder();
const text = new TextDecoder("utf-8");

/** One instantiated wasm module and views of its memory, made again whenever it grows. */
class Wasm {
  constructor(instance) {
    this.x = instance.exports;
    this.buffer = null;
    this.scratch = this.x.visema_alloc(SCRATCH_BYTES);
    if (this.scratch === 0) throw new VisemaError("visema: the wasm module has no memory for its scratch area", -1);
  }

  /** The memory views, recreated after the memory grew (the old ones are then detached). */
  views() {
    const b = this.x.memory.buffer;
    if (b !== this.buffer) {
      this.buffer = b;
      this.u8 = new Uint8Array(b);
      this.f32 = new Float32Array(b);
      this.u32 = new Uint32Array(b);
      this.dv = new DataView(b);
    }
    return this;
  }

  /** Copies bytes into the module's memory: the pointer (free with `free(ptr, len)`). */
  put(bytes) {
    if (bytes.length === 0) return 0;
    const p = this.x.visema_alloc(bytes.length);
    if (p === 0) throw new VisemaError(`visema: out of wasm memory for ${bytes.length} bytes`, -1);
    this.views().u8.set(bytes, p);
    return p;
  }

  free(p, len) {
    if (p !== 0) this.x.visema_free(p, len);
  }

  /** Runs `fn(ptr, len)` with `bytes` in the module's memory, freeing them afterwards. */
  with(bytes, fn) {
    const p = this.put(bytes);
    try {
      return fn(p, bytes.length);
    } finally {
      this.free(p, bytes.length);
    }
  }

  /**
   * Runs `fn(options, err)` with an options struct of 32-bit little-endian `words` at the
   * scratch area and a fresh VisemaErrorInfo at `err` (freed afterwards). A negative word is
   * written as its two's complement, as the C struct's signed fields hold it.
   */
  withOptions(words, fn) {
    const o = this.scratch;
    const err = this.x.visema_alloc(ERROR_INFO.size);
    try {
      const dv = this.views().dv;
      words.forEach((w, i) => dv.setUint32(o + 4 * i, w, true));
      return fn(o, err);
    } finally {
      this.free(err, ERROR_INFO.size);
    }
  }

  string(p, len) {
    return p === 0 ? "" : text.decode(this.views().u8.subarray(p, p + len));
  }

  cString(p, max) {
    const u8 = this.views().u8;
    let end = p;
    while (end < p + max && u8[end] !== 0) end++;
    return text.decode(u8.subarray(p, end));
  }

  /** The VisemaErrorInfo at `p` as a typed error. */
  error(p, what) {
    const v = this.views();
    const code = v.dv.getInt32(p + ERROR_INFO.code, true);
    const message = this.cString(p + ERROR_INFO.message, 256);
    const section = this.cString(p + ERROR_INFO.section, 16);
    const offset = v.dv.getBigUint64(p + ERROR_INFO.offset, true);
    if (offset !== 0xffffffffffffffffn) {
      const kind = this.cString(p + ERROR_INFO.kind, 4);
      const n = Number(offset);
      return new VisemaPackError(`${what}: ${section} at byte ${n}: ${message}`, code, section, kind, n);
    }
    const line = v.dv.getUint32(p + ERROR_INFO.line, true);
    if (line !== 0 || code === -8) {
      const column = v.dv.getUint32(p + ERROR_INFO.column, true);
      return new VisemaTranscriptError(message, code, line, column);
    }
    return new VisemaError(`${what}: ${message}`, code);
  }

  /** The static message of a status code. */
  status(code) {
    const len = this.scratch;
    const p = this.x.visema_error_message(code, len);
    return this.string(p, this.views().u32[len >> 2]);
  }
}

const modules = new Map();

/** A wasm module from a URL, path, bytes, Response or WebAssembly.Module (each source once). */
async function instantiate(source) {
  if (modules.has(source)) return modules.get(source);
  const made = (async () => {
    let s = source;
    if (typeof s === "string" || s instanceof URL) {
      const url = new URL(s, typeof document !== "undefined" ? document.baseURI : import.meta.url);
      if (url.protocol === "file:") {
        const { readFile } = await import("node:fs/promises");
        s = await readFile(url);
      } else {
        const r = await fetch(url);
        if (!r.ok) throw new VisemaError(`visema: ${url}: HTTP ${r.status}`, -1);
        s = r;
      }
    }
    let instance;
    if (s instanceof WebAssembly.Module) {
      instance = await WebAssembly.instantiate(s, {});
    } else if (typeof Response !== "undefined" && s instanceof Response) {
      const bytes = new Uint8Array(await s.arrayBuffer());
      ({ instance } = await WebAssembly.instantiate(bytes, {}));
    } else {
      ({ instance } = await WebAssembly.instantiate(s, {}));
    }
    return new Wasm(instance);
  })();
  modules.set(source, made);
  try {
    return await made;
  } catch (e) {
    modules.delete(source);
    throw e;
  }
}

const RUNTIME = new URL("./visema.wasm", import.meta.url);
const READERS = new URL("./visema-readers.wasm", import.meta.url);

/** The version of the runtime module, "major.minor.patch". */
export async function version(wasm = RUNTIME) {
  const v = (await instantiate(wasm)).x.visema_version();
  return `${v >>> 16}.${(v >>> 8) & 255}.${v & 255}`;
}

/** A head pack playing one phone stream at a time: the handle of the C API. */
export class Visema {
  /**
   * Loads a head pack. Options: `wasm` (the runtime module: URL, path, bytes or
   * WebAssembly.Module; default ./visema.wasm next to this file), `language` (a built-in
   * table: "pt-BR", "en-US"), `table` (a language table's binary bytes), `ifPackHasNone`
   * (use them only when the pack carries no table), `strict`, `interp` ("damped" default, or
   * "hermite"). Throws VisemaPackError (section and offset) for a bad pack.
   */
  static async load(packBytes, options = {}) {
    const m = await instantiate(options.wasm ?? RUNTIME);
    const lang = utf8.encode(options.language ?? "");
    const table = options.table === undefined ? new Uint8Array(0) : new Uint8Array(options.table.buffer ?? options.table, options.table.byteOffset ?? 0, options.table.byteLength);
    let flags = 0;
    if (options.ifPackHasNone) flags |= LOAD_IF_PACK_HAS_NONE;
    if (options.strict) flags |= LOAD_STRICT;
    if (options.interp === "hermite") flags |= LOAD_HERMITE;
    else if (options.interp !== undefined && options.interp !== "damped")
      throw new VisemaError(`visema: interp is "damped" or "hermite", not ${options.interp}`, -9);
    const bytes = packBytes instanceof Uint8Array ? packBytes : new Uint8Array(packBytes);
    return m.with(bytes, (pp, plen) =>
      m.with(lang, (lp, llen) =>
        m.with(table, (tp, tlen) =>
          m.withOptions([lp, llen, tp, tlen, flags], (o, err) => {
            const h = m.x.visema_open(pp, plen, o, err);
            if (h === 0) throw m.error(err, "visema: cannot load the head pack");
            return new Visema(m, h);
          }),
        ),
      ),
    );
  }

  constructor(m, h) {
    this.m = m;
    this.h = h;
    this.vertexCount = m.x.visema_vertex_count(h);
    this.indexCount = m.x.visema_index_count(h);
    const r = m.scratch;
    m.x.visema_rig_range(h, r);
    const u32 = m.views().u32;
    /** The vertex range deform() rewrites: [first, first + count). */
    this.rigRange = { first: u32[r >> 2], count: u32[(r >> 2) + 1] };
    let len = 0;
    const p = m.x.visema_language(h, r);
    len = m.views().u32[r >> 2];
    /** The name of the language table in use. */
    this.language = m.string(p, len);
  }

  #live() {
    if (this.h === 0) throw new VisemaError("visema: this head was destroyed", -1);
    return this.h;
  }

  /** The runtime module's memory, bytes (shared by every head of the module; for diagnostics). */
  get memoryBytes() {
    return this.m.x.memory.buffer.byteLength;
  }

  /** Frees the handle (the JS object is unusable afterwards). */
  destroy() {
    if (this.h !== 0) this.m.x.visema_destroy(this.h);
    this.h = 0;
  }

  /** The triangle list (a copy). */
  indices() {
    const p = this.m.x.visema_indices(this.#live());
    return this.m.views().u32.slice(p >> 2, (p >> 2) + this.indexCount);
  }

  /** The deformed positions as the runtime holds them (a copy; at load, the rest mesh). */
  restPositions() {
    const p = this.m.x.visema_positions(this.#live());
    return this.m.views().f32.slice(p >> 2, (p >> 2) + 3 * this.vertexCount);
  }

  /** The deformed normals as the runtime holds them (a copy; at load, the rest normals). */
  restNormals() {
    const p = this.m.x.visema_normals(this.#live());
    return this.m.views().f32.slice(p >> 2, (p >> 2) + 3 * this.vertexCount);
  }

  /** Pushes one canonical phone (IPA; "_" or "" a pause) over [start, end] seconds. */
  push(phone, start, end) {
    const h = this.#live();
    const bytes = utf8.encode(phone);
    const r = this.m.with(bytes, (p, len) => this.m.x.visema_push(h, p, len, start, end));
    if (r !== OK) throw new VisemaPhoneError(`visema: phone ${JSON.stringify(phone)} at ${start}-${end} s refused: ${this.m.status(r)}`, r);
  }

  /** No more phones: the tail eases to rest. */
  finish() {
    this.m.x.visema_finish(this.#live());
  }

  /** A new, empty stream on the same head (the next utterance, its own time origin). */
  reset() {
    this.m.x.visema_reset(this.#live());
  }

  /**
   * The pose at `t` seconds, or `{ needsUntil }` when the phones deciding it have not been
   * pushed yet. The pose: `jawDeg`, `jawTyMm`, `jawTzMm`, `upper`, `lower`, `corner` (head
   * frame, mm), `fiducials` (P1..P4), `apertureMm`, and `floats` (the 24 floats of
   * visema_pose). It is kept for the next deform().
   */
  poseAt(t) {
    const h = this.#live();
    const r = this.m.x.visema_pose_at(h, t);
    if (r === NOT_YET) return { needsUntil: this.m.x.visema_needs_until(h) };
    if (r !== OK) throw new VisemaError(`visema: pose_at: ${this.m.status(r)}`, r);
    const p = this.m.x.visema_pose(h) >> 2;
    const f = this.m.views().f32.slice(p, p + POSE_FLOATS);
    return {
      jawDeg: f[0],
      jawTyMm: f[1],
      jawTzMm: f[2],
      upper: [f[3], f[4], f[5]],
      lower: [f[6], f[7], f[8]],
      corner: [f[9], f[10], f[11]],
      fiducials: [0, 1, 2, 3].map((k) => [f[12 + 3 * k], f[13 + 3 * k], f[14 + 3 * k]]),
      apertureMm: this.m.x.visema_aperture(h),
      floats: f,
    };
  }

  /**
   * Deforms the mesh for the last pose into the caller's Float32Arrays (3 floats per vertex,
   * initialised once from restPositions()/restNormals()): the vertices of `rigRange` are
   * rewritten, the others never change. Returns `rigRange`, what to upload.
   */
  deform(positions, normals) {
    const h = this.#live();
    const n = 3 * this.vertexCount;
    if (positions.length !== n || normals.length !== n)
      throw new VisemaError(`visema: deform needs buffers of ${n} floats, got ${positions.length} and ${normals.length}`, -7);
    const r = this.m.x.visema_deform(h);
    if (r !== OK) throw new VisemaError(`visema: deform: ${this.m.status(r)}`, r);
    const { first, count } = this.rigRange;
    const v = this.m.views();
    const pp = (this.m.x.visema_positions(h) >> 2) + 3 * first;
    const np = (this.m.x.visema_normals(h) >> 2) + 3 * first;
    positions.set(v.f32.subarray(pp, pp + 3 * count), 3 * first);
    normals.set(v.f32.subarray(np, np + 3 * count), 3 * first);
    return this.rigRange;
  }

  /**
   * The rig for a GPU path: per vertex `upper`, `lower` (movement factors), `corner` (corner
   * blend), `side` (-1 left .. 1 right) and `jaw` (jaw weight), each a Float32Array of
   * vertexCount (zeros where the rig does not move the vertex); `frame` (`rotation`, 9 floats
   * row-major mesh to head; `origin`, mesh units; `mmPerUnit`); the landmarks `p1`..`p4`, `tmj`
   * (head frame, mm), `mouthWidthMm`, `lipPair` and `corners` (vertex indices); `range`.
   */
  rig() {
    const h = this.#live();
    const m = this.m;
    const n = this.vertexCount;
    const len = RIG_FLOATS * n;
    const p = m.x.visema_alloc(4 * len);
    if (p === 0) throw new VisemaError("visema: out of wasm memory for the rig", -1);
    try {
      const r = m.x.visema_rig_attributes(h, p, len);
      if (r !== OK) throw new VisemaError(`visema: rig: ${m.status(r)}`, r);
      const all = m.views().f32.subarray(p >> 2, (p >> 2) + len);
      const out = { upper: new Float32Array(n), lower: new Float32Array(n), corner: new Float32Array(n), side: new Float32Array(n), jaw: new Float32Array(n) };
      const cols = [out.upper, out.lower, out.corner, out.side, out.jaw];
      for (let i = 0; i < n; i++) for (let k = 0; k < RIG_FLOATS; k++) cols[k][i] = all[RIG_FLOATS * i + k];
      m.x.visema_head(h, m.scratch);
      const f = m.views().f32.slice(m.scratch >> 2, (m.scratch >> 2) + HEAD_FLOATS);
      m.x.visema_landmark_vertices(h, m.scratch);
      const lm = m.views().u32.slice(m.scratch >> 2, (m.scratch >> 2) + 4);
      const v3 = (i) => [f[i], f[i + 1], f[i + 2]];
      return {
        ...out,
        frame: { rotation: f.slice(0, 9), origin: v3(9), mmPerUnit: f[12] },
        p1: v3(13),
        p2: v3(16),
        p3: v3(19),
        p4: v3(22),
        tmj: v3(25),
        mouthWidthMm: f[28],
        lipPair: [lm[0], lm[1]],
        corners: [lm[2], lm[3]],
        range: this.rigRange,
      };
    } finally {
      m.free(p, 4 * len);
    }
  }

  /**
   * The ranges of vertices deform() can change from rest, as `[first, count]` pairs in
   * increasing order: what to re-upload each frame (every other vertex keeps its rest value).
   * Runs of moving vertices separated by at most `bridge` unmoved ones are merged (default 31:
   * fewer, larger uploads; 0 gives the exact runs). Call it once, at load.
   */
  changedRanges(bridge = 31) {
    const h = this.#live();
    const m = this.m;
    const n = m.x.visema_changed_ranges(h, bridge >>> 0, 0, 0);
    if (n < 0) throw new VisemaError(`visema: changed ranges: ${m.status(n)}`, n);
    if (n === 0) return [];
    const p = m.x.visema_alloc(8 * n);
    if (p === 0) throw new VisemaError("visema: out of wasm memory for the changed ranges", -1);
    try {
      const got = m.x.visema_changed_ranges(h, bridge >>> 0, p, n);
      if (got !== n) throw new VisemaError(`visema: changed ranges: ${m.status(got)}`, got);
      const u32 = m.views().u32;
      const out = [];
      for (let k = 0; k < n; k++) out.push([u32[(p >> 2) + 2 * k], u32[(p >> 2) + 2 * k + 1]]);
      return out;
    } finally {
      m.free(p, 8 * n);
    }
  }

  /** The sub-meshes: `{ name, role, roleName, firstVertex, vertexCount, firstIndex, indexCount }`. */
  submeshes() {
    const m = this.m;
    return this.#items(m.x.visema_submesh_count, m.x.visema_submesh, (v, s) => {
      const u = v.u32;
      const w = s >> 2;
      return {
        firstVertex: u[w],
        vertexCount: u[w + 1],
        firstIndex: u[w + 2],
        indexCount: u[w + 3],
        role: u[w + 4],
        roleName: m.string(u[w + 5], u[w + 6]),
        name: m.string(u[w + 7], u[w + 8]),
      };
    });
  }

  /** What is said at `t`: `{ phone, viseme, start, end, phoneIndex }` (viseme null while undecided), or null. */
  segmentAt(t) {
    const h = this.#live();
    const m = this.m;
    const s = m.scratch;
    if (m.x.visema_segment_at(h, t, s) !== OK) return null;
    const v = m.views();
    const vp = v.u32[(s + 32) >> 2];
    return {
      phoneIndex: v.dv.getInt32(s, true),
      start: v.dv.getFloat64(s + 8, true),
      end: v.dv.getFloat64(s + 16, true),
      phone: m.string(v.u32[(s + 24) >> 2], v.u32[(s + 28) >> 2]),
      viseme: vp === 0 ? null : m.string(vp, v.u32[(s + 36) >> 2]),
    };
  }

  /** The warnings since the last reset: `{ kind, phoneIndex, start, label }`. */
  warnings() {
    const m = this.m;
    return this.#items(m.x.visema_warning_count, m.x.visema_warning, (v, s) => ({
      kind: WARNING_KINDS[v.dv.getInt32(s, true)] ?? "unknown",
      phoneIndex: v.u32[(s + 4) >> 2],
      start: v.dv.getFloat64(s + 8, true),
      label: m.string(v.u32[(s + 16) >> 2], v.u32[(s + 20) >> 2]),
    }));
  }

  /**
   * The items `get(h, i, s)` writes at the scratch area `s`, each read by `read(views, s)`, for
   * `i` below `count(h)` (stopping at the first the module refuses).
   */
  #items(count, get, read) {
    const h = this.#live();
    const m = this.m;
    const s = m.scratch;
    const out = [];
    for (let i = 0; i < count(h); i++) {
      if (get(h, i, s) !== OK) break;
      out.push(read(m.views(), s));
    }
    return out;
  }
}

/**
 * Reads a transcription file's bytes (TextGrid, HTK .lab/.mlf, .pho, TSV/CSV, the player's
 * JSON, Gentle or MFA JSON; the format from the content and `name`'s extension) and maps its
 * labels onto timed canonical phones, as the desktop command does. Options: `wasm` (the
 * readers module; default ./visema-readers.wasm), `tier`, `item`, `alphabet` ("ipa",
 * "xsampa", "espeak", "arpabet"; detected by default), `strict`. Returns `{ alphabet, phones:
 * [{ phone, start, end, segment }], warnings: [string] }`; throws VisemaTranscriptError.
 */
export async function readTranscript(bytes, name, options = {}) {
  const m = await instantiate(options.wasm ?? READERS);
  const data = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const alphabet = options.alphabet === undefined ? -1 : ALPHABETS.indexOf(options.alphabet);
  if (alphabet < -1 || (options.alphabet !== undefined && alphabet === -1))
    throw new VisemaError(`visema: unknown alphabet ${options.alphabet} (${ALPHABETS.join(", ")})`, -9);
  const tier = utf8.encode(options.tier ?? "");
  const item = utf8.encode(options.item ?? "");
  const nm = utf8.encode(name);
  return m.with(data, (dp, dlen) =>
    m.with(nm, (np, nlen) =>
      m.with(tier, (tp, tlen) =>
        m.with(item, (ip, ilen) =>
          m.withOptions([tp, tlen, ip, ilen, alphabet, options.strict ? READ_STRICT : 0], (o, err) => {
            const t = m.x.visema_transcript_read(dp, dlen, np, nlen, o, err);
            if (t === 0) throw m.error(err, name);
            try {
              const phones = [];
              const n = m.x.visema_transcript_phone_count(t);
              for (let i = 0; i < n; i++) {
                m.x.visema_transcript_phone(t, i, o);
                const v = m.views();
                phones.push({
                  phone: m.string(v.u32[o >> 2], v.u32[(o + 4) >> 2]),
                  start: v.dv.getFloat64(o + 8, true),
                  end: v.dv.getFloat64(o + 16, true),
                  segment: v.dv.getInt32(o + 24, true),
                });
              }
              const warnings = [];
              for (let i = 0; i < m.x.visema_transcript_warning_count(t); i++) {
                const p = m.x.visema_transcript_warning(t, i, o);
                warnings.push(m.string(p, m.views().u32[o >> 2]));
              }
              return { alphabet: ALPHABETS[m.x.visema_transcript_alphabet(t)], phones, warnings };
            } finally {
              m.x.visema_transcript_free(t);
            }
          }),
        ),
      ),
    ),
  );
}
