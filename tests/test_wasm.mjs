// test_wasm.mjs - the WebAssembly decoder and its ES module (srmesh.js)
// against the C library: the mesh refine() rebuilds must be, vertex for
// vertex and face for face, the one `srmesh decode --budget` writes as PLY
// for the same options, from as many bytes.
//
//   node tests/test_wasm.mjs --module DIR --check-exports
//   node tests/test_wasm.mjs --module DIR (--file F.srm | --url URL) --ply EXPECTED.ply
//        --bytes N --opts JSON [--first JSON]
//   node tests/test_wasm.mjs --module DIR --file F.srm --faults
//
// DIR holds srmesh.wasm and srmesh.js. With --file the container is served
// from memory by a fetch() that answers Range requests as a static server
// does (206, Content-Range, an ETag); with --url by the network.
import { readFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { pathToFileURL } from 'node:url';
import path from 'node:path';

const args = {};
for (let i = 2; i < process.argv.length; i++) {
  const a = process.argv[i];
  if (!a.startsWith('--')) throw new Error(`unexpected argument ${a}`);
  const next = process.argv[i + 1];
  if (next === undefined || next.startsWith('--')) args[a.slice(2)] = true;
  else { args[a.slice(2)] = next; i++; }
}
const dir = path.resolve(args.module || 'build/wasm');
const wasmBytes = readFileSync(path.join(dir, 'srmesh.wasm'));
const { open } = await import(pathToFileURL(path.join(dir, 'srmesh.js')).href);

function fail(msg) {
  console.error(`test_wasm: FAIL: ${msg}`);
  process.exit(1);
}

// A static file server in memory. Options: ignoreRange (answer 200),
// short (bodies after the first a byte short of their Content-Range),
// replaceAfter (a new file, new ETag, after that many requests).
function memoryServer(file, opt = {}) {
  let requests = 0, data = file, etag = '"v1"';
  const fetchImpl = async (url, init) => {
    requests++;
    if (opt.replaceAfter !== undefined && requests > opt.replaceAfter) {
      data = opt.replacement;
      etag = '"v2"';
    }
    const h = init && init.headers ? init.headers : {};
    const m = /^bytes=(\d+)-(\d+)$/.exec(h.Range || '');
    const ifRange = h['If-Range'];
    if (opt.ignoreRange || !m || (ifRange && ifRange !== etag)) {
      return new Response(data, { status: 200, headers: { ETag: etag } });
    }
    const first = Number(m[1]);
    const last = Math.min(Number(m[2]), data.length - 1);
    if (first >= data.length) return new Response(null, { status: 416 });
    const end = opt.short && requests > 1 ? last : last + 1;  // a byte short
    return new Response(data.subarray(first, end), {
      status: 206,
      headers: { ETag: etag, 'Content-Range': `bytes ${first}-${last}/${data.length}` },
    });
  };
  return fetchImpl;
}

function readPly(file) {
  const buf = readFileSync(file);
  const end = buf.indexOf('end_header\n');
  const header = buf.subarray(0, end).toString();
  const nv = Number(/element vertex (\d+)/.exec(header)[1]);
  const nf = Number(/element face (\d+)/.exec(header)[1]);
  let at = end + 'end_header\n'.length;
  const positions = new Uint8Array(buf.buffer.slice(buf.byteOffset + at, buf.byteOffset + at + 12 * nv));
  at += 12 * nv;
  const indices = new Uint32Array(3 * nf);
  for (let f = 0; f < nf; f++, at += 13) {
    if (buf[at] !== 3) throw new Error(`${file}: face ${f} is not a triangle`);
    for (let k = 0; k < 3; k++) indices[3 * f + k] = buf.readUInt32LE(at + 1 + 4 * k);
  }
  return { nv, nf, positions, indices };
}

const sha = (a) => createHash('sha256').update(new Uint8Array(a.buffer, a.byteOffset, a.byteLength)).digest('hex').slice(0, 16);

if (args['check-exports']) {
  const mod = new WebAssembly.Module(wasmBytes);
  const exports = WebAssembly.Module.exports(mod).map((e) => e.name);
  const want = ['memory', 'srmw_reset', 'srmw_buffer', 'srmw_read_header', 'srmw_info', 'srmw_init', 'srmw_plan',
    'srmw_plan_result', 'srmw_range_offset', 'srmw_range_size', 'srmw_feed', 'srmw_status', 'srmw_reconstruct',
    'srmw_mesh_positions', 'srmw_mesh_indices', 'srmw_mesh_grid_positions', 'srmw_view_args'];
  const missing = want.filter((n) => !exports.includes(n));
  if (missing.length) fail(`the module lacks exports ${missing.join(', ')}`);
  const imports = WebAssembly.Module.imports(mod).map((i) => `${i.module}.${i.name}`);
  if (imports.join(' ') !== 'env.tan env.pow') fail(`the module imports ${imports.join(' ')}, not env.tan env.pow`);
  if (wasmBytes.length > 65536) fail(`the module is ${wasmBytes.length} bytes, over 64 KiB`);
  console.log(`test_wasm: module ${wasmBytes.length} bytes, ${exports.length} exports, imports ${imports.join(' ')}`);
  process.exit(0);
}

if (args.faults) {
  const file = new Uint8Array(readFileSync(args.file));
  const expectThrow = async (name, pattern, f) => {
    try {
      await f();
    } catch (e) {
      if (!pattern.test(e.message)) fail(`${name}: the message '${e.message}' does not match ${pattern}`);
      console.log(`test_wasm: ${name}: ${e.message.slice(0, 100)}`);
      return;
    }
    fail(`${name}: no error`);
  };
  const wasm = wasmBytes;
  await expectThrow('Range ignored', /ignores Range requests/, () =>
    open('mem:', { wasm, fetch: memoryServer(file, { ignoreRange: true }) }));
  await expectThrow('not a container', /is not an srmesh container/, () =>
    open('mem:', { wasm, fetch: memoryServer(new TextEncoder().encode('x'.repeat(300))) }));
  const damaged = file.slice();
  damaged[60] ^= 0xff;
  await expectThrow('damaged head', /head .* is damaged: CRC-32 mismatch/, () =>
    open('mem:', { wasm, fetch: memoryServer(damaged) }));
  await expectThrow('truncated file', /truncated, or not the whole container/, () =>
    open('mem:', { wasm, fetch: memoryServer(file.subarray(0, 200)) }));
  const bigger = new Uint8Array(file.length + 1);
  bigger.set(file);
  await expectThrow('file replaced', /changed on the server/, async () => {
    const s = await open('mem:', { wasm, fetch: memoryServer(file, { replaceAfter: 2, replacement: bigger }) });
    await s.refine({ budget: file.length });
  });
  await expectThrow('short response', /short response for the head: \d+ of the \d+ bytes/, () =>
    open('mem:', { wasm, fetch: memoryServer(file, { short: true }) }));
  await expectThrow('server down', /cannot reach/, () =>
    open('mem:', { wasm, fetch: async () => { throw new TypeError('fetch failed'); } }));
  process.exit(0);
}

// One case: the mesh against the C library's PLY, the bytes against its count.
const opts = JSON.parse(args.opts || '{}');
const expected = readPly(args.ply);
let s;
if (args.url) {
  s = await open(args.url, { wasm: wasmBytes, level: opts.level });
} else {
  const file = new Uint8Array(readFileSync(args.file));
  s = await open('mem:', { wasm: wasmBytes, fetch: memoryServer(file), level: opts.level });
}
// --first JSON: a refine before the one compared (a viewer's earlier step).
if (args.first) await s.refine(JSON.parse(args.first));
const t0 = performance.now();
const m = await s.refine(opts);
const ms = performance.now() - t0;
if (m.vertices !== expected.nv || m.faces !== expected.nf) {
  fail(`${m.vertices} vertices and ${m.faces} faces; the C library gives ${expected.nv} and ${expected.nf}`);
}
const got = new Uint8Array(m.positions.buffer);
if (Buffer.compare(Buffer.from(got), Buffer.from(expected.positions)) !== 0) {
  let i = 0;
  while (got[i] === expected.positions[i]) i++;
  fail(`positions differ from the C library's from vertex ${Math.floor(i / 12)} on (${JSON.stringify(opts)})`);
}
for (let i = 0; i < expected.indices.length; i++) {
  if (m.indices[i] !== expected.indices[i]) fail(`face ${Math.floor(i / 3)} differs from the C library's`);
}
if (args.bytes !== undefined && m.fetched !== Number(args.bytes)) {
  fail(`fetched ${m.fetched} bytes; the C library's choice is ${args.bytes}`);
}
if (opts.budget !== undefined && m.fetched > opts.budget) fail(`fetched ${m.fetched} bytes over a budget of ${opts.budget}`);
console.log(`test_wasm: ${JSON.stringify(opts)}: ${m.vertices} vertices, ${m.faces} faces, ${m.fetched} bytes in ` +
            `${m.requests} requests, positions ${sha(m.positions)} = C library's; refine ${ms.toFixed(1)} ms`);
