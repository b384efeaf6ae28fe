// viewer.js - a WebGL2 viewer over srmesh.js: opens a container from the
// page's own server, shows the base mesh as soon as the head is in, and
// refines for each new view as the camera is orbited (drag, touch; wheel
// zooms), with view- and light-dependent selection.
//
// The budget slider sets the bytes the page may spend in all (a share of
// the file); each new view spends up to a quarter of it more, chosen for
// that view, until the budget is reached. Page parameters: ?file=NAME.srm
// (default demo.srm), &budget=BYTES (instead of the slider's share).
//
// window.srmeshViewer is a small hook for tests: the rebuilt mesh's hash,
// the steps taken (budget, camera, light, bytes held), the request log,
// orbit(degrees) and idle().
import { open } from './srmesh.js';

const params = new URLSearchParams(location.search);
const FILE = params.get('file') || 'demo.srm';
const FOV = 45;
const BACKGROUND = [0.106, 0.114, 0.133];

const canvas = document.getElementById('canvas');
const statsEl = document.getElementById('stats');
const errorEl = document.getElementById('error');
const budgetEl = document.getElementById('budget');
const budgetText = document.getElementById('budget-text');
const lightAzEl = document.getElementById('light-az');
const lightElEl = document.getElementById('light-el');
const litSelectEl = document.getElementById('lit-select');

// ---- the test hook ------------------------------------------------------------

const hook = {
  state: 'opening',   // opening, base (the head's mesh shown), refined, error
  error: null,
  fileSize: 0,
  headSize: 0,
  get budget() { return stream ? budgetBytes() : 0; },
  fetched: 0,
  requests: [],       // { range, status, contentRange, bytes }
  steps: [],          // { budget, heldBefore, heldAfter, camera, light, mode }
  mesh: null,         // { level, vertices, faces, hash, bytesHeld }
  frames: 0,
  orbit: (degrees) => orbit(degrees),
  idle: () => idle(),
  readPixels: () => readPixels(),
  background: BACKGROUND.map((c) => Math.round(c * 255)),
};
window.srmeshViewer = hook;

// FNV-1a (32 bits) over the bytes of typed arrays, as hex.
function fnv1a(...arrays) {
  let h = 0x811c9dc5;
  for (const a of arrays) {
    const b = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
    for (let i = 0; i < b.length; i++) h = Math.imul(h ^ b[i], 0x01000193);
  }
  return (h >>> 0).toString(16).padStart(8, '0');
}

// fetch that logs each request's range and what came back.
async function loggingFetch(url, init) {
  const res = await fetch(url, init);
  const range = init && init.headers ? init.headers.Range : undefined;
  const cr = res.headers.get('content-range');
  const m = /^bytes (\d+)-(\d+)\//.exec(cr || '');
  const bytes = m ? Number(m[2]) - Number(m[1]) + 1 : Number(res.headers.get('content-length') || 0);
  hook.requests.push({ range, status: res.status, contentRange: cr, bytes });
  return res;
}

// ---- camera and light ---------------------------------------------------------

const cam = { yaw: 0.5, pitch: 0.25, distance: 2.4, center: [0, 0, 0], radius: 1 };

function eyePosition() {
  const d = cam.distance * cam.radius, cp = Math.cos(cam.pitch);
  return [cam.center[0] + d * cp * Math.sin(cam.yaw), cam.center[1] + d * Math.sin(cam.pitch),
          cam.center[2] + d * cp * Math.cos(cam.yaw)];
}

function lightDirection() {
  const az = Number(lightAzEl.value) * Math.PI / 180, el = Number(lightElEl.value) * Math.PI / 180;
  return [Math.cos(el) * Math.sin(az), Math.sin(el), Math.cos(el) * Math.cos(az)];
}

// The numbers the library sees are single precision; the steps record them
// as such, so that a replay elsewhere picks the same chunks.
const f32 = (v) => v.map((x) => Math.fround(x));

// ---- WebGL2 -------------------------------------------------------------------

const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });

