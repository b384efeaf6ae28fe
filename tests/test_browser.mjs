// test_browser.mjs - the web viewer (examples/web) in headless Chromium,
// driven by puppeteer-core, against a server that serves it and a
// container (scripts/test-browser.sh starts nginx for it).
//
//   node tests/test_browser.mjs --url URL --chromium PATH --srmesh SRMESH --file F.srm
//        --budget BYTES --out DIR --modules DIR [--degrees D1,D2,...] [--screenshot F.png]
//
// Checks that the page loads and its first picture has object pixels;
// that each orbit sends new Range requests and changes the picture; that
// every response is 206 and the bytes fetched stay within the budget; and
// that the vertices and faces the page rebuilt hash to the same value as
// the mesh `srmesh decode` writes after the same steps (srmesh select
// --save for each view but the last, then decode --have). Writes the
// page's steps and request log to DIR/page.json.
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const args = {};
for (let i = 2; i < process.argv.length; i++) {
  const a = process.argv[i];
  if (!a.startsWith('--')) throw new Error(`unexpected argument ${a}`);
  args[a.slice(2)] = process.argv[++i];
}
for (const need of ['url', 'chromium', 'srmesh', 'file', 'budget', 'out', 'modules']) {
  if (!args[need]) throw new Error(`give --${need}`);
}
const budget = Number(args.budget);
// Orbits by these angles in turn (the last brings the camera near its start).
const turns = (args.degrees || '45,-90,60').split(',').map(Number);
const orbits = turns.length;
mkdirSync(args.out, { recursive: true });

// puppeteer-core from the node_modules the script installs (not a dependency
// of the project's own code).
const require = createRequire(path.resolve(args.modules, 'package.json'));
const puppeteer = require('puppeteer-core');

let failures = 0;
function check(ok, what) {
  if (ok) console.log(`test_browser: ok: ${what}`);
  else { console.error(`test_browser: FAIL: ${what}`); failures++; }
  return ok;
}

// FNV-1a (32 bits), as viewer.js computes it.
function fnv1a(...buffers) {
  let h = 0x811c9dc5;
  for (const b of buffers) for (let i = 0; i < b.length; i++) h = Math.imul(h ^ b[i], 0x01000193);
  return (h >>> 0).toString(16).padStart(8, '0');
}

// Positions then indices of a binary PLY as srmesh writes it.
function plyHash(file) {
  const buf = readFileSync(file);
  const end = buf.indexOf('end_header\n');
  const header = buf.subarray(0, end).toString();
  const nv = Number(/element vertex (\d+)/.exec(header)[1]);
  const nf = Number(/element face (\d+)/.exec(header)[1]);
  let at = end + 'end_header\n'.length;
  const positions = buf.subarray(at, at + 12 * nv);
  at += 12 * nv;
  const indices = Buffer.alloc(12 * nf);
  for (let f = 0; f < nf; f++, at += 13) buf.copy(indices, 12 * f, at + 1, at + 13);
  return { vertices: nv, faces: nf, hash: fnv1a(positions, indices) };
}

// Pixels of the canvas that are not the background, and a hash of them all.
async function picture(page) {
  return page.evaluate(() => {
    const v = window.srmeshViewer, p = v.readPixels(), bg = v.background;
    let object = 0, h = 0x811c9dc5;
    for (let i = 0; i < p.pixels.length; i += 4) {
      const d = Math.abs(p.pixels[i] - bg[0]) + Math.abs(p.pixels[i + 1] - bg[1]) + Math.abs(p.pixels[i + 2] - bg[2]);
      if (d > 12) object++;
      h = Math.imul(h ^ p.pixels[i], 0x01000193);
      h = Math.imul(h ^ p.pixels[i + 1], 0x01000193);
      h = Math.imul(h ^ p.pixels[i + 2], 0x01000193);
    }
    return { width: p.width, height: p.height, object, hash: (h >>> 0).toString(16), pixels: p.pixels };
  });
}

function changed(a, b) {
  let n = 0;
  for (let i = 0; i < a.pixels.length; i += 4) {
    if (Math.abs(a.pixels[i] - b.pixels[i]) + Math.abs(a.pixels[i + 1] - b.pixels[i + 1]) +
        Math.abs(a.pixels[i + 2] - b.pixels[i + 2]) > 12) n++;
  }
  return n;
}

