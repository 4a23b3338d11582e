// The web player: a head pack speaking in sync with its audio, in three.js. The audio clock
// drives Visema.poseAt; the mesh is deformed either on the GPU (the rig in vertex attributes,
// the formula in the vertex shader, only the pose sent per frame) or on the CPU (the wasm
// runtime's deform into the position buffer, the reference). Drop a .vpk, a WAVE file and a
// transcription anywhere on the page to play your own.
//
// window.visemaApp is the page's API for tests and measurements (web/test/browser.mjs,
// web/measure.mjs): renderAt, gpuCheck, benchmark, mouthRect, loadFiles, ...

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

import { Visema, readTranscript } from "./visema.mjs";
import { POSE_UNIFORM_BYTES, Readback, headUniforms, patchMaterial, poseUniforms, rigAttributes } from "./gpu.mjs";

const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------------------------------------
// Materials: the desktop render's albedos (player/play/src/render/shade.rs), chosen by the
// sub-mesh's role.

const lin = (c) => {
  const x = c / 255;
  return x <= 0.04045 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4;
};
const srgb8 = (r, g, b) => [lin(r), lin(g), lin(b)];
const ALBEDO = {
  skin: srgb8(222, 170, 146),
  lip: srgb8(186, 100, 98),
  teeth: srgb8(232, 226, 206),
  gum: srgb8(196, 104, 110),
  tongue: srgb8(180, 82, 88),
  sclera: srgb8(236, 232, 224),
  iris: srgb8(92, 62, 40),
  pupil: srgb8(12, 10, 10),
  other: srgb8(150, 150, 156),
  cavity: [0.105, 0.012, 0.016],
};
/** Surfaces (three.js material parameters), as the desktop's specular/wrap per surface kind. */
const SURFACES = {
  skin: { roughness: 0.62, metalness: 0, side: THREE.DoubleSide, back: ALBEDO.cavity },
  teeth: { roughness: 0.3, metalness: 0, side: THREE.FrontSide },
  wet: { roughness: 0.2, metalness: 0, side: THREE.FrontSide },
  cavity: { roughness: 0.95, metalness: 0, side: THREE.DoubleSide, back: ALBEDO.cavity },
  matte: { roughness: 0.85, metalness: 0, side: THREE.FrontSide },
};

const smoothstep = (e0, e1, x) => {
  const t = Math.min(1, Math.max(0, (x - e0) / (e1 - e0)));
  return t * t * (3 - 2 * t);
};
const isCavityName = (name) => ["cavity", "mouth", "throat", "oral", "inner"].some((k) => name.toLowerCase().includes(k));

/** The surface of a sub-mesh, from its role (and, for v1 packs, its name). */
function surfaceOf(sub) {
  const role = sub.roleName;
  if (role.includes("cavity") || ((role === "skin" || role === "other") && isCavityName(sub.name))) return "cavity";
  if (role === "skin") return "skin";
  if (role === "upper-teeth" || role === "lower-teeth") return sub.name.toLowerCase().includes("gum") ? "wet" : "teeth";
  if (role === "tongue" || role === "eyes" || role === "upper-gums" || role === "lower-gums") return "wet";
  return "matte";
}

/** The roles inside the mouth (shade.rs darkens them with depth behind the lips). */
const INTERIOR_ROLES = new Set(["upper-teeth", "lower-teeth", "tongue", "upper-gums", "lower-gums", "mouth-cavity"]);

