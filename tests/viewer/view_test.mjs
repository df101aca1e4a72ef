// The viewer in a real browser: Debian's chromium, headless, driven by puppeteer-core.
//   node tests/viewer/view_test.mjs PNSIMP_CLI WORK_DIR
// 1. `pnsimp view` of a generated torus and its simplified base loads with no console error.
// 2. The points the page's vertex shader evaluates (read back by transform feedback) match
//    `pnsimp tessellate` of the same base within 1e-6 of the diagonal, at N = 1, 2, 3, 5, 8, 16,
//    and neighbouring patches give the same points bit for bit (the distinct points are exactly
//    tessellate's vertices).
// 3. Each view draws something: a screenshot differs from the background in a share of pixels.
// 4. From pnsimp render's cameras, with normals as colours, the page's pictures agree with
//    `pnsimp render` of the same tessellation (coverage in 99 % of the pixels, colour within
//    12/255 in 95 % of those both cover).
// Exits 0 when all hold; a failure names the check. Skips (exit 77) only when there is no browser.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';

const [cli, work] = process.argv.slice(2);
const browserPath = process.env.PNSIMP_CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(browserPath)) {
  console.log(`SKIP: no browser at ${browserPath} (scripts/install-deps.sh installs Debian's chromium)`);
  process.exit(77);
}
const { default: puppeteer } = await import('puppeteer-core');
fs.mkdirSync(work, { recursive: true });
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
const run = (...args) => execFileSync(cli, args, { encoding: 'utf8' });