const VS = `#version 300 es
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 mvp;
out vec3 vNormal;
out vec3 vPosition;
void main() {
  vNormal = normal;
  vPosition = position;
  gl_Position = mvp * vec4(position, 1.0);
}`;

const FS = `#version 300 es
precision highp float;
in vec3 vNormal;
in vec3 vPosition;
uniform vec3 light;
uniform vec3 eye;
out vec4 color;
void main() {
  vec3 n = normalize(vNormal);
  vec3 l = normalize(light);
  vec3 v = normalize(eye - vPosition);
  if (dot(n, v) < 0.0) n = -n;
  float diffuse = max(dot(n, l), 0.0);
  float specular = pow(max(dot(n, normalize(l + v)), 0.0), 40.0);
  vec3 base = vec3(0.80, 0.74, 0.64);
  color = vec4(base * (0.22 + 0.78 * diffuse) + 0.25 * specular, 1.0);
}`;

function shader(type, text) {
  const s = gl.createShader(type);
  gl.shaderSource(s, text);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`shader: ${gl.getShaderInfoLog(s)}`);
  return s;
}

let program, vao, positionBuffer, normalBuffer, indexBuffer, indexCount = 0, uMvp, uLight, uEye;

function setupGL() {
  if (!gl) throw new Error('this browser has no WebGL2');
  program = gl.createProgram();
  gl.attachShader(program, shader(gl.VERTEX_SHADER, VS));
  gl.attachShader(program, shader(gl.FRAGMENT_SHADER, FS));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(`program: ${gl.getProgramInfoLog(program)}`);
  uMvp = gl.getUniformLocation(program, 'mvp');
  uLight = gl.getUniformLocation(program, 'light');
  uEye = gl.getUniformLocation(program, 'eye');
  vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  positionBuffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, positionBuffer);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
  normalBuffer = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, normalBuffer);
  gl.enableVertexAttribArray(1);
  gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 0, 0);
  indexBuffer = gl.createBuffer();
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indexBuffer);
  gl.bindVertexArray(null);
  gl.enable(gl.DEPTH_TEST);
}

// Area-weighted vertex normals.
function vertexNormals(p, idx) {
  const n = new Float32Array(p.length);
  for (let f = 0; f < idx.length; f += 3) {
    const a = 3 * idx[f], b = 3 * idx[f + 1], c = 3 * idx[f + 2];
    const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
    const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    for (const i of [a, b, c]) { n[i] += nx; n[i + 1] += ny; n[i + 2] += nz; }
  }
  return n;
}

function upload(m) {
  gl.bindVertexArray(vao);
  gl.bindBuffer(gl.ARRAY_BUFFER, positionBuffer);
  gl.bufferData(gl.ARRAY_BUFFER, m.positions, gl.STATIC_DRAW);
  gl.bindBuffer(gl.ARRAY_BUFFER, normalBuffer);
  gl.bufferData(gl.ARRAY_BUFFER, vertexNormals(m.positions, m.indices), gl.STATIC_DRAW);
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indexBuffer);
  gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, m.indices, gl.STATIC_DRAW);
  gl.bindVertexArray(null);
  indexCount = m.indices.length;
}

function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
function normalize(a) { const l = Math.hypot(...a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Column-major projection * view.
function viewProjection(eye, target, aspect) {
  const f = normalize(sub(target, eye)), s = normalize(cross(f, [0, 1, 0])), u = cross(s, f);
  const near = cam.radius * 0.05, far = cam.radius * (cam.distance + 4);
  const t = 1 / Math.tan(FOV * Math.PI / 360);
  const view = [s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
                -dot(s, eye), -dot(u, eye), dot(f, eye), 1];
  const proj = [t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (far + near) / (near - far), -1,
                0, 0, 2 * far * near / (near - far), 0];
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let v = 0;
      for (let k = 0; k < 4; k++) v += proj[k * 4 + r] * view[c * 4 + k];
      out[c * 4 + r] = v;
    }
  }
  return out;
}

function resize() {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
}