/** Per-vertex linear albedo, as the desktop render assigns it (shade.rs vertex_materials). */
function vertexColors(v, rig, positions, normals, subs) {
  const n = v.vertexCount;
  const color = new Float32Array(3 * n);
  const r = rig.frame.rotation;
  const o = rig.frame.origin;
  const s = rig.frame.mmPerUnit;
  const head = (i) => {
    const d = [positions[3 * i] - o[0], positions[3 * i + 1] - o[1], positions[3 * i + 2] - o[2]];
    return [0, 1, 2].map((k) => s * (r[3 * k] * d[0] + r[3 * k + 1] * d[1] + r[3 * k + 2] * d[2]));
  };
  const set = (i, c) => color.set(c, 3 * i);
  const mix = (a, b, t) => a.map((x, k) => x + (b[k] - x) * t);
  const mw = rig.mouthWidthMm > 1e-3 ? rig.mouthWidthMm : 50;
  const { p1, p2, p3 } = rig;
  const mc = [0, 0.5 * (p1[1] + p3[1]), 0.5 * (p1[2] + p3[2])];
  const upH = p1[2] - mc[2] > 1e-3 ? (p1[2] - mc[2]) * 1.45 : 0.17 * mw;
  const loH = mc[2] - p3[2] > 1e-3 ? (mc[2] - p3[2]) * 1.35 : 0.2 * mw;
  const halfW = 0.5 * mw * 1.02;
  const frontY = p2[1] - 0.25 * mw;
  const deepY = p2[1] - 0.12 * mw;
  const lipFront = Math.max(p1[1], p3[1]);
  // A pack whose sub-meshes name the mouth's interior needs no guess for it (pack v2's role).
  const hasCavity = subs.some((sm) => surfaceOf(sm) === "cavity");
  for (const sm of subs) {
    const surface = surfaceOf(sm);
    const end = Math.min(n, sm.firstVertex + sm.vertexCount);
    if (surface === "cavity") {
      for (let i = sm.firstVertex; i < end; i++) set(i, ALBEDO.cavity);
    } else if (sm.roleName === "skin") {
      for (let i = sm.firstVertex; i < end; i++) {
        const h = head(i);
        const dz = h[2] - mc[2];
        const b = dz >= 0 ? upH : loH;
        const e = Math.hypot(h[0] / halfW, dz / b);
        const t = (1 - smoothstep(0.8, 1.05, e)) * smoothstep(frontY - 0.1 * mw, frontY, h[1]);
        let c = mix(ALBEDO.skin, ALBEDO.lip, t);
        if (!hasCavity) {
          // The skin behind the lips is the mouth's interior (the desktop's rule for packs
          // without a cavity sub-mesh).
          const region = (1 - smoothstep(0.48 * mw, 0.56 * mw, Math.abs(h[0]))) * (1 - smoothstep(0.3 * mw, 0.36 * mw, Math.abs(dz)));
          const deep = 1 - smoothstep(deepY - 0.05 * mw, deepY, h[1]);
          const nx = r[0] * normals[3 * i] + r[1] * normals[3 * i + 1] + r[2] * normals[3 * i + 2];
          const medial =
            smoothstep(0.25, 0.45, -Math.sign(h[0]) * nx) *
            (1 - smoothstep(p2[1], p2[1] + 0.03 * mw, h[1])) *
            smoothstep(0.15 * mw, 0.25 * mw, Math.abs(h[0]));
          const behind = (1 - smoothstep(0.85, 1, e)) * smoothstep(0.08 * mw, 0.25 * mw, lipFront - h[1]);
          c = mix(c, ALBEDO.cavity, Math.max(region * Math.max(deep, medial), behind));
        }
        set(i, c);
      }
    } else if (sm.roleName === "upper-teeth" || sm.roleName === "lower-teeth") {
      const c = sm.name.toLowerCase().includes("gum") ? ALBEDO.gum : ALBEDO.teeth;
      for (let i = sm.firstVertex; i < end; i++) set(i, c);
    } else if (sm.roleName === "upper-gums" || sm.roleName === "lower-gums") {
      for (let i = sm.firstVertex; i < end; i++) set(i, ALBEDO.gum);
    } else if (sm.roleName === "tongue") {
      for (let i = sm.firstVertex; i < end; i++) set(i, ALBEDO.tongue);
    } else if (sm.roleName === "eyes") {
      // Sclera, iris and pupil around each eyeball's forward (head +y) direction.
      for (const side of [false, true]) {
        const idx = [];
        const c = [0, 0, 0];
        for (let i = sm.firstVertex; i < end; i++) {
          const h = head(i);
          if (h[0] >= 0 === side) {
            idx.push([i, h]);
            for (let k = 0; k < 3; k++) c[k] += h[k];
          }
        }
        if (idx.length === 0) continue;
        for (let k = 0; k < 3; k++) c[k] /= idx.length;
        for (const [i, h] of idx) {
          const d = [h[0] - c[0], h[1] - c[1], h[2] - c[2]];
          const len = Math.hypot(...d) || 1;
          const y = d[1] / len;
          set(i, mix(mix(ALBEDO.sclera, ALBEDO.iris, smoothstep(0.84, 0.87, y)), ALBEDO.pupil, smoothstep(0.965, 0.975, y)));
        }
      }
    } else {
      for (let i = sm.firstVertex; i < end; i++) set(i, ALBEDO.other);
    }
    // The inside of the mouth gets little light: the deeper behind the lips, the darker (the
    // desktop's stand-in for the occlusion of the lips and cheeks; teeth right behind the
    // lips stay bright).
    if (INTERIOR_ROLES.has(sm.roleName)) {
      for (let i = sm.firstVertex; i < end; i++) {
        const dim = 1 - 0.7 * smoothstep(0.1 * mw, 0.6 * mw, lipFront - head(i)[1]);
        for (let k = 0; k < 3; k++) color[3 * i + k] *= dim;
      }
    }
  }
  return color;
}


