// srmesh.js - an ES module over the srmesh decoder built as WebAssembly
// (`make wasm`: build/wasm/srmesh.wasm, copied beside this file there).
//
//   import { open } from './srmesh.js';
//   const s = await open('https://example.org/bunny.srm');
//   const m = await s.refine({ view: [0, 0, 1], light: [1, 1, 1], budget: 20000 });
//   // m.positions (Float32Array, xyz), m.indices (Uint32Array, 3 per face)
//
// open() fetches the header and the head (header, base mesh, index part 0)
// by HTTP Range requests and sets up a decoder whose workspace lives in
// the module's memory, sized by the library's query. refine() does what
// `srmesh decode FILE --budget BYTES` does with the same view options:
// it asks the library's plan for index parts while they are worth their
// bytes, then for chunks, fetches their byte ranges (adjacent chunks
// merged, one request per range), feeds them and rebuilds the mesh. Each
// call spends up to `budget` bytes in all, head and earlier calls included,
// so a viewer calls it again with a larger budget or another view, and
// only the new bytes are fetched.
//
// Every request after the first carries If-Range with the first response's
// ETag (or Last-Modified), and ETags and sizes are compared, so bytes of
// two versions of a file are never mixed. Errors are thrown as Error with
// a message naming the fault.

const HEADER_MAX = 48;  // SRM_HEADER_MAX
const MODES = { uniform: 0, view: 1, light: 2 };
// The library's error texts (srm_error_string), which the module leaves out.
const ERRORS = {
  0: 'no error',
  1: 'input ends inside a field it must hold',
  2: 'corrupt input: a field holds an impossible value',
  3: 'bytes remain after a complete stream',
  4: 'workspace smaller than the size query asks for',
  5: 'invalid argument',
  6: 'valid input beyond a limit of this implementation',
  20: 'not a Draco stream (no "DRACO" magic)',
  21: 'unsupported Draco bitstream version (the profile needs 2.2)',
  22: 'unsupported Draco geometry: a point cloud, not a triangle mesh',
  23: 'unsupported Draco connectivity method or edgebreaker traversal',
  24: 'unsupported Draco feature: metadata',
  25: 'unsupported Draco attributes: the profile needs exactly one',
  26: 'unsupported Draco attribute: not POSITION float32 x 3',
  27: 'unsupported Draco attribute coding: positions not quantized',
  28: 'unsupported Draco prediction scheme for this connectivity method',
  29: 'unsupported Draco prediction transform (the profile needs wrap)',
  30: 'unsupported Draco quantization: bits outside 8..20',
  40: 'not an srmesh container (bad magic)',
  41: 'unsupported container or base-mesh profile version',
  42: 'CRC-32 mismatch: the header, base mesh or index is damaged',
  43: 'bytes fed are not whole chunks that come next for their trees',
  44: 'base mesh is not an oriented 2-manifold',
};

async function instantiate(source) {
  const imports = { env: { tan: Math.tan, pow: Math.pow } };
  if (source instanceof WebAssembly.Module) return WebAssembly.instantiate(source, imports);
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) {
    return (await WebAssembly.instantiate(source, imports)).instance;
  }
  const res = await fetch(source);
  if (!res.ok) throw new Error(`srmesh: cannot load the decoder module ${source}: HTTP ${res.status}`);
  if (WebAssembly.instantiateStreaming && /wasm/.test(res.headers.get('content-type') || '')) {
    return (await WebAssembly.instantiateStreaming(res, imports)).instance;
  }
  return (await WebAssembly.instantiate(await res.arrayBuffer(), imports)).instance;
}

class Stream {
  constructor(url, instance, fetchImpl) {
    this.url = url;
    this.ex = instance.exports;
    this.fetchImpl = fetchImpl;
    this.validator = null;   // the first response's ETag or Last-Modified
    this.etag = null;
    this.total = 0;          // the file's size from the first Content-Range
    this.fetched = 0;        // body bytes taken, all requests
    this.requests = 0;
    this.info = null;
  }

  fail(what, code) {
    throw new Error(`srmesh: ${what}: ${ERRORS[code] || `error ${code}`}`);
  }

