// Browser test of `lode view` (run by tests/browser/run_view_browser_test.sh through ctest):
// headless Debian chromium through playwright-core opens generated views and checks
//   1. a grid at mine coordinates (X ~ 500000, Y ~ 7000000) with a bump up and a dip down:
//      no console errors, the canvas is not blank, at a fixed camera (#camera=...) the bump is
//      drawn in the warm colours (positive displacement), the dip in the cold ones, the unmoved
//      grid in the neutral grey; the lines, points and outline layers draw their colours when shown;
//   2. `lode update --view` on a `lode generate` orebody: loads without console errors, not
//      blank, warm colour where the mesh passes through a control line.
// Usage: node view_browser_test.js LODE_BINARY WORK_DIR. Exit 0 pass, 1 fail.
'use strict';
const fs = require('fs');
const path = require('path');
const { execFileSync } = require('child_process');

const [lode, work] = process.argv.slice(2);
const viewerDir = path.resolve(__dirname, '../../viewer');
const { chromium } = require(path.join(viewerDir, 'node_modules/playwright-core'));
const WIDTH = 1000, HEIGHT = 700;
const X0 = 500000.25, Y0 = 7000000.5, Z0 = 250;

let failures = 0;
function check(ok, what) {
  console.log((ok ? 'ok     ' : 'FAILED ') + what);
  if (!ok) failures++;
}