// ---------------------------------------------------------------------------------------------
// The scene.

const canvas = $("view");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
renderer.toneMapping = THREE.ACESFilmicToneMapping;
renderer.toneMappingExposure = 1.05;
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1d2126);
const camera = new THREE.PerspectiveCamera(28, 1, 0.001, 100);
scene.add(camera);
// Key from the camera's upper left, fill from the lower right, rim from behind (the desktop's
// lights, camera-relative), over a dim sky/ground ambient.
const key = new THREE.DirectionalLight(0xfff4e8, 2.4);
key.position.set(-0.55, 0.65, 0.75);
const fill = new THREE.DirectionalLight(0xe8f0ff, 0.7);
fill.position.set(0.8, -0.15, 0.6);
const rim = new THREE.DirectionalLight(0xffffff, 0.9);
rim.position.set(0.3, 0.6, -0.75);
camera.add(key, fill, rim);
scene.add(new THREE.HemisphereLight(0xd8dce8, 0x2a2020, 0.55));
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = true;

const uniforms = {
  visemaToHead: { value: new THREE.Matrix3() },
  visemaToMesh: { value: new THREE.Matrix3() },
  visemaOrigin: { value: new THREE.Vector3() },
  visemaTmj: { value: new THREE.Vector3() },
  visemaUpper: { value: new THREE.Vector3() },
  visemaLower: { value: new THREE.Vector3() },
  visemaCorner: { value: new THREE.Vector3() },
  visemaJaw: { value: new THREE.Vector4(1, 0, 0, 0) },
  visemaOn: { value: 1 },
};

const app = {
  v: null,
  rig: null,
  mesh: null,
  geometry: null,
  rest: null,
  readback: null,
  head: null,
  headSize: 1,
  phones: [],
  audio: null,
  names: { pack: "", audio: "", transcript: "" },
  path: "gpu",
  playing: false,
  time: 0,
  duration: 0,
  startedAt: 0,
  audioCtx: null,
  source: null,
  aperture: [],
  stats: { cpu: null, gpu: null },
  lastPose: null,
  loadMs: {},
};
const poseBuf = new Float32Array(13);
/** Something to draw again (the camera moved, a file loaded, the path changed, a seek). */
let dirty = true;

function status(text, isError = false) {
  const el = $("status");
  el.textContent = text;
  el.className = isError ? "error" : "";
}

function resize() {
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
}

/** The mesh frame direction of a head frame axis. */
function headAxis(rig, k) {
  const r = rig.frame.rotation;
  return new THREE.Vector3(r[3 * k], r[3 * k + 1], r[3 * k + 2]);
}

/** A head frame point (mm) in the mesh frame. */
function toMesh(rig, h) {
  const r = rig.frame.rotation;
  const s = rig.frame.mmPerUnit;
  const o = rig.frame.origin;
  return new THREE.Vector3(
    o[0] + (r[0] * h[0] + r[3] * h[1] + r[6] * h[2]) / s,
    o[1] + (r[1] * h[0] + r[4] * h[1] + r[7] * h[2]) / s,
    o[2] + (r[2] * h[0] + r[5] * h[1] + r[8] * h[2]) / s,
  );
}