// A torus (R = 1, r = 0.35), 64 × 32 quads, as OBJ.
const torus = path.join(work, 'torus.obj');
{
  const nu = 64, nv = 32, lines = [];
  for (let i = 0; i < nu; ++i)
    for (let j = 0; j < nv; ++j) {
      const u = (2 * Math.PI * i) / nu, v = (2 * Math.PI * j) / nv;
      lines.push(`v ${(1 + 0.35 * Math.cos(v)) * Math.cos(u)} ${(1 + 0.35 * Math.cos(v)) * Math.sin(u)} ${0.35 * Math.sin(v)}`);
    }
  const id = (i, j) => ((i % nu) * nv + (j % nv)) + 1;
  for (let i = 0; i < nu; ++i)
    for (let j = 0; j < nv; ++j) {
      lines.push(`f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}`);
      lines.push(`f ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
    }
  fs.writeFileSync(torus, lines.join('\n') + '\n');
}
// A box 2 × 1 × 1, each side a grid of 8 segments per unit: its base keeps its creases (split
// vertices, flagged edges), which the shader evaluates by the positional rule.
const box = path.join(work, 'box.obj');
{
  const lines = [], index = new Map();
  const vertex = (p) => {
    const k = p.map((x) => x.toFixed(6)).join(' ');
    if (!index.has(k)) { index.set(k, index.size + 1); lines.push(`v ${k}`); }
    return index.get(k);
  };
  const size = [2, 1, 1];
  for (let axis = 0; axis < 3; ++axis)
    for (const side of [0, 1]) {
      const a = (axis + 1) % 3, b = (axis + 2) % 3, na = 8 * size[a], nb = 8 * size[b];
      for (let i = 0; i < na; ++i)
        for (let j = 0; j < nb; ++j) {
          const q = (di, dj) => { const p = [0, 0, 0]; p[axis] = side * size[axis]; p[a] = ((i + di) / na) * size[a]; p[b] = ((j + dj) / nb) * size[b]; return vertex(p); };
          const [v00, v10, v11, v01] = [q(0, 0), q(1, 0), q(1, 1), q(0, 1)];
          lines.push(side ? `f ${v00} ${v10} ${v11}` : `f ${v00} ${v11} ${v10}`, side ? `f ${v00} ${v11} ${v01}` : `f ${v00} ${v01} ${v11}`);
        }
    }
  fs.writeFileSync(box, lines.join('\n') + '\n');
}
// An RGB PNG (for the textured plane below): zlib from Node, CRC-32 as the PNG spec gives it.
function png(w, h, rgb) {
  const crcTable = Array.from({ length: 256 }, (_, n) => { let c = n; for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1; return c >>> 0; });
  const crc = (buf) => { let c = 0xffffffff; for (const b of buf) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8); return (c ^ 0xffffffff) >>> 0; };
  const chunk = (type, body) => {
    const head = Buffer.alloc(4); head.writeUInt32BE(body.length);
    const tail = Buffer.alloc(4); tail.writeUInt32BE(crc(Buffer.concat([Buffer.from(type), body])));
    return Buffer.concat([head, Buffer.from(type), body, tail]);
  };
  const raw = Buffer.alloc((3 * w + 1) * h);
  for (let y = 0; y < h; ++y) for (let x = 0; x < w; ++x) Buffer.from(rgb(x, y)).copy(raw, (3 * w + 1) * y + 1 + 3 * x);
  const ihdr = Buffer.alloc(13); ihdr.writeUInt32BE(w, 0); ihdr.writeUInt32BE(h, 4); ihdr.set([8, 2, 0, 0, 0], 8);
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', zlib.deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]);
}
// A bump over the unit square with uv = (x, y), vertex colours (0.6 + 0.4x, 0.6 + 0.4y, 1) and
// a material whose texture has four quadrants (uv's v up): red, green (bottom), blue, yellow (top).
const quadrants = { red: [220, 30, 30], green: [30, 200, 30], blue: [30, 30, 220], yellow: [220, 220, 30] };
const plane = path.join(work, 'plane.obj');
{
  fs.writeFileSync(path.join(work, 'quadrants.png'), png(64, 64, (x, y) => {
    const right = x >= 32, top = y < 32;  // image row 0 is the top: v = 1
    return quadrants[top ? (right ? 'yellow' : 'blue') : (right ? 'green' : 'red')];
  }));
  fs.writeFileSync(path.join(work, 'plane.mtl'), 'newmtl quads\nKd 1 1 1\nmap_Kd quadrants.png\n');
  const n = 24, lines = ['mtllib plane.mtl'];
  for (let j = 0; j <= n; ++j)
    for (let i = 0; i <= n; ++i) {
      const x = i / n, y = j / n;
      lines.push(`v ${x} ${y} ${0.15 * Math.sin(Math.PI * x) * Math.sin(Math.PI * y)} ${0.6 + 0.4 * x} ${0.6 + 0.4 * y} 1`);
    }
  for (let j = 0; j <= n; ++j) for (let i = 0; i <= n; ++i) lines.push(`vt ${i / n} ${j / n}`);
  lines.push('usemtl quads');
  const id = (i, j) => j * (n + 1) + i + 1;
  for (let j = 0; j < n; ++j)
    for (let i = 0; i < n; ++i) {
      const [a, b, c, d] = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
      lines.push(`f ${a}/${a} ${b}/${b} ${c}/${c}`, `f ${a}/${a} ${c}/${c} ${d}/${d}`);
    }
  fs.writeFileSync(plane, lines.join('\n') + '\n');
}
const base = path.join(work, 'base.ply'), boxBase = path.join(work, 'box_base.ply'), planeBase = path.join(work, 'plane_base.obj');
run('simplify', torus, '-o', base, '--faces', '300', '-q');
run('simplify', box, '-o', boxBase, '--faces', '200', '-q');
run('simplify', plane, '-o', planeBase, '--faces', '150', '-q');
const page = path.join(work, 'view.html'), boxPage = path.join(work, 'box.html'), planePage = path.join(work, 'plane.html');
run('view', torus, base, '-o', page, '-q');
run('view', box, boxBase, '-o', boxPage, '-q');
run('view', plane, planeBase, '-o', planePage, '-q');
// The vertices of an OBJ (x y z [r g b]) with the texture coordinates its faces give them.
function readObj(file) {
  const v = [], vt = [], uvOf = new Map();
  for (const line of fs.readFileSync(file, 'utf8').split('\n')) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'v') v.push(w.slice(1).map(Number));
    else if (w[0] === 'vt') vt.push(w.slice(1, 3).map(Number));
    else if (w[0] === 'f') for (const c of w.slice(1)) { const [a, b] = c.split('/').map(Number); uvOf.set(a - 1, vt[b - 1]); }
  }
  return v.map((p, i) => ({ p: p.slice(0, 3), color: p.length >= 6 ? p.slice(3, 6) : null, uv: uvOf.get(i) }));
}

function readAsciiPly(file) {
  const text = fs.readFileSync(file, 'utf8');
  const end = text.indexOf('end_header\n');
  const header = text.slice(0, end);
  const V = Number(/element vertex (\d+)/.exec(header)[1]);
  const rows = text.slice(end + 11).split('\n');
  const p = new Float64Array(3 * V);
  for (let v = 0; v < V; ++v) {
    const x = rows[v].trim().split(/\s+/).map(Number);
    p.set([x[0], x[1], x[2]], 3 * v);
  }
  return p;
}
function diagonalOf(p) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i += 3) for (let c = 0; c < 3; ++c) { lo[c] = Math.min(lo[c], p[i + c]); hi[c] = Math.max(hi[c], p[i + c]); }
  return Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}
// A lookup of the points of `b` (flat x, y, z): nearest(p) gives the index (into b, a multiple
// of 3) and distance of the nearest point within `cell`, or null (a grid of cell `cell`).
function pointGrid(b, cell) {
  const key = (p, d) => `${Math.floor(p[0] / cell) + d[0]},${Math.floor(p[1] / cell) + d[1]},${Math.floor(p[2] / cell) + d[2]}`;
  const grid = new Map();
  for (let i = 0; i < b.length; i += 3) {
    const k = key([b[i], b[i + 1], b[i + 2]], [0, 0, 0]);
    if (!grid.has(k)) grid.set(k, []);
    grid.get(k).push(i);
  }
  return (p) => {
    let best = null;
    for (let dx = -1; dx <= 1; ++dx) for (let dy = -1; dy <= 1; ++dy) for (let dz = -1; dz <= 1; ++dz)
      for (const j of grid.get(key(p, [dx, dy, dz])) || []) {
        const d = Math.hypot(p[0] - b[j], p[1] - b[j + 1], p[2] - b[j + 2]);
        if (!best || d < best.distance) best = { index: j, distance: d };
      }
    return best;
  };
}
// The farthest any point of `a` is from its nearest point of `b` (only distances below `cell` are
// resolved exactly, larger ones come out as Infinity).
function farthestNearest(a, b, cell) {
  const nearest = pointGrid(b, cell);
  let worst = 0;
  for (let i = 0; i < a.length; i += 3) {
    const n = nearest([a[i], a[i + 1], a[i + 2]]);
    worst = Math.max(worst, n ? n.distance : Infinity);
  }
  return worst;
}

const browser = await puppeteer.launch({
  executablePath: browserPath, headless: true,
  // SwiftShader, the browser's own software GPU: WebGL2 with no GPU and no display.
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=900,700'],
});
try {
  const tab = await browser.newPage();
  await tab.setViewport({ width: 900, height: 700 });
  const errors = [];
  tab.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warn') errors.push(`${m.type()}: ${m.text()}`); });
  tab.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  tab.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  const requests = [];
  tab.on('request', (r) => requests.push(r.url()));
  await tab.goto('file://' + path.resolve(page), { waitUntil: 'load' });
  await tab.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  check(errors.length === 0, `the page loads with no console error${errors.length ? ': ' + errors.join(' | ') : ''}`);
  check(requests.every((u) => u.startsWith('file://') || u.startsWith('data:')), `no request leaves the file (${requests.length} requests)`);

  const distinct = (p) => {
    const set = new Set();
    for (let i = 0; i < p.length; i += 3) set.add(`${Math.fround(p[i])},${Math.fround(p[i + 1])},${Math.fround(p[i + 2])}`);
    return set.size;
  };
  async function samePoints(label, baseFile) {
    for (const N of [1, 2, 3, 5, 8, 16]) {
      const tess = path.join(work, `${label}_tess${N}.ply`);
      run('tessellate', baseFile, '-o', tess, '--factor', String(N), '--ascii', '-q');
      const want = readAsciiPly(tess);
      const got = Float64Array.from(await tab.evaluate((n) => Array.from(window.pnsimpView.evaluate(0, n)), N));
      const diag = diagonalOf(want);
      const cell = 1e-4 * diag;
      const e = Math.max(farthestNearest(got, want, cell), farthestNearest(want, got, cell));
      check(e <= 1e-6 * diag, `${label}, N = ${N}: shader points within ${(e / diag).toExponential(2)} of the diagonal of tessellate's (bound 1e-6)`);
      // Shared edges evaluated the same way by both faces: as many distinct positions as tessellate's.
      const a = distinct(got), b = distinct(want);
      check(a === b, `${label}, N = ${N}: ${got.length / 3} evaluated points at ${a} distinct positions, tessellate's at ${b}`);
    }
  }
  await samePoints('torus', base);

  for (const mode of ['pn', 'flat', 'input', 'side']) {
    await tab.evaluate((m) => window.pnsimpView.setView({ mode: m, N: 8, heat: m === 'input' }), mode);
    const shot = path.join(work, `view-${mode}.png`);
    await tab.screenshot({ path: shot });
    const drawn = await tab.evaluate(() => {
      const c = document.getElementById('view');
      const g = c.getContext('webgl2');
      const px = new Uint8Array(c.width * c.height * 4);
      g.readPixels(0, 0, c.width, c.height, g.RGBA, g.UNSIGNED_BYTE, px);
      let n = 0;
      for (let i = 0; i < px.length; i += 4) if (px[i] < 250 || px[i + 1] < 250 || px[i + 2] < 250) ++n;
      return n / (c.width * c.height);
    });
    check(drawn > 0.05 && drawn < 0.9, `view "${mode}": ${(100 * drawn).toFixed(1)} % of the pixels drawn (${shot})`);
  }
  // Against `pnsimp render` of the same tessellation: its orthographic camera, normals as colours
  // (RGB = (n + 1) / 2, unlit) on white. A pixel agrees in coverage when both are background or
  // both are not; in colour when every channel is within 12 of 255.
  const W = 640, H = 480;
  for (const [view, N] of [['front', 4], ['auto', 8], ['left', 2]]) {
    const png = path.join(work, `render-${view}-${N}.png`);
    run('render', base, '-o', png, '--pn-factor', String(N), '--view', view, '--size', `${W}x${H}`, '--color', 'normals', '--no-lighting');
    await tab.evaluate((v, n, w, h) => window.pnsimpView.setView({ mode: 'pn', N: n, wire: false, shading: 'normals', render: { view: v, width: w, height: h } }), view, N, W, H);
    const cmp = await tab.evaluate(async (b64, w, h) => {
      const image = await createImageBitmap(new Blob([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], { type: 'image/png' }));
      const c2 = new OffscreenCanvas(w, h).getContext('2d');
      c2.drawImage(image, 0, 0);
      const ref = c2.getImageData(0, 0, w, h).data;
      const c = document.getElementById('view');
      const g = c.getContext('webgl2');
      if (c.width !== w || c.height !== h) return { error: `canvas ${c.width}x${c.height}` };
      const px = new Uint8Array(w * h * 4);
      g.readPixels(0, 0, w, h, g.RGBA, g.UNSIGNED_BYTE, px);
      let coverage = 0, both = 0, colour = 0, drawn = 0;
      for (let y = 0; y < h; ++y)
        for (let x = 0; x < w; ++x) {
          const i = 4 * ((h - 1 - y) * w + x), j = 4 * (y * w + x);  // GL rows are bottom-up
          const a = px[i] < 250 || px[i + 1] < 250 || px[i + 2] < 250, b = ref[j] < 250 || ref[j + 1] < 250 || ref[j + 2] < 250;
          drawn += b;
          if (a === b) ++coverage;
          if (a && b) {
            ++both;
            if (Math.max(Math.abs(px[i] - ref[j]), Math.abs(px[i + 1] - ref[j + 1]), Math.abs(px[i + 2] - ref[j + 2])) <= 12) ++colour;
          }
        }
      return { coverage: coverage / (w * h), colour: colour / Math.max(1, both), drawn: drawn / (w * h) };
    }, fs.readFileSync(png).toString('base64'), W, H);
    if (cmp.error) { check(false, `render comparison: ${cmp.error}`); continue; }
    check(cmp.drawn > 0.05 && cmp.coverage >= 0.99 && cmp.colour >= 0.95,
      `${view} view at N = ${N} against pnsimp render: coverage agrees in ${(100 * cmp.coverage).toFixed(2)} % of the pixels (bound 99 %), ` +
      `colour within 12/255 in ${(100 * cmp.colour).toFixed(2)} % of the pixels both cover (bound 95 %)`);
    await tab.screenshot({ path: path.join(work, `viewer-${view}-${N}.png`) });
  }
  await tab.evaluate(() => window.pnsimpView.setView({ render: null, shading: 'lit', wire: true }));

  await tab.goto('file://' + path.resolve(boxPage), { waitUntil: 'load' });
  await tab.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  await samePoints('box with creases', boxBase);

  // Attributes: the uv and colour the shader interpolates against tessellate's, point by point.
  await tab.goto('file://' + path.resolve(planePage), { waitUntil: 'load' });
  await tab.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  for (const N of [3, 8]) {
    const tess = path.join(work, `plane_tess${N}.obj`);
    run('tessellate', planeBase, '-o', tess, '--factor', String(N), '-q');
    const want = readObj(tess);
    const got = await tab.evaluate((n) => {
      const r = window.pnsimpView.evaluateAll(0, n);
      return { position: Array.from(r.position), uv: Array.from(r.uv), color: Array.from(r.color) };
    }, N);
    // Each shader point's tessellate vertex: the nearest, within 1e-6 (cells of 1e-4).
    const nearestIndex = pointGrid(want.flatMap((w) => w.p), 1e-4);
    const nearest = (p) => {
      const n = nearestIndex(p);
      return n && n.distance <= 1e-6 ? want[n.index / 3] : null;
    };
    let worstUv = 0, worstColor = 0, missing = 0;
    for (let k = 0; k < got.position.length / 3; ++k) {
      const w = nearest(got.position.slice(3 * k, 3 * k + 3));
      if (!w || !w.uv || !w.color) { ++missing; continue; }
      worstUv = Math.max(worstUv, Math.abs(w.uv[0] - got.uv[2 * k]), Math.abs(w.uv[1] - got.uv[2 * k + 1]));
      for (let c = 0; c < 3; ++c) worstColor = Math.max(worstColor, Math.abs(w.color[c] - got.color[4 * k + c]));
    }
    check(missing === 0 && worstUv <= 1e-6 && worstColor <= 1e-6,
      `textured plane, N = ${N}: shader uv within ${worstUv.toExponential(2)} and colours within ${worstColor.toExponential(2)} of tessellate's (bound 1e-6; ${missing} points unmatched)`);
  }
  // The texture, the right way up: from the front (+Z toward the viewer, +Y up), each quadrant's
  // centre is drawn in that quadrant's colour (times the vertex colour, lit).
  const dominant = { red: (c) => c[0] > 2 * c[1] && c[0] > 2 * c[2], green: (c) => c[1] > 2 * c[0] && c[1] > 2 * c[2],
    blue: (c) => c[2] > 2 * c[0] && c[2] > 2 * c[1], yellow: (c) => c[0] > 2 * c[2] && c[1] > 2 * c[2] };
  const seen = {};
  for (const mode of ['pn', 'input']) {
  await tab.evaluate((m) => window.pnsimpView.setView({ mode: m, N: 6, wire: false, heat: false, look: true, render: { view: 'front', width: 400, height: 400 } }), mode);
  await tab.screenshot({ path: path.join(work, `plane-textured-${mode}.png`) });
  for (const [name, uv] of [['red', [0.25, 0.25]], ['green', [0.75, 0.25]], ['blue', [0.25, 0.75]], ['yellow', [0.75, 0.75]]]) {
    const colour = await tab.evaluate((p) => {
      const [x, y] = window.pnsimpView.project(p);
      const c = document.getElementById('view'), g = c.getContext('webgl2'), px = new Uint8Array(4);
      g.readPixels(Math.round(x), c.height - 1 - Math.round(y), 1, 1, g.RGBA, g.UNSIGNED_BYTE, px);
      return Array.from(px.slice(0, 3));
    }, [uv[0], uv[1], 0.15 * Math.sin(Math.PI * uv[0]) * Math.sin(Math.PI * uv[1])]);
    check(dominant[name](colour), `textured plane, ${mode === 'pn' ? 'PN surface' : 'input'}: uv (${uv}) is drawn ${name} (${colour})`);
    (seen[name] = seen[name] || []).push(colour);
  }
  }
  // The same look on both: one shading for the input and the PN surface.
  const apart = Math.max(...Object.values(seen).map(([a, b]) => Math.max(...a.map((x, c) => Math.abs(x - b[c])))));
  check(apart <= 8, `textured plane: the input and the PN surface drawn alike at the quadrant centres (within ${apart}/255, bound 8)`);
  await tab.evaluate(() => window.pnsimpView.setView({ render: null }));
  await tab.evaluate(() => window.pnsimpView.setView({ mode: 'side', N: 6 }));
  await tab.screenshot({ path: path.join(work, 'box-side.png') });
  check(errors.length === 0, `no console error after every view${errors.length ? ': ' + errors.join(' | ') : ''}`);
} finally {
  await browser.close();
}
console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