function run(args) {
  return execFileSync(lode, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

// A 200 m x 200 m grid, 2 m step, z = 250, faces counter-clockwise seen from above. `after`
// raises a smooth bump of +8 m at (50, 100) and lowers a dip of -8 m at (150, 100), radius 25 m;
// every other vertex is written with the same text, so it keeps its bits.
function writeGrids(dir) {
  const n = 100, step = 2;
  const bump = (x, y, cx, cy) => {
    const r2 = ((x - cx) ** 2 + (y - cy) ** 2) / 625;
    return r2 < 1 ? 8 * (1 - r2) ** 2 : 0;
  };
  let v0 = '', v1 = '', f = '';
  for (let j = 0; j <= n; ++j)
    for (let i = 0; i <= n; ++i) {
      const x = i * step, y = j * step;
      const dz = bump(x, y, 50, 100) - bump(x, y, 150, 100);
      const line = (z) => `v ${(X0 + x).toFixed(3)} ${(Y0 + y).toFixed(3)} ${z.toFixed(3)}\n`;
      v0 += line(Z0);
      v1 += line(Z0 + dz);
    }
  const id = (i, j) => j * (n + 1) + i + 1;
  for (let j = 0; j < n; ++j)
    for (let i = 0; i < n; ++i) {
      f += `f ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}\n`;
      f += `f ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}\n`;
    }
  fs.writeFileSync(path.join(dir, 'before.obj'), v0 + f);
  fs.writeFileSync(path.join(dir, 'after.obj'), v1 + f);
  // A line across the grid, clear of both bumps.
  let csv = 'id,x,y,z\n';
  for (let k = 0; k <= 20; ++k) csv += `1,${(X0 + 10 * k).toFixed(3)},${(Y0 + 30).toFixed(3)},${Z0.toFixed(3)}\n`;
  fs.writeFileSync(path.join(dir, 'line.csv'), csv);
  // A few points (drillhole contacts, say) on the unmoved part.
  let pts = 'x,y,z\n';
  for (let k = 0; k < 5; ++k) pts += `${(X0 + 20 + 40 * k).toFixed(3)},${(Y0 + 170).toFixed(3)},${Z0.toFixed(3)}\n`;
  fs.writeFileSync(path.join(dir, 'points.csv'), pts);
}

async function open(browser, file, hash) {
  const page = await browser.newPage({ viewport: { width: WIDTH, height: HEIGHT }, deviceScaleFactor: 1 });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('page error: ' + e.message));
  const t0 = Date.now();
  await page.goto('file://' + file + (hash || ''));
  await page.waitForFunction(() => window.lode && (window.lode.loaded || window.lode.error), null, { timeout: 120000 });
  const error = await page.evaluate(() => window.lode.error);
  check(!error, `${path.basename(file)}: loads (${((Date.now() - t0) / 1000).toFixed(1)} s)` + (error ? ': ' + error : ''));
  return { page, errors };
}

// The canvas right after a render, read with WebGL's own readPixels (rows bottom-up).
async function pixels(page) {
  const img = await page.evaluate(() => {
    const p = window.lode.readPixels();
    let s = '';
    for (let i = 0; i < p.data.length; i += 0x8000) s += String.fromCharCode.apply(null, p.data.subarray(i, i + 0x8000));
    return { width: p.width, height: p.height, data: btoa(s) };
  });
  img.data = Buffer.from(img.data, 'base64');
  return img;
}

function at(img, x, y) {
  const xi = Math.round(x), yi = img.height - 1 - Math.round(y);
  const o = 4 * (yi * img.width + xi);
  return [img.data[o], img.data[o + 1], img.data[o + 2]];
}

// The median colour of a 5x5 block around (x, y), channel by channel.
function around(img, x, y) {
  const cs = [];
  for (let dy = -2; dy <= 2; ++dy) for (let dx = -2; dx <= 2; ++dx) cs.push(at(img, x + dx, y + dy));
  return [0, 1, 2].map((k) => cs.map((c) => c[k]).sort((a, b) => a - b)[12]);
}

const BG = [244, 244, 242];
const isBackground = (c) => c.every((v, k) => Math.abs(v - BG[k]) <= 6);
const isWarm = (c) => c[0] - c[2] > 50 && c[0] - c[1] > 40;
const isCold = (c) => c[2] - c[0] > 50 && c[2] - c[1] > 30;
const isNeutral = (c) => Math.max(...c) - Math.min(...c) < 16 && !isBackground(c) && c[0] > 60;
const count = (img, pred) => {
  let n = 0;
  for (let o = 0; o < img.data.length; o += 4) if (pred([img.data[o], img.data[o + 1], img.data[o + 2]])) n++;
  return n;
};

async function gridTest(browser) {
  const dir = path.join(work, 'grid');
  fs.mkdirSync(dir, { recursive: true });
  writeGrids(dir);
  const html = path.join(dir, 'grid.html');
  run(['view', '--mesh', path.join(dir, 'after.obj'), '--before', path.join(dir, 'before.obj'),
       '--lines', path.join(dir, 'line.csv'), '--points', path.join(dir, 'points.csv'), '--out', html, '--quiet']);
  // Above the grid's centre, from the south, looking down at about 65 degrees.
  const cam = [X0 + 100, Y0 - 60, Z0 + 340, X0 + 100, Y0 + 100, Z0].join(',');
  const { page, errors } = await open(browser, html, `#camera=${cam}&hide=panels,lines,outline,points`);
  const img = await pixels(page);
  check(img.width === WIDTH && img.height === HEIGHT, `canvas ${img.width}x${img.height}`);
  const drawn = img.width * img.height - count(img, isBackground);
  check(drawn > 0.25 * img.width * img.height, `canvas not blank: ${drawn} pixels drawn`);
  const probe = async (name, world, pred, what) => {
    const [x, y] = await page.evaluate((w) => window.lode.project(w), world);
    const c = around(img, x, y);
    check(x > 2 && y > 2 && x < WIDTH - 3 && y < HEIGHT - 3 && pred(c), `${name} at (${x.toFixed(0)}, ${y.toFixed(0)}) is ${what}: rgb(${c})`);
  };
  await probe('bump (+8 m)', [X0 + 50, Y0 + 100, Z0 + 8], isWarm, 'warm');
  await probe('bump flank (+5.6 m)', [X0 + 50, Y0 + 90, Z0 + 5.645], isWarm, 'warm');
  await probe('dip (-8 m)', [X0 + 150, Y0 + 100, Z0 - 8], isCold, 'cold');
  for (const [dx, dy] of [[100, 100], [100, 20], [100, 180], [15, 15], [185, 185], [15, 185]])
    await probe(`unmoved (${dx}, ${dy})`, [X0 + dx, Y0 + dy, Z0], isNeutral, 'neutral');
  const warm = count(img, isWarm), cold = count(img, isCold);
  check(warm > 500 && cold > 500, `warm pixels ${warm}, cold pixels ${cold}`);
  // Each colour stays inside its disc's footprint: project the discs' boxes.
  const box = async (cx) => {
    const corners = [];
    for (const [dx, dy, z] of [[-27, -27, 0], [27, -27, 0], [-27, 27, 0], [27, 27, 0], [-27, -27, 8], [27, 27, 8], [27, -27, 8], [-27, 27, 8]])
      corners.push(await page.evaluate((w) => window.lode.project(w), [X0 + cx + dx, Y0 + 100 + dy, Z0 + (cx < 100 ? z : -z)]));
    return [Math.min(...corners.map((c) => c[0])), Math.max(...corners.map((c) => c[0])),
            Math.min(...corners.map((c) => c[1])), Math.max(...corners.map((c) => c[1]))];
  };
  const [wb, cb] = [await box(50), await box(150)];
  const inside = (b, x, y) => x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3];
  let stray = 0;
  for (let y = 0; y < img.height; ++y)
    for (let x = 0; x < img.width; ++x) {
      const c = at(img, x, y);
      if ((isWarm(c) && !inside(wb, x, y)) || (isCold(c) && !inside(cb, x, y))) stray++;
    }
  check(stray === 0, `no displacement colour outside the moved discs (${stray} stray pixels)`);
  // Layers: the line (green) and the outline (magenta) appear when switched on.
  const green = (c) => c[1] - c[0] > 40 && c[1] - c[2] > 20;
  const magenta = (c) => c[0] > 120 && c[2] > 120 && c[1] < 90;
  const orange = (c) => c[0] > 200 && c[1] > 110 && c[1] < 190 && c[2] < 80;
  check(count(img, green) === 0 && count(img, magenta) === 0 && count(img, orange) === 0, 'hidden layers draw nothing');
  await page.evaluate(() => ['lines', 'outline', 'points'].forEach((l) => window.lode.setLayer(l, true)));
  const img2 = await pixels(page);
  check(count(img2, green) > 100, `control line drawn: ${count(img2, green)} green pixels`);
  check(count(img2, magenta) > 100, `outline drawn: ${count(img2, magenta)} magenta pixels`);
  check(count(img2, orange) >= 5 * 16, `points drawn: ${count(img2, orange)} orange pixels`);
  const layers = await page.evaluate(() => window.lode.layers());
  check(JSON.stringify(Object.keys(layers)) === '["mesh","ghost","lines","points","outline"]', 'layers ' + JSON.stringify(layers));
  check(errors.length === 0, 'no console errors' + (errors.length ? ': ' + errors.join('; ') : ''));
  await page.close();
}