/** Builds the scene's mesh for a loaded head. */
function buildMesh(v) {
  const t0 = performance.now();
  if (app.mesh) {
    scene.remove(app.mesh);
    app.geometry.dispose();
    for (const m of app.mesh.material) m.dispose();
  }
  const rig = v.rig();
  const positions = v.restPositions();
  const normals = v.restNormals();
  const subs = v.submeshes();
  const g = new THREE.BufferGeometry();
  g.setIndex(new THREE.BufferAttribute(v.indices(), 1));
  const pos = new THREE.BufferAttribute(positions.slice(), 3);
  const nrm = new THREE.BufferAttribute(normals.slice(), 3);
  pos.setUsage(THREE.DynamicDrawUsage);
  nrm.setUsage(THREE.DynamicDrawUsage);
  g.setAttribute("position", pos);
  g.setAttribute("normal", nrm);
  g.setAttribute("color", new THREE.BufferAttribute(vertexColors(v, rig, positions, normals, subs), 3));
  const { rig4, jaw } = rigAttributes(rig);
  g.setAttribute("visemaRig", new THREE.BufferAttribute(rig4, 4));
  g.setAttribute("visemaJawWeight", new THREE.BufferAttribute(jaw, 1));
  const kinds = Object.keys(SURFACES);
  const materials = kinds.map((k) => {
    const { back, ...params } = SURFACES[k];
    return patchMaterial(new THREE.MeshStandardMaterial({ vertexColors: true, ...params }), uniforms, back);
  });
  for (const sm of subs) g.addGroup(sm.firstIndex, sm.indexCount, kinds.indexOf(surfaceOf(sm)));
  g.computeBoundingSphere();
  // Deformed vertices leave the rest bounds: keep the mesh drawn wherever they go.
  g.boundingSphere.radius *= 1.5;
  const mesh = new THREE.Mesh(g, materials);
  mesh.frustumCulled = false;
  scene.add(mesh);

  const head = headUniforms(rig);
  uniforms.visemaToHead.value.fromArray(head.toHead);
  uniforms.visemaToMesh.value.fromArray(head.toMesh);
  uniforms.visemaOrigin.value.fromArray(head.origin);
  uniforms.visemaTmj.value.fromArray(head.tmj);

  // Head size: the rest bounding box's diagonal (mesh units).
  g.computeBoundingBox();
  const size = new THREE.Vector3();
  g.boundingBox.getSize(size);
  app.headSize = size.length();

  // Camera: in front of the face (head +y), head +z up, looking a little above the mouth.
  const forward = headAxis(rig, 1);
  const up = headAxis(rig, 2);
  // The face, chin to brows, about 4.6 mouth widths tall, fills the view's height.
  const target = toMesh(rig, [0, 0, 0.6 * rig.mouthWidthMm]);
  const dist = (2.3 * rig.mouthWidthMm) / rig.frame.mmPerUnit / Math.tan((camera.fov * Math.PI) / 360);
  camera.up.copy(up);
  camera.position.copy(target).addScaledVector(forward, dist).addScaledVector(up, 0.05 * dist);
  camera.near = dist / 50;
  camera.far = dist * 20;
  camera.updateProjectionMatrix();
  controls.target.copy(target);
  controls.update();

  // The runs of vertices a frame can change, from the player (gaps shorter than 32 vertices
  // bridged: one more upload call costs more than a few hundred bytes). The CPU path uploads
  // only these.
  app.uploadRuns = v.changedRanges(31);
  if (app.readback) app.readback = null;
  app.readback = new Readback(renderer.getContext(), { positions, normals, rig4, jaw }, head);
  renderer.resetState();
  Object.assign(app, { v, rig, mesh, geometry: g, rest: { positions, normals }, head });
  app.loadMs.scene = performance.now() - t0;
  const moving = app.uploadRuns.reduce((k, r) => k + r[1], 0);
  $("vertices").textContent = `${v.vertexCount.toLocaleString()} vertices, ${(v.indexCount / 3).toLocaleString()} triangles; the CPU path uploads ${moving.toLocaleString()} in ${app.uploadRuns.length} runs`;
}

// ---------------------------------------------------------------------------------------------
// Loading: pack, audio, transcription.

async function loadPack(bytes, name) {
  const t0 = performance.now();
  const v = await Visema.load(bytes);
  app.loadMs.pack = performance.now() - t0;
  if (app.v) app.v.destroy();
  buildMesh(v);
  app.names.pack = name;
}

async function loadTranscript(bytes, name) {
  const t = await readTranscript(bytes, name);
  if (t.phones.length === 0) throw new Error(`${name}: the transcription has no phones`);
  app.phones = t.phones;
  app.names.transcript = name;
  for (const w of t.warnings) console.warn(`visema: ${name}: ${w}`);
}

async function loadAudio(bytes, name) {
  const ctx = audioContext();
  // decodeAudioData detaches its buffer: give it a copy.
  app.audio = await ctx.decodeAudioData(bytes.slice().buffer);
  app.names.audio = name;
}

function audioContext() {
  if (!app.audioCtx) app.audioCtx = new AudioContext();
  return app.audioCtx;
}

