// Smoke test of the wasm32 build of visema-wasm in Node (no dependencies):
//
//   node player/wasm/smoke.mjs visema_wasm.wasm head.vpk
//
// Loads the pack through the C ABI, plays "bola" (b o l a) at 25 fps, checks that every frame is
// finite, that the lips move and come back to rest, that bad packs give error codes, and that
// loading and destroying the head many times does not grow the module's memory (the allocator
// reuses freed blocks). Prints one line and exits 0 on success, 1 with the reason otherwise.

import { readFileSync } from "node:fs";

const [wasmPath, packPath] = process.argv.slice(2);
if (!wasmPath || !packPath) {
  console.error("usage: node smoke.mjs visema_wasm.wasm head.vpk");
  process.exit(2);
}

function fail(msg) {
  console.error(`wasm smoke test failed: ${msg}`);
  process.exit(1);
}

const { instance } = await WebAssembly.instantiate(readFileSync(wasmPath), {});
const x = instance.exports;
const mem = () => new Uint8Array(x.memory.buffer);
const packBytes = readFileSync(packPath);

function put(bytes) {
  const p = x.visema_alloc(bytes.length);
  if (p === 0) fail("visema_alloc returned null");
  mem().set(bytes, p);
  return p;
}

function load(bytes) {
  const p = put(bytes);
  const err = x.visema_alloc(4);
  const h = x.visema_load(p, bytes.length, 0, 0, err);
  const code = new Int32Array(x.memory.buffer, err, 1)[0];
  x.visema_free(p, bytes.length);
  x.visema_free(err, 4);
  return { h, code };
}

function push(h, phone, a, b) {
  const bytes = new TextEncoder().encode(phone);
  const p = put(bytes);
  const r = x.visema_push(h, p, bytes.length, a, b);
  x.visema_free(p, bytes.length);
  return r;
}

// Bad input: error codes, no trap.
if (load(new TextEncoder().encode("not a pack")).code !== -3) fail("garbage was not refused as a bad pack");
if (load(packBytes.subarray(0, packBytes.length >> 1)).code !== -3) fail("a truncated pack was not refused");

const { h, code } = load(packBytes);
if (h === 0 || code !== 0) fail(`visema_load: code ${code}`);
const n = x.visema_vertex_count(h);
if (n === 0 || x.visema_index_count(h) % 3 !== 0) fail("empty or malformed mesh");
const rest = new Float32Array(x.memory.buffer, x.visema_positions(h), 3 * n).slice();

const phones = [["b", 0.0, 0.08], ["o", 0.08, 0.25], ["l", 0.25, 0.32], ["a", 0.32, 0.55]];
for (const [p, a, b] of phones) if (push(h, p, a, b) !== 0) fail(`push ${p}`);
if (x.visema_pose_at(h, 0.5) !== 1) fail("pose before finish should be NOT_YET");
x.visema_finish(h);
// FNV-1a (32-bit) of every frame's positions then normals (f32 little-endian), for the Rust
// test to compare with the native player's frames: the same bits on every platform.
let fnv = 0x811c9dc5;
const hashBytes = (bytes) => {
  for (let i = 0; i < bytes.length; i++) fnv = Math.imul(fnv ^ bytes[i], 0x01000193) >>> 0;
};
let maxMove = 0;
for (let k = 0; k < 40; k++) {
  if (x.visema_pose_at(h, k / 25) !== 0) fail(`pose_at frame ${k}`);
  if (x.visema_deform(h) !== 0) fail(`deform frame ${k}`);
  const pos = new Float32Array(x.memory.buffer, x.visema_positions(h), 3 * n);
  const nrm = new Float32Array(x.memory.buffer, x.visema_normals(h), 3 * n);
  for (let i = 0; i < 3 * n; i++) {
    if (!Number.isFinite(pos[i]) || !Number.isFinite(nrm[i])) fail(`frame ${k}: non-finite value`);
    maxMove = Math.max(maxMove, Math.abs(pos[i] - rest[i]));
  }
  hashBytes(new Uint8Array(pos.buffer, pos.byteOffset, pos.byteLength));
  hashBytes(new Uint8Array(nrm.buffer, nrm.byteOffset, nrm.byteLength));
}
if (maxMove <= 0) fail("the mouth never moved");
x.visema_pose_at(h, 10.0);
x.visema_deform(h);
const end = new Float32Array(x.memory.buffer, x.visema_positions(h), 3 * n);
for (let i = 0; i < 3 * n; i++) if (end[i] !== rest[i]) fail("not back at rest after the tail");
x.visema_destroy(h);

// Memory reuse: the 3rd..20th load must not grow the memory past what two loads took.
for (let k = 0; k < 2; k++) x.visema_destroy(load(packBytes).h);
const after2 = x.memory.buffer.byteLength;
for (let k = 0; k < 18; k++) x.visema_destroy(load(packBytes).h);
const after20 = x.memory.buffer.byteLength;
if (after20 > after2) fail(`memory grew from ${after2} to ${after20} bytes over 18 more loads`);

console.log(
  `wasm smoke test ok: ${n} vertices, lips moved up to ${maxMove.toPrecision(3)} mesh units, memory ${after20} bytes after 20 loads, frames fnv1a32 ${fnv.toString(16).padStart(8, "0")}`,
);