  // Bytes [offset, offset + size) into the module's transfer buffer.
  // shortOk: the file may end first (the header of a tiny file).
  async get(offset, size, what, shortOk = false) {
    const range = `${offset}-${offset + size - 1}`;
    const headers = { Range: `bytes=${range}` };
    if (this.validator) headers['If-Range'] = this.validator;
    let res;
    try {
      res = await this.fetchImpl(this.url, { headers, cache: 'no-store' });
    } catch (e) {
      throw new Error(`srmesh: cannot reach ${this.url}: ${e.cause ? e.cause.message || e.cause : e.message}`);
    }
    this.requests++;
    const drop = () => { if (res.body && res.body.cancel) res.body.cancel().catch(() => {}); };
    if (res.status === 200) {
      drop();
      if (this.validator) {
        throw new Error(`srmesh: ${this.url} changed on the server: it answered the request for ${what} ` +
                        `(bytes ${range}) with the whole file (200), so '${this.validator}' no longer ` +
                        `matches; the bytes held are not mixed with the new file`);
      }
      throw new Error(`srmesh: ${this.url}: the server ignores Range requests (it answered bytes ${range} ` +
                      `with 200 and the whole file, not 206 Partial Content)`);
    }
    if (res.status !== 206) {
      drop();
      throw new Error(`srmesh: ${this.url}: the server answered ${res.status} to the request for ${what} ` +
                      `(bytes ${range}), not 206 Partial Content`);
    }
    const cr = /^bytes (\d+)-(\d+)\/(\d+|\*)$/.exec(res.headers.get('content-range') || '');
    const first = cr ? Number(cr[1]) : -1, last = cr ? Number(cr[2]) : -1;
    const total = cr && cr[3] !== '*' ? Number(cr[3]) : 0;
    if (!cr || first !== offset || last < first || last > offset + size - 1 ||
        (last !== offset + size - 1 && !(shortOk && total && last + 1 === total))) {
      drop();
      throw new Error(`srmesh: ${this.url}: the server's Content-Range '${res.headers.get('content-range')}' ` +
                      `is not the bytes ${range} asked for ${what}`);
    }
    const etag = res.headers.get('etag');
    if (this.requests > 1) {
      if (this.etag && etag !== this.etag) {
        drop();
        throw new Error(`srmesh: ${this.url} changed on the server: its ETag was ${this.etag}, the response ` +
                        `for ${what} carries ${etag || 'none'}`);
      }
      if (total && this.total && total !== this.total) {
        drop();
        throw new Error(`srmesh: ${this.url} changed on the server: it was ${this.total} bytes, now ${total}`);
      }
    } else {
      this.total = total;
      this.etag = etag;
      const lm = res.headers.get('last-modified');
      this.validator = etag && !etag.startsWith('W/') ? etag : lm || null;
    }
    const want = last - first + 1;
    const bytes = new Uint8Array(await res.arrayBuffer());
    this.fetched += bytes.length;
    if (bytes.length !== want) {
      throw new Error(`srmesh: ${this.url}: short response for ${what}: ${bytes.length} of the ${want} ` +
                      `bytes ${range}`);
    }
    return bytes;
  }

  // Copies bytes into the module's transfer buffer (at least `room` bytes).
  put(bytes, room = bytes.length) {
    const ptr = this.ex.srmw_buffer(room);
    if (!ptr) throw new Error(`srmesh: no memory for ${room} bytes in the decoder module`);
    new Uint8Array(this.ex.memory.buffer, ptr, bytes.length).set(bytes);
    return ptr;
  }

  async start(level) {
    const ex = this.ex;
    ex.srmw_reset();
    const first = await this.get(0, HEADER_MAX, 'the header', true);
    this.put(first);
    let e = ex.srmw_read_header(first.length);
    if (e === 40 || (e === 1 && first.length < HEADER_MAX)) {
      throw new Error(`srmesh: ${this.url} is not an srmesh container`);
    }
    if (e) this.fail(`${this.url}: the header`, e);
    const headSize = ex.srmw_info(0), fileSize = ex.srmw_info(1);
    if (this.total && this.total !== fileSize) {
      throw new Error(`srmesh: ${this.url} is ${this.total} bytes on the server; its header says ${fileSize} ` +
                      `(truncated, or not the whole container)`);
    }
    // The head: the header's bytes, then the rest.
    const ptr = ex.srmw_buffer(headSize);
    if (!ptr) throw new Error(`srmesh: no memory for the head (${headSize} bytes)`);
    new Uint8Array(ex.memory.buffer, ptr, first.length).set(first);
    if (first.length < headSize) {
      const rest = await this.get(first.length, headSize - first.length, 'the head');
      new Uint8Array(ex.memory.buffer, ex.srmw_buffer(headSize) + first.length, rest.length).set(rest);
    }
    e = ex.srmw_init(level === undefined ? -1 : level);
    if (e === 42) this.fail(`${this.url}: the head (header, base mesh, index part 0) is damaged`, e);
    if (e) this.fail(`${this.url}: the head (header, base mesh, index part 0) does not decode`, e);
    this.info = {
      headSize, fileSize,
      levels: ex.srmw_info(2), layers: ex.srmw_info(3), segments: ex.srmw_info(4),
      headerSize: ex.srmw_info(5), version: ex.srmw_info(6),
      baseVertices: ex.srmw_info(7), baseFaces: ex.srmw_info(8),
      workspaceSize: ex.srmw_workspace_size(),
    };
    return this;
  }