/** Pushes the phones into a new stream, finishes it, and precomputes the aperture curve. */
function pushPhones() {
  const v = app.v;
  v.reset();
  for (const p of app.phones) v.push(p.phone, p.start, p.end);
  v.finish();
  const end = app.phones[app.phones.length - 1].end;
  app.duration = Math.max(end, app.audio ? app.audio.duration : 0);
  app.aperture = [];
  for (let t = 0; t <= app.duration + 0.3; t += 0.01) {
    const p = v.poseAt(t);
    app.aperture.push([t, "apertureMm" in p ? p.apertureMm : 0]);
  }
  $("seek").max = String(app.duration);
  pause(0);
  showNames();
}

function showNames() {
  $("packName").textContent = app.names.pack || "-";
  $("audioName").textContent = app.names.audio || "(none: silent clock)";
  $("phonesName").textContent = app.names.transcript || "-";
}

/** Loads dropped or chosen files: a .vpk, an audio file, a transcription (any order). */
async function loadFiles(files) {
  const list = [...files];
  const kind = (f) => {
    const ext = f.name.toLowerCase().split(".").pop();
    if (ext === "vpk") return 0;
    if (["wav", "wave", "mp3", "ogg", "flac", "m4a"].includes(ext)) return 2;
    return 1;
  };
  list.sort((a, b) => kind(a) - kind(b));
  const done = [];
  for (const f of list) {
    const bytes = new Uint8Array(await f.arrayBuffer());
    try {
      const k = kind(f);
      if (k === 0) await loadPack(bytes, f.name);
      else if (k === 2) await loadAudio(bytes, f.name);
      else await loadTranscript(bytes, f.name);
      done.push(f.name);
    } catch (e) {
      status(`${f.name}: ${e.message}`, true);
      showNames();
      return { ok: false, error: e.name, message: e.message, section: e.section, offset: e.offset, line: e.line };
    }
  }
  if (app.v && app.phones.length) pushPhones();
  status(`loaded ${done.join(", ")}`);
  return { ok: true };
}

// ---------------------------------------------------------------------------------------------
// Playing.

function now() {
  if (!app.playing) return app.time;
  if (app.source) {
    const ctx = app.audioCtx;
    // What is heard now left the context outputLatency ago.
    return ctx.currentTime - app.startedAt - (ctx.outputLatency || ctx.baseLatency || 0);
  }
  return (performance.now() - app.startedAt) / 1000;
}

async function play() {
  if (app.playing || !app.v) return;
  const from = app.time >= app.duration ? 0 : app.time;
  if (app.audio) {
    const ctx = audioContext();
    if (ctx.state !== "running") await ctx.resume();
    const src = ctx.createBufferSource();
    src.buffer = app.audio;
    src.connect(ctx.destination);
    src.start(0, Math.min(from, app.audio.duration));
    app.source = src;
    app.startedAt = ctx.currentTime - from;
  } else {
    app.startedAt = performance.now() - from * 1000;
  }
  app.playing = true;
  $("play").textContent = "Pause";
}

function pause(at) {
  dirty = true;
  if (app.source) {
    try {
      app.source.stop();
    } catch {
      // already stopped
    }
    app.source.disconnect();
    app.source = null;
  }
  app.time = at ?? now();
  app.playing = false;
  $("play").textContent = "Play";
}

/** Deforms for time `t` on the current path; returns { pose, update, bytes } (ms, bytes). */
function update(t) {
  const v = app.v;
  const t0 = performance.now();
  const pose = v.poseAt(t);
  if ("needsUntil" in pose) return null;
  let bytes;
  const pos = app.geometry.attributes.position;
  const nrm = app.geometry.attributes.normal;
  if (app.path === "cpu") {
    v.deform(pos.array, nrm.array);
    bytes = 0;
    for (const a of [pos, nrm]) {
      a.clearUpdateRanges();
      for (const [first, count] of app.uploadRuns) {
        a.addUpdateRange(3 * first, 3 * count);
        bytes += 12 * count;
      }
      a.needsUpdate = true;
    }
  } else {
    const u = poseUniforms(pose, poseBuf);
    uniforms.visemaUpper.value.set(u[0], u[1], u[2]);
    uniforms.visemaLower.value.set(u[3], u[4], u[5]);
    uniforms.visemaCorner.value.set(u[6], u[7], u[8]);
    uniforms.visemaJaw.value.set(u[9], u[10], u[11], u[12]);
    bytes = POSE_UNIFORM_BYTES;
  }
  const update = performance.now() - t0;
  app.lastPose = pose;
  return { pose, update, bytes };
}