function draw() {
  resize();
  gl.viewport(0, 0, canvas.width, canvas.height);
  gl.clearColor(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  if (!indexCount) return;
  const eye = eyePosition();
  gl.useProgram(program);
  gl.uniformMatrix4fv(uMvp, false, viewProjection(eye, cam.center, canvas.width / canvas.height));
  gl.uniform3fv(uLight, lightDirection());
  gl.uniform3fv(uEye, eye);
  gl.bindVertexArray(vao);
  gl.drawElements(gl.TRIANGLES, indexCount, gl.UNSIGNED_INT, 0);
  gl.bindVertexArray(null);
  hook.frames++;
}

let drawPending = false;
function redraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; draw(); });
}

function readPixels() {
  draw();
  const px = new Uint8Array(canvas.width * canvas.height * 4);
  gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return { width: canvas.width, height: canvas.height, pixels: Array.from(px) };
}

// ---- streaming ----------------------------------------------------------------

let stream = null;
let held = 0;          // bytes the decoder holds (head included)
let lastStep = null;   // what the last view bought

function budgetBytes() {
  const fixed = Number(params.get('budget'));
  const b = fixed > 0 ? fixed : Math.round(hook.fileSize * Number(budgetEl.value) / 100);
  return Math.min(hook.fileSize, Math.max(hook.headSize, b));
}

function show(m) {
  upload(m);
  hook.mesh = { level: m.level, vertices: m.vertices, faces: m.faces, hash: fnv1a(m.positions, m.indices),
                positionsHash: fnv1a(m.positions), bytesHeld: m.bytesHeld };
  hook.fetched = stream.fetched;
  held = m.bytesHeld;
  redraw();
  stats();
}

const kb = (n) => (n >= 1e6 ? `${(n / 1e6).toFixed(2)} MB` : `${(n / 1e3).toFixed(1)} KB`);

function stats() {
  const info = stream ? stream.info : null;
  if (!info || !hook.mesh) return;
  const m = hook.mesh, budget = budgetBytes();
  const share = (100 * hook.fetched / hook.fileSize).toFixed(1);
  budgetText.textContent = `${kb(budget)}`;
  const lines = [
    `${FILE}: fetched ${kb(hook.fetched)} of ${kb(hook.fileSize)} (${share} %) in ${hook.requests.length} requests` +
      `   <span class="bar"><span style="width:${share}%"></span></span>`,
    `mesh: level ${m.level} of ${info.levels}, ${m.vertices.toLocaleString()} vertices, ` +
      `${m.faces.toLocaleString()} faces; base ${info.baseVertices} vertices, ${info.segments} segments, ` +
      `${info.layers} layers`,
    `budget ${kb(budget)}: head ${kb(info.headSize)}, index parts ${kb(bought.parts)}, ` +
      `chunks ${kb(bought.chunks)} (${bought.chunkCount} chunks over ${hook.steps.length} views)`,
  ];
  if (lastStep) {
    lines.push(`last view: +${kb(lastStep.bytes)} in ${lastStep.requests} requests for the ` +
               `${lastStep.mode === 'light' ? 'view and the light' : 'view'}`);
  }
  if (held >= budget) lines.push('the budget is spent: raise it to refine further');
  statsEl.innerHTML = lines.join('\n');
}

const bought = { parts: 0, chunks: 0, chunkCount: 0 };

function viewOptions(budget) {
  const eye = f32(eyePosition()), target = f32(cam.center);
  const aspect = Math.fround(canvas.clientWidth / Math.max(1, canvas.clientHeight));
  const light = f32(lightDirection());
  const mode = litSelectEl.checked ? 'light' : 'view';
  const o = { budget, camera: { eye, target, up: [0, 1, 0], fov: FOV, aspect }, mode };
  if (mode === 'light') o.light = light;
  return o;
}