  setView(o) {
    const a = new Float32Array(this.ex.memory.buffer, this.ex.srmw_view_args(), 32);
    a.fill(0);
    const vec = (name, v) => {
      if (!Array.isArray(v) || v.length !== 3 || !v.every(Number.isFinite)) {
        throw new Error(`srmesh: ${name} takes three finite numbers`);
      }
      return v;
    };
    const hasView = !!(o.view || o.camera);
    if (o.view && o.camera) throw new Error('srmesh: give view or camera, not both');
    if (o.view) {
      a.set(vec('view', o.view), 2);
      if (!o.view.some((x) => x !== 0)) throw new Error('srmesh: view must not be the zero vector');
    }
    if (o.camera) {
      const c = o.camera;
      a[1] = 1;
      a.set(vec('camera.eye', c.eye), 5);
      a.set(vec('camera.target', c.target), 8);
      a.set(c.up ? vec('camera.up', c.up) : [0, 1, 0], 11);
      a[14] = c.fov === undefined ? 45 : c.fov;
      a[15] = c.aspect === undefined ? 1 : c.aspect;
    }
    if (o.light) {
      a.set(vec('light', o.light), 16);
      if (!o.light.some((x) => x !== 0)) throw new Error('srmesh: light must not be the zero vector');
    }
    a[19] = o.lambda === undefined ? 0.5 : o.lambda;
    if (o.material) {
      const m = o.material;  // { ia, id, is, ka, kd, ks, m }
      a.set([m.ia, m.id, m.is, m.ka, m.kd, m.ks, m.m].map((x) => x || 0), 20);
    }
    let mode = o.mode === undefined ? (!hasView ? 0 : o.light ? 2 : 1) : MODES[o.mode];
    if (mode === undefined) throw new Error(`srmesh: mode takes uniform, view or light (got '${o.mode}')`);
    if (mode !== 0 && !hasView) throw new Error(`srmesh: mode ${o.mode} needs a view or a camera`);
    if (mode === 2 && !o.light) throw new Error('srmesh: mode light needs a light');
    a[0] = mode;
  }

  // Spends up to `budget` bytes in all (head and earlier calls included;
  // default: the whole file) for the view, and returns the mesh.
  async refine(o = {}) {
    const ex = this.ex;
    const budget = o.budget === undefined ? this.info.fileSize : o.budget;
    if (!(budget >= 0)) throw new Error('srmesh: budget takes a byte count');
    const held = ex.srmw_status(1);
    if (budget < held) {
      throw new Error(`srmesh: the budget is below the head and what is held: ${held} bytes`);
    }
    let left = budget - held;
    const ranges = [];
    for (;;) {
      this.setView(o);  // the memory may have grown: write the view each time
      let e = ex.srmw_plan(left);
      if (e) this.fail('planning the next fetch', e);
      const partSize = ex.srmw_plan_result(1);
      if (!partSize) break;
      const partOffset = ex.srmw_plan_result(0);
      const part = ex.srmw_status(0);
      const bytes = await this.get(partOffset, partSize, `index part ${part}`);
      this.put(bytes);
      e = ex.srmw_feed(partOffset, bytes.length);
      if (e) this.fail(`index part ${part} (bytes ${partOffset}-${partOffset + partSize - 1})`, e);
      ranges.push({ offset: partOffset, size: partSize, part });
      left -= partSize;
    }
    const n = ex.srmw_plan_result(3);
    const chosen = [];
    for (let i = 0; i < n; i++) chosen.push({ offset: ex.srmw_range_offset(i), size: ex.srmw_range_size(i) });
    for (const r of chosen) {
      const bytes = await this.get(r.offset, r.size, 'chunks');
      this.put(bytes);
      const e = ex.srmw_feed(r.offset, bytes.length);
      if (e) this.fail(`the chunks at bytes ${r.offset}-${r.offset + r.size - 1}`, e);
      ranges.push(r);
    }
    const m = this.mesh();
    m.ranges = ranges;
    return m;
  }

  // The mesh from what is held, as fresh typed arrays.
  mesh() {
    const ex = this.ex;
    const e = ex.srmw_reconstruct();
    if (e) this.fail('rebuilding the mesh', e);
    const nv = ex.srmw_mesh_vertices(), nf = ex.srmw_mesh_faces(), buf = ex.memory.buffer;
    return {
      level: ex.srmw_mesh_level(),
      vertices: nv,
      faces: nf,
      positions: new Float32Array(buf, ex.srmw_mesh_positions(), 3 * nv).slice(),
      gridPositions: new Int32Array(buf, ex.srmw_mesh_grid_positions(), 3 * nv).slice(),
      indices: new Uint32Array(buf, ex.srmw_mesh_indices(), 3 * nf).slice(),
      bytesHeld: ex.srmw_status(1),
      partsHeld: ex.srmw_status(0),
      chunksHeld: ex.srmw_status(2),
      fetched: this.fetched,
      requests: this.requests,
    };
  }
}

// Opens a container at `url`: fetches its header and head and returns a
// stream whose refine() fetches and rebuilds. Options: level (default the
// finest), wasm (the module: a URL, bytes or a WebAssembly.Module; default
// srmesh.wasm beside this file), fetch (a fetch function; default the
// global one).
export async function open(url, options = {}) {
  const instance = await instantiate(options.wasm || new URL('./srmesh.wasm', import.meta.url));
  const s = new Stream(String(url), instance, options.fetch || globalThis.fetch.bind(globalThis));
  return s.start(options.level);
}