/** Switches between the GPU and the CPU path (the position buffer goes back to rest for the GPU). */
function setPath(path) {
  dirty = true;
  if (path === app.path || !app.geometry) {
    app.path = path;
    return;
  }
  app.path = path;
  uniforms.visemaOn.value = path === "gpu" ? 1 : 0;
  const pos = app.geometry.attributes.position;
  const nrm = app.geometry.attributes.normal;
  pos.array.set(app.rest.positions);
  nrm.array.set(app.rest.normals);
  for (const a of [pos, nrm]) {
    a.clearUpdateRanges();
    a.needsUpdate = true;
  }
  for (const r of document.querySelectorAll("input[name=path]")) r.checked = r.value === path;
}

function record(path, u, render) {
  const s = app.stats[path] ?? (app.stats[path] = { n: 0, update: 0, render: 0, bytes: 0 });
  // Exponential mean over about 60 frames.
  const a = s.n < 60 ? 1 / (s.n + 1) : 1 / 60;
  s.update += a * (u.update - s.update);
  s.render += a * (render - s.render);
  s.bytes = u.bytes;
  s.n++;
}

function renderFrame(t) {
  resize();
  const u = update(t);
  const t0 = performance.now();
  renderer.render(scene, camera);
  const render = performance.now() - t0;
  if (u) record(app.path, u, render);
  return u;
}

const fmtUs = (ms) => (ms >= 1 ? `${ms.toFixed(2)} ms` : `${(ms * 1000).toFixed(0)} µs`);

function showStats() {
  for (const p of ["gpu", "cpu"]) {
    const s = app.stats[p];
    $(`${p}Update`).textContent = s ? fmtUs(s.update) : "-";
    $(`${p}Render`).textContent = s ? fmtUs(s.render) : "-";
    $(`${p}Bytes`).textContent = s ? `${s.bytes.toLocaleString()} B` : "-";
  }
  const l = app.loadMs;
  $("loadTime").textContent = l.pack !== undefined ? `pack ${l.pack.toFixed(1)} ms + scene ${l.scene.toFixed(1)} ms` : "-";
}

function showNow(t) {
  $("clock").textContent = `${t.toFixed(2)} / ${app.duration.toFixed(2)} s`;
  if (!app.playing) $("seek").value = String(t);
  else $("seek").value = String(Math.min(t, app.duration));
  const seg = app.v.segmentAt(t);
  const silent = !seg || seg.phone === "_" || seg.phone === "";
  $("phone").textContent = silent ? "_" : seg.phone;
  $("viseme").textContent = silent ? "rest" : (seg.viseme ?? "?");
  drawPlot(t);
}

/** The aperture over a 3 s window around `t`, with the phone labels. */
function drawPlot(t) {
  const c = $("plot");
  const g = c.getContext("2d");
  const w = c.width;
  const h = c.height;
  // The canvas has more pixels than CSS pixels (sharp on dense screens): scale the strokes.
  const px = w / Math.max(1, c.clientWidth);
  g.fillStyle = "#14171b";
  g.fillRect(0, 0, w, h);
  const t0 = t - 1.5;
  const x = (tt) => ((tt - t0) / 3) * w;
  const max = Math.max(10, ...app.aperture.map((a) => a[1]));
  const base = h - 16 * px;
  const y = (a) => base - (a / max) * (base - 16 * px);
  g.strokeStyle = "#2e343b";
  g.lineWidth = px;
  g.beginPath();
  g.moveTo(0, y(0));
  g.lineTo(w, y(0));
  g.stroke();
  g.font = `${11 * px}px system-ui, sans-serif`;
  for (const p of app.phones) {
    if (p.end < t0 || p.start > t0 + 3) continue;
    g.fillStyle = "#2a3038";
    g.fillRect(x(p.start), base, px, h - base);
    g.fillStyle = "#8b949e";
    if (p.phone !== "_") g.fillText(p.phone, x(p.start) + 2 * px, h - 3 * px);
  }
  g.strokeStyle = "#e8a36b";
  g.lineWidth = 1.5 * px;
  g.beginPath();
  let started = false;
  for (const [tt, a] of app.aperture) {
    if (tt < t0 - 0.02 || tt > t0 + 3.02) continue;
    if (started) g.lineTo(x(tt), y(a));
    else g.moveTo(x(tt), y(a));
    started = true;
  }
  g.stroke();
  g.strokeStyle = "#e6edf3";
  g.lineWidth = px;
  g.beginPath();
  g.moveTo(w / 2, 0);
  g.lineTo(w / 2, base);
  g.stroke();
  g.fillStyle = "#8b949e";
  g.fillText(`aperture (mm), 0 to ${max.toFixed(0)}`, 4 * px, 12 * px);
}