// One step: up to a quarter of the budget more for the current view.
async function step() {
  const budget = budgetBytes();
  const share = Math.max(1, Math.ceil((budget - hook.headSize) / 4));
  const target = Math.min(budget, held + share);
  if (target <= held) return;
  const o = viewOptions(target);
  const before = held, requestsBefore = hook.requests.length;
  const m = await stream.refine(o);
  for (const r of m.ranges) {
    if (r.part !== undefined) bought.parts += r.size;
    else bought.chunks += r.size;
  }
  bought.chunkCount = m.chunksHeld;
  hook.steps.push({ budget: target, heldBefore: before, heldAfter: m.bytesHeld, camera: o.camera,
                    light: o.light || null, mode: o.mode });
  lastStep = { bytes: m.bytesHeld - before, requests: hook.requests.length - requestsBefore, mode: o.mode };
  show(m);
  hook.state = 'refined';
}

let busy = null, again = false;
function refine() {
  if (!stream) return Promise.resolve();
  if (busy) { again = true; return busy; }
  busy = (async () => {
    try {
      do { again = false; await step(); } while (again);
    } catch (e) {
      fail(e);
    } finally {
      busy = null;
    }
  })();
  return busy;
}

async function idle() {
  while (busy || refineTimer) {
    if (busy) await busy;
    else await new Promise((r) => setTimeout(r, 20));
  }
}

let refineTimer = null;
function refineSoon(ms = 150) {
  clearTimeout(refineTimer);
  refineTimer = setTimeout(() => { refineTimer = null; refine(); }, ms);
}

async function orbit(degrees) {
  cam.yaw += degrees * Math.PI / 180;
  draw();
  await refine();
  await idle();
  draw();
  return hook.mesh;
}

function fail(e) {
  hook.state = 'error';
  hook.error = e.message || String(e);
  errorEl.textContent = hook.error;
}

// ---- input --------------------------------------------------------------------

const pointers = new Map();
let pinch = 0;
canvas.addEventListener('pointerdown', (e) => {
  canvas.setPointerCapture(e.pointerId);
  pointers.set(e.pointerId, [e.clientX, e.clientY]);
});
canvas.addEventListener('pointermove', (e) => {
  const p = pointers.get(e.pointerId);
  if (!p) return;
  if (pointers.size === 1) {
    cam.yaw -= (e.clientX - p[0]) * 0.01;
    cam.pitch = Math.max(-1.5, Math.min(1.5, cam.pitch + (e.clientY - p[1]) * 0.01));
  }
  pointers.set(e.pointerId, [e.clientX, e.clientY]);
  if (pointers.size === 2) {
    const [a, b] = [...pointers.values()];
    const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
    if (pinch) cam.distance = Math.max(1.2, Math.min(10, cam.distance * pinch / d));
    pinch = d;
  }
  redraw();
  refineSoon(250);
});
const release = (e) => {
  pointers.delete(e.pointerId);
  if (pointers.size < 2) pinch = 0;
  refineSoon();
};
canvas.addEventListener('pointerup', release);
canvas.addEventListener('pointercancel', release);
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  cam.distance = Math.max(1.2, Math.min(10, cam.distance * Math.exp(e.deltaY * 0.001)));
  redraw();
  refineSoon();
}, { passive: false });
budgetEl.addEventListener('input', () => { stats(); refineSoon(); });
lightAzEl.addEventListener('input', () => { redraw(); if (litSelectEl.checked) refineSoon(); });
lightElEl.addEventListener('input', () => { redraw(); if (litSelectEl.checked) refineSoon(); });
litSelectEl.addEventListener('change', () => refineSoon());
window.addEventListener('resize', redraw);

// ---- start --------------------------------------------------------------------

async function start() {
  setupGL();
  const url = new URL(FILE, location.href);
  stream = await open(url, { fetch: loggingFetch });
  hook.fileSize = stream.info.fileSize;
  hook.headSize = stream.info.headSize;
  // The head alone: the base mesh, shown at once.
  const base = stream.mesh();
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < base.positions.length; i += 3) {
    for (let c = 0; c < 3; c++) {
      lo[c] = Math.min(lo[c], base.positions[i + c]);
      hi[c] = Math.max(hi[c], base.positions[i + c]);
    }
  }
  cam.center = lo.map((x, c) => (x + hi[c]) / 2);
  cam.radius = Math.max(1e-6, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
  show(base);
  hook.state = 'base';
  await refine();
}

start().catch(fail);