async function updateTest(browser) {
  const dir = path.join(work, 'update');
  fs.mkdirSync(dir, { recursive: true });
  const mesh = path.join(dir, 'orebody.ply'), lines = path.join(dir, 'lines.csv'), html = path.join(dir, 'update.html');
  run(['generate', '--triangles', '20000', '--seed', '3', '--offset', '5', '--out', mesh, '--lines-out', lines, '--quiet']);
  run(['update', '--mesh', mesh, '--lines', lines, '--out', path.join(dir, 'updated.ply'), '--view', html, '--quiet']);
  const { page, errors } = await open(browser, html, '#hide=panels,lines,outline,ghost');
  const img = await pixels(page);
  const drawn = img.width * img.height - count(img, isBackground);
  check(drawn > 0.1 * img.width * img.height, `update view not blank: ${drawn} pixels drawn`);
  // The lines lie 5 m outside: the surface moved outward, so tinted warm (not cold) where it moved.
  const tinted = (c) => c[0] - c[2] > 15 && c[0] - c[1] > 15, tintedCold = (c) => c[2] - c[0] > 15;
  check(count(img, tinted) > 5000, `update view shows outward displacement: ${count(img, tinted)} warm pixels`);
  check(count(img, tintedCold) === 0, `update view shows no inward displacement: ${count(img, tintedCold)} cold pixels`);
  check(count(img, isNeutral) > 2000, `update view shows unmoved surface: ${count(img, isNeutral)} neutral pixels`);
  const report = await page.evaluate(() => window.lode.meta.report);
  check(report && report.command === 'update' && report.snap_ratio === 1, 'report panel has the update report');
  check(errors.length === 0, 'no console errors' + (errors.length ? ': ' + errors.join('; ') : ''));
  await page.close();
}

(async () => {
  fs.mkdirSync(work, { recursive: true });
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', `--window-size=${WIDTH},${HEIGHT}`],
  });
  try {
    await gridTest(browser);
    await updateTest(browser);
  } finally {
    await browser.close();
  }
  console.log(failures ? `${failures} check(s) FAILED` : 'all checks passed');
  process.exit(failures ? 1 : 0);
})().catch((e) => {
  console.error('FAILED: ' + (e && e.stack || e));
  process.exit(1);
});