function loop() {
  requestAnimationFrame(loop);
  if (!app.v) return;
  controls.update();
  // An idle page draws nothing: only playing, or a change, costs a frame.
  if (!app.playing && !dirty) return;
  dirty = false;
  let t = now();
  if (app.playing && t >= app.duration + 0.25) {
    pause(app.duration);
    t = app.duration;
  }
  renderFrame(Math.max(0, t));
  showNow(Math.max(0, t));
  showStats();
}

// ---------------------------------------------------------------------------------------------
// The page's API for tests and measurements.

/** The lip pair's opening (mm, head frame z) in mesh-frame positions. */
function apertureOf(positions) {
  const [u, l] = app.rig.lipPair;
  const r = app.rig.frame.rotation;
  const z = (i) => r[6] * positions[3 * i] + r[7] * positions[3 * i + 1] + r[8] * positions[3 * i + 2];
  return (z(u) - z(l)) * app.rig.frame.mmPerUnit;
}

/** Screen rectangle (CSS pixels, page coordinates) of mesh-frame points. */
function screenRect(points, margin = 0) {
  const rect = canvas.getBoundingClientRect();
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (const p of points) {
    const q = p.clone().project(camera);
    const x = rect.left + ((q.x + 1) / 2) * rect.width;
    const y = rect.top + ((1 - q.y) / 2) * rect.height;
    x0 = Math.min(x0, x);
    y0 = Math.min(y0, y);
    x1 = Math.max(x1, x);
    y1 = Math.max(y1, y);
  }
  const mx = (x1 - x0) * margin;
  const my = (y1 - y0) * margin;
  return { x: x0 - mx, y: y0 - my, width: x1 - x0 + 2 * mx, height: y1 - y0 + 2 * my };
}