const t0 = Date.now();
const browser = await puppeteer.launch({
  executablePath: args.chromium,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--disable-dev-shm-usage', '--no-first-run', '--window-size=800,640'],
});
let page;
try {
  page = await browser.newPage();
  await page.setViewport({ width: 800, height: 640 });
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(e.message));
  // The browser's own record of the container's responses.
  const network = [];
  page.on('response', (r) => {
    if (/\.srm(\?|$)/.test(r.url())) {
      network.push({ status: r.status(), range: r.request().headers().range, contentRange: r.headers()['content-range'] });
    }
  });

  await page.goto(`${args.url}/?budget=${budget}`, { waitUntil: 'load' });
  await page.waitForFunction(() => ['base', 'refined', 'error'].includes(window.srmeshViewer.state), { timeout: 20000 });
  const first = await picture(page);
  const firstMs = Date.now() - t0;
  const error0 = await page.evaluate(() => window.srmeshViewer.error);
  if (!check(!error0, `the page opens the container${error0 ? `: ${error0}` : ''}`)) throw new Error(error0);
  check(first.object > first.width * first.height * 0.02,
        `the first picture has object pixels: ${first.object} of ${first.width * first.height} (${firstMs} ms after launch)`);

  await page.evaluate(() => window.srmeshViewer.idle());
  let before = await picture(page);
  let requests = (await page.evaluate(() => window.srmeshViewer.requests.length));
  check(requests >= 3, `the first view fetched the head and chunks: ${requests} requests`);
  for (let k = 0; k < orbits; k++) {
    const degrees = turns[k];
    await page.evaluate((d) => window.srmeshViewer.orbit(d), degrees);
    const after = await picture(page);
    const n = await page.evaluate(() => window.srmeshViewer.requests.length);
    check(n > requests, `orbit ${k + 1} by ${degrees} degrees sent new Range requests: ${n - requests}`);
    const diff = changed(before, after);
    check(diff > after.width * after.height * 0.005, `orbit ${k + 1} changed the picture: ${diff} pixels`);
    requests = n;
    before = after;
  }
  if (args.screenshot) {
    await page.screenshot({ path: args.screenshot });
    console.log(`test_browser: screenshot ${args.screenshot}`);
  }

  const v = await page.evaluate(() => {
    const h = window.srmeshViewer;
    return { steps: h.steps, requests: h.requests, mesh: h.mesh, fetched: h.fetched, fileSize: h.fileSize,
             headSize: h.headSize, budget: h.budget, error: h.error };
  });
  writeFileSync(path.join(args.out, 'page.json'), JSON.stringify(v, null, 1));
  check(!v.error, `no error on the page${v.error ? `: ${v.error}` : ''}`);
  check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? `: ${consoleErrors.join('; ')}` : ''}`);
  check(v.budget === budget, `the page's budget is the one asked for: ${v.budget}`);
  const statuses = [...new Set(v.requests.map((r) => r.status))];
  check(v.requests.every((r) => r.status === 206 && /^bytes=\d+-\d+$/.test(r.range || '')),
        `all ${v.requests.length} container requests are single Range requests answered 206 (statuses ${statuses})`);
  check(network.length === v.requests.length && network.every((r) => r.status === 206),
        `the browser saw the same ${network.length} responses, all 206`);
  const sum = v.requests.reduce((a, r) => a + r.bytes, 0);
  check(sum === v.fetched, `the request log's bytes add up to the bytes fetched: ${sum}`);
  check(v.fetched <= budget, `${v.fetched} bytes fetched of ${v.fileSize}, within the budget of ${budget}`);
  check(v.steps.length === orbits + 1, `one refinement for each view: ${v.steps.length}`);

  // The same steps with the command line: select --save for each view
  // but the last, decode --have for the last.
  const cli = (o) => {
    const c = o.camera;
    const a = ['--camera', [...c.eye, ...c.target].join(','), '--up', c.up.join(','), '--fov', String(c.fov),
               '--aspect', String(c.aspect), '--mode', o.mode];
    if (o.light) a.push('--light', o.light.join(','));
    return a;
  };
  let have = null;
  v.steps.forEach((s, i) => {
    const haveArgs = have ? ['--have', have] : [];
    if (i + 1 < v.steps.length) {
      const state = path.join(args.out, `step-${i + 1}.state`);
      execFileSync(args.srmesh, ['select', args.file, ...haveArgs, '--budget', String(s.budget - s.heldBefore),
                                 ...cli(s), '--save', state], { stdio: ['ignore', 'ignore', 'inherit'] });
      have = state;
    } else {
      const ply = path.join(args.out, 'decode.ply');
      const out = execFileSync(args.srmesh, ['decode', args.file, ...haveArgs, '--budget', String(s.budget), ...cli(s),
                                             '-o', ply], { encoding: 'utf8' });
      const bytes = Number((/^bytes *(\d+) of/m.exec(out) || [])[1]);
      check(bytes === s.heldAfter, `srmesh decode holds as many bytes after the same steps: ${bytes}`);
      const want = plyHash(ply);
      check(want.vertices === v.mesh.vertices && want.faces === v.mesh.faces,
            `the page's mesh has srmesh decode's ${want.vertices} vertices and ${want.faces} faces`);
      check(want.hash === v.mesh.hash,
            `the page's rebuilt vertices and faces hash to srmesh decode's: ${v.mesh.hash} (decode ${want.hash})`);
    }
  });
  console.log(`test_browser: ${Date.now() - t0} ms in all`);
} catch (e) {
  console.error(`test_browser: FAIL: ${e.message}`);
  failures++;
} finally {
  await browser.close();
}
process.exit(failures ? 1 : 0);