window.visemaApp = {
  /** Resolves when the page has loaded its start files. */
  ready: null,
  info() {
    return {
      vertexCount: app.v.vertexCount,
      triangles: app.v.indexCount / 3,
      rigRange: app.v.rigRange,
      uploadRuns: app.uploadRuns.length,
      uploadVertices: app.uploadRuns.reduce((k, r) => k + r[1], 0),
      headSize: app.headSize,
      phones: app.phones,
      duration: app.duration,
      names: app.names,
      language: app.v.language,
      loadMs: app.loadMs,
      path: app.path,
      status: $("status").textContent,
    };
  },
  play,
  pause: () => pause(),
  now,
  setPath,
  /** Pauses at `t`, deforms on `path` and renders: { aperture (CPU path: measured), phone, viseme }. */
  renderAt(t, path = app.path) {
    pause(t);
    setPath(path);
    const u = renderFrame(t);
    showNow(t);
    const seg = app.v.segmentAt(t);
    return { t, jawDeg: u?.pose.jawDeg, poseAperture: u?.pose.apertureMm, phone: seg?.phone ?? "_", viseme: seg?.viseme ?? "rest" };
  },
  /**
   * The GPU path against the CPU path at times `ts`: the largest position difference (mesh
   * units) and normal difference, the head size, and both paths' lip apertures (mm).
   */
  gpuCheck(ts) {
    const v = app.v;
    const pos = app.rest.positions.slice();
    const nrm = app.rest.normals.slice();
    let maxPos = 0;
    let maxNormal = 0;
    const frames = [];
    for (const t of ts) {
      const pose = v.poseAt(t);
      if ("needsUntil" in pose) throw new Error(`not decided at ${t}`);
      v.deform(pos, nrm);
      const gpu = app.readback.read(poseUniforms(pose));
      let fp = 0;
      for (let i = 0; i < pos.length; i++) {
        fp = Math.max(fp, Math.abs(gpu.positions[i] - pos[i]));
        maxNormal = Math.max(maxNormal, Math.abs(gpu.normals[i] - nrm[i]));
      }
      maxPos = Math.max(maxPos, fp);
      frames.push({ t, cpuAperture: apertureOf(pos), gpuAperture: apertureOf(gpu.positions), maxPos: fp });
    }
    renderer.resetState();
    return { maxPos, maxNormal, headSize: app.headSize, frames };
  },
  /** Screen rectangles (CSS px) of the mouth (lips and corners, with a margin) and the face. */
  rects() {
    const pos = app.geometry.attributes.position.array;
    const at = (i) => new THREE.Vector3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    const { lipPair, corners, p1, p3, p4 } = app.rig;
    const mouth = screenRect([at(lipPair[0]), at(lipPair[1]), at(corners[0]), at(corners[1]), toMesh(app.rig, p1), toMesh(app.rig, p3)], 0.25);
    const skin = app.v.submeshes().find((s) => s.roleName === "skin") ?? { firstVertex: 0, vertexCount: app.v.vertexCount };
    const face = [];
    for (let i = skin.firstVertex; i < skin.firstVertex + skin.vertexCount; i += 7) face.push(at(i));
    const chin = screenRect([toMesh(app.rig, p4)]);
    return { mouth, face: screenRect(face), chin, canvas: canvas.getBoundingClientRect().toJSON() };
  },
  /**
   * Per-frame cost of a path over `frames` frames of the utterance (ms on the CPU side: the
   * update alone, and update + render call) and the bytes it uploads per frame.
   */
  benchmark(path, frames = 300, renderFrames = 30) {
    pause(0);
    setPath(path);
    resize();
    const dt = app.duration / frames;
    // Warm up (shader compile, buffer allocation), then time the update alone, and whole
    // frames (update + render call, until the GL has finished: with SwiftShader that is the
    // software rasteriser's time, not a GPU's).
    for (let k = 0; k < 5; k++) renderFrame(k * dt);
    let upd = 0;
    let bytes = 0;
    const a = performance.now();
    for (let k = 0; k < frames; k++) {
      const u = update(k * dt);
      upd += u.update;
      bytes = u.bytes;
    }
    const gl = renderer.getContext();
    gl.finish();
    const b = performance.now();
    for (let k = 0; k < renderFrames; k++) {
      update(k * dt);
      renderer.render(scene, camera);
    }
    gl.finish();
    const c = performance.now();
    return { path, frames, renderFrames, updateMs: (b - a) / frames, updateMsSum: upd / frames, frameMs: (c - b) / renderFrames, bytesPerFrame: bytes, vertices: app.v.vertexCount, triangles: app.v.indexCount / 3 };
  },
  loadFiles,
  /** Reloads the pack from bytes, timing Visema.load and the scene build (ms). */
  async timeLoad(bytes, name = "pack.vpk") {
    await loadPack(new Uint8Array(bytes), name);
    const t0 = performance.now();
    if (app.phones.length) pushPhones();
    return { ...app.loadMs, phones: performance.now() - t0 };
  },
};

// ---------------------------------------------------------------------------------------------
// Controls and start-up.

$("play").addEventListener("click", () => (app.playing ? pause() : play()));
$("seek").addEventListener("input", (e) => {
  pause(Number(e.target.value));
});
for (const r of document.querySelectorAll("input[name=path]")) r.addEventListener("change", (e) => setPath(e.target.value));
$("files").addEventListener("change", (e) => loadFiles(e.target.files));
window.addEventListener("keydown", (e) => {
  if (e.code === "Space" && e.target === document.body) {
    e.preventDefault();
    $("play").click();
  }
});
const drop = $("drop");
window.addEventListener("dragover", (e) => {
  e.preventDefault();
  drop.classList.add("on");
});
window.addEventListener("dragleave", (e) => {
  if (e.relatedTarget === null) drop.classList.remove("on");
});
window.addEventListener("drop", (e) => {
  e.preventDefault();
  drop.classList.remove("on");
  if (e.dataTransfer?.files?.length) loadFiles(e.dataTransfer.files);
});

async function fetchBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

async function start() {
  const info = await (await fetch("./demo/info.json")).json();
  if (info.sentence) $("sentence").textContent = `“${info.sentence}”`;
  const [pack, transcript, audio] = await Promise.all([
    fetchBytes("./demo/head.vpk"),
    info.transcript ? fetchBytes("./demo/transcript") : null,
    info.audio ? fetchBytes("./demo/audio") : null,
  ]);
  if (audio) await loadAudio(audio, info.audio);
  if (transcript) await loadTranscript(transcript, info.transcript);
  await loadPack(pack, info.pack);
  if (app.phones.length) pushPhones();
  setPath("gpu");
  status("ready: press Play (or Space); drop your own .vpk, .wav and transcription anywhere");
  requestAnimationFrame(loop);
  return true;
}

window.visemaApp.ready = start().catch((e) => {
  status(`${e.name}: ${e.message}`, true);
  throw e;
});
