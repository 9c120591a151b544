// The page script of `lode view` (inlined into every page; see engine/src/view.cpp for the data).
// Positions arrive as float32 relative to meta.origin (float64 world coordinates), so mine
// coordinates keep their precision; the scene works in that local frame, Z up.
//
// For tests and scripts: window.lode = { ready (a promise), setCamera(eye, target) in world
// coordinates, project(world xyz) -> CSS pixels, setLayer(name, on), layers(), render(),
// readPixels() -> {width, height, data} right after a render }. The URL hash sets the same:
//   #camera=ex,ey,ez,tx,ty,tz   world coordinates of the eye and the target
//   &hide=ghost,lines,points,outline,panels   layers (and the HTML panels) to hide
//   &scale=S                     colour scale +-S metres
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const COLD = [59, 76, 192], NEUTRAL = [221, 221, 221], WARM = [180, 4, 38];  // Moreland's cool-warm
const LINE_COLOURS = [0x00a040, 0x8a2be2, 0x0090c0, 0xe07000, 0x606000];

const $ = (id) => document.getElementById(id);

async function decode(meta, index) {
  const b = meta.buffers[index];
  const text = $('lode-buf-' + index).textContent.trim();
  let bytes;
  if (typeof Uint8Array.fromBase64 === 'function') bytes = Uint8Array.fromBase64(text);
  else bytes = new Uint8Array(await (await fetch('data:application/octet-stream;base64,' + text)).arrayBuffer());
  if (b.encoding === 'deflate') {
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
    bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  }
  if (bytes.byteLength !== b.bytes) throw new Error(`buffer ${index}: ${bytes.byteLength} bytes, expected ${b.bytes}`);
  let ab;
  if (b.shuffle) {  // byte k of word i was stored at k * words + i
    const words = bytes.byteLength >> 2, out = new Uint8Array(bytes.byteLength);
    for (let k = 0; k < 4; ++k) {
      const plane = bytes.subarray(k * words, (k + 1) * words);
      for (let i = 0; i < words; ++i) out[4 * i + k] = plane[i];
    }
    ab = out.buffer;
  } else {
    ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  }
  if (b.delta > 0) {  // each 32-bit word was stored minus the word `delta` before it
    const w = new Uint32Array(ab), s = b.delta;
    for (let i = s; i < w.length; ++i) w[i] = (w[i] + w[i - s]) >>> 0;
  }
  if (b.type === 'f32') return new Float32Array(ab);
  if (b.type === 'u32') return new Uint32Array(ab);
  return new Uint8Array(ab);
}

function srgbToLinear(c) {
  c /= 255;
  return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
}

// The diverging scale: t in [-1, 1] -> sRGB bytes.
function diverging(t) {
  t = Math.max(-1, Math.min(1, t));
  const end = t < 0 ? COLD : WARM, a = Math.abs(t);
  return [0, 1, 2].map((k) => NEUTRAL[k] + (end[k] - NEUTRAL[k]) * a);
}

function niceCeil(x) {
  if (!(x > 0)) return 1;
  const p = Math.pow(10, Math.floor(Math.log10(x)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= x * (1 - 1e-9)) return m * p;
  return 10 * p;
}

function fmt(x) {
  if (typeof x !== 'number') return String(x);
  if (Number.isInteger(x)) return x.toLocaleString('en-US');
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e7)) return x.toExponential(3);
  return x.toLocaleString('en-US', { maximumSignificantDigits: 6 });
}

function fmt3(x) {
  return x.toLocaleString('en-US', { maximumSignificantDigits: 3 });
}

function hashParams() {
  const out = {};
  for (const part of location.hash.replace(/^#/, '').split('&')) {
    if (!part) continue;
    const eq = part.indexOf('=');
    out[decodeURIComponent(eq < 0 ? part : part.slice(0, eq))] = eq < 0 ? '' : decodeURIComponent(part.slice(eq + 1));
  }
  return out;
}

function reportPanel(meta) {
  const r = meta.report, body = $('lode-report-body');
  const m = meta.units === 'ft' ? 'ft' : 'm';
  const rows = [];
  const get = (path) => path.split('.').reduce((o, k) => (o && typeof o === 'object' ? o[k] : undefined), r);
  // A report's lengths carry its unit in their keys (max_gap_m, volume_after_m3; README "Reports").
  const u = r && r.units === 'ft' ? 'ft' : r && r.units === 'm' ? 'm' : m;
  const len = (key) => get(key + '_' + u), vol = (key) => get(key + '_' + u + '3');
  const add = (label, value, unit = '') => {
    if (value !== undefined && value !== null) rows.push([label, fmt(value) + (unit ? ' ' + unit : '')]);
  };
  if (r) {
    add('command', r.command);
    add('input vertices', get('input.vertices'));
    add('input faces', get('input.faces'));
    add('output vertices', get('output.vertices'));
    add('output faces', get('output.faces'));
    add('control polylines', r.polylines);
    add('control points', r.samples);
    add('ROI vertices', r.roi_vertices);
    add('vertices moved', r.vertices_moved);
    add('max displacement', len('max_displacement'), u);
    add('snap ratio', r.snap_ratio);
    add('max snap gap', len('max_snap_gap'), u);
    add('point snap ratio', get('points.snap_ratio'));
    add('line snap ratio', r.line_snap_ratio);
    add('max gap', len('max_gap'), u);
    add('faces clipped', r.faces_clipped);
    add('Hausdorff', get('hausdorff_' + u + '.two_sided'), u);
    add('volume before', vol('volume_before'), u + '³');
    add('volume after', vol('volume_after'), u + '³');
    const ov = r.output_valid;
    if (ov && typeof ov === 'object') add('output valid', ov.valid !== undefined ? ov.valid : (ov.closed && ov.manifold));
    const t = r.timings_s;
    if (t && typeof t === 'object' && typeof t.total === 'number') rows.push(['time', fmt3(t.total) + ' s']);
  }
  const d = meta.displacement;
  if (d) {
    add('view: displacement min', d.min, m);
    add('view: displacement max', d.max, m);
    add('view: vertices moved', d.moved);
  }
  add('view: faces drawn', meta.mesh.faces);
  if (meta.ghost) rows.push(['view: ghost faces', fmt(meta.ghost.shared_faces + meta.ghost.faces) + (meta.ghost.decimated ? ' (changed part simplified)' : '')]);
  const table = document.createElement('table');
  for (const [k, v] of rows) {
    const tr = table.insertRow();
    tr.insertCell().textContent = k;
    const c = tr.insertCell();
    c.textContent = v;
    c.className = 'v';
  }
  body.appendChild(table);
  if (r) {
    const det = document.createElement('details');
    det.innerHTML = '<summary>all figures</summary>';
    const pre = document.createElement('pre');
    pre.textContent = JSON.stringify(r, null, 1);
    det.appendChild(pre);
    body.appendChild(det);
  }
  $('lode-report').classList.remove('lode-hidden');
}

async function main() {
  const meta = JSON.parse($('lode-meta').textContent);
  if (meta.title) document.title = meta.title + ' - lode view';
  const origin = meta.origin;
  const params = hashParams();

  const canvas = $('lode-canvas');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  const camera = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, 0.1, 1e6);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x606060, 1.4));
  const headlight = new THREE.DirectionalLight(0xffffff, 1.6);
  headlight.position.set(0.3, 0.5, 1);
  camera.add(headlight);
  scene.add(camera);

  const layers = {};  // name -> { objects, label }
  const addLayer = (name, label, objects, on = true, sub = false) => {
    layers[name] = { objects, label, on, sub };
    for (const o of objects) { o.visible = on; scene.add(o); }
  };

  // The coloured mesh.
  const m = meta.mesh;
  const positions = await decode(meta, m.position);
  const index = await decode(meta, m.index);
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geom.setIndex(new THREE.BufferAttribute(index, 1));
  geom.computeVertexNormals();
  geom.computeBoundingSphere();
  const disp = m.displacement !== undefined ? await decode(meta, m.displacement) : null;
  const colours = new Float32Array(3 * m.vertices);
  geom.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  const d = meta.displacement;
  let scale = 1;
  if (d) scale = niceCeil(Math.max(Math.abs(d.min), Math.abs(d.max), 1e-6));
  if (params.scale && Number(params.scale) > 0) scale = Number(params.scale);
  const threshold = d ? d.threshold : 0;
  const setScale = (s) => {
    scale = s;
    const neutral = NEUTRAL.map(srgbToLinear);
    for (let v = 0; v < m.vertices; ++v) {
      const x = disp ? disp[v] : 0;
      const c = Math.abs(x) <= threshold ? neutral : diverging(x / scale).map(srgbToLinear);
      colours[3 * v] = c[0]; colours[3 * v + 1] = c[1]; colours[3 * v + 2] = c[2];
    }
    geom.attributes.color.needsUpdate = true;
    const ticks = $('lode-legend-ticks');
    ticks.innerHTML = '';
    for (const t of [-1, -0.5, 0, 0.5, 1]) {
      const span = document.createElement('span');
      span.textContent = (t > 0 ? '+' : '') + fmt(t * scale);
      ticks.appendChild(span);
    }
    $('lode-scale').value = String(scale);
  };
  const meshMaterial = new THREE.MeshLambertMaterial({
    vertexColors: true, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
  const mesh = new THREE.Mesh(geom, meshMaterial);
  addLayer('mesh', 'new mesh (coloured)', [mesh]);

  // The ghost: the old faces the new mesh shares (a bit per new face) and the others.
  if (meta.ghost) {
    const g = meta.ghost;
    const ghostMaterial = new THREE.MeshLambertMaterial({
      color: 0x8090a8, transparent: true, opacity: 0.28, depthWrite: false, side: THREE.DoubleSide,
      polygonOffset: true, polygonOffsetFactor: 2, polygonOffsetUnits: 8,
    });
    const bits = await decode(meta, g.shared);
    const shared = new Uint32Array(3 * g.shared_faces);
    let n = 0;
    for (let f = 0; f < m.faces; ++f)
      if (bits[f >> 3] & (1 << (f & 7))) { shared[n++] = index[3 * f]; shared[n++] = index[3 * f + 1]; shared[n++] = index[3 * f + 2]; }
    const sg = new THREE.BufferGeometry();
    sg.setAttribute('position', geom.attributes.position);
    sg.setAttribute('normal', geom.attributes.normal);
    sg.setIndex(new THREE.BufferAttribute(shared.subarray(0, n), 1));
    const cg = new THREE.BufferGeometry();
    cg.setAttribute('position', new THREE.BufferAttribute(await decode(meta, g.position), 3));
    cg.setIndex(new THREE.BufferAttribute(await decode(meta, g.index), 1));
    cg.computeVertexNormals();
    const ghostShared = new THREE.Mesh(sg, ghostMaterial), ghostChanged = new THREE.Mesh(cg, ghostMaterial);
    ghostShared.renderOrder = ghostChanged.renderOrder = 2;
    addLayer('ghost', 'old mesh (ghost)' + (g.decimated ? ', simplified' : ''), [ghostShared, ghostChanged]);
    layers.ghost.material = ghostMaterial;
  }

  // Polylines, points, ROI outline.
  const segments = (pos, start, closed) => {
    const idx = [];
    for (let i = 0; i + 1 < start.length; ++i) {
      const a = start[i], b = start[i + 1];
      for (let k = a; k + 1 < b; ++k) idx.push(k, k + 1);
      if (closed[i] && b - a > 2) idx.push(b - 1, a);
    }
    const lg = new THREE.BufferGeometry();
    lg.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    lg.setIndex(idx);
    return lg;
  };
  for (let i = 0; i < (meta.lines || []).length; ++i) {
    const l = meta.lines[i];
    const lg = segments(await decode(meta, l.position), await decode(meta, l.start), await decode(meta, l.closed));
    const colour = LINE_COLOURS[i % LINE_COLOURS.length];
    const obj = new THREE.LineSegments(lg, new THREE.LineBasicMaterial({ color: colour }));
    obj.renderOrder = 3;
    addLayer('lines' + (i ? i : ''), `${l.name} (${l.polylines})`, [obj]);
    layers['lines' + (i ? i : '')].colour = colour;
  }
  if (meta.points) {
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.BufferAttribute(await decode(meta, meta.points.position), 3));
    const obj = new THREE.Points(pg, new THREE.PointsMaterial({ color: 0xff9800, size: 6, sizeAttenuation: false }));
    obj.renderOrder = 4;
    addLayer('points', `points (${meta.points.count})`, [obj]);
    layers.points.colour = 0xff9800;
  }
  if (meta.outline) {
    const og = new THREE.BufferGeometry();
    og.setAttribute('position', new THREE.BufferAttribute(await decode(meta, meta.outline.position), 3));
    const obj = new THREE.LineSegments(og, new THREE.LineBasicMaterial({ color: 0xd000d0 }));
    obj.renderOrder = 3;
    addLayer('outline', 'outline of the moved region', [obj]);
    layers.outline.colour = 0xd000d0;
  }

  // Camera: the bounding sphere seen from the south-west, above; controls render on demand.
  const sphere = geom.boundingSphere;
  const radius = Math.max(sphere.radius, 1e-3);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.zoomToCursor = true;
  controls.screenSpacePanning = true;
  const local = (w) => new THREE.Vector3(w[0] - origin[0], w[1] - origin[1], w[2] - origin[2]);
  const fit = () => {
    const dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.05;
    const dir = new THREE.Vector3(-0.55, -1, 0.75).normalize();
    camera.position.copy(sphere.center).addScaledVector(dir, dist);
    controls.target.copy(sphere.center);
  };
  const clip = () => {
    const dist = camera.position.distanceTo(controls.target);
    camera.near = Math.max(dist * 0.002, radius * 1e-5);
    camera.far = dist + 4 * radius;
    camera.updateProjectionMatrix();
  };
  let pending = false;
  const render = () => {
    clip();
    renderer.render(scene, camera);
  };
  const requestRender = () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; render(); });
  };
  controls.addEventListener('change', requestRender);
  const setCamera = (eye, target) => {
    camera.position.copy(local(eye));
    controls.target.copy(local(target));
    camera.lookAt(controls.target);
    controls.update();
    render();
  };
  fit();
  if (params.camera) {
    const c = params.camera.split(',').map(Number);
    if (c.length !== 6 || c.some((x) => !Number.isFinite(x))) throw new Error('#camera= needs six numbers: ex,ey,ez,tx,ty,tz');
    camera.position.copy(local(c.slice(0, 3)));
    controls.target.copy(local(c.slice(3)));
  }
  controls.update();

  // Panels: layers, legend, report.
  const hidden = new Set((params.hide || '').split(',').filter(Boolean));
  const setLayer = (name, on) => {
    const l = layers[name];
    if (!l) throw new Error('no layer ' + name);
    l.on = on;
    for (const o of l.objects) o.visible = on;
    const box = $('lode-layer-' + name);
    if (box) box.checked = on;
    requestRender();
  };
  const list = $('lode-layer-list');
  for (const [name, l] of Object.entries(layers)) {
    const label = document.createElement('label');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.id = 'lode-layer-' + name;
    box.checked = l.on;
    box.addEventListener('change', () => setLayer(name, box.checked));
    label.appendChild(box);
    if (l.colour !== undefined) {
      const sw = document.createElement('span');
      sw.className = 'swatch';
      sw.style.background = '#' + l.colour.toString(16).padStart(6, '0');
      label.appendChild(sw);
    }
    label.appendChild(document.createTextNode(' ' + (l.label.length > 48 ? l.label.slice(0, 46) + '\u2026' : l.label)));
    label.title = l.label;
    list.appendChild(label);
    if (name === 'ghost') {
      const wl = document.createElement('label');
      wl.className = 'sub';
      const wb = document.createElement('input');
      wb.type = 'checkbox';
      wb.addEventListener('change', () => {
        l.material.wireframe = wb.checked;
        l.material.opacity = wb.checked ? 0.45 : 0.28;
        requestRender();
      });
      wl.appendChild(wb);
      wl.appendChild(document.createTextNode(' as wireframe'));
      list.appendChild(wl);
    }
    if (name === 'mesh') {
      const tl = document.createElement('label');
      tl.className = 'sub';
      const tb = document.createElement('input');
      tb.type = 'checkbox';
      tb.addEventListener('change', () => {
        meshMaterial.transparent = tb.checked;
        meshMaterial.opacity = tb.checked ? 0.55 : 1;
        meshMaterial.depthWrite = !tb.checked;
        meshMaterial.needsUpdate = true;
        requestRender();
      });
      tl.appendChild(tb);
      tl.appendChild(document.createTextNode(' translucent'));
      list.appendChild(tl);
    }
  }
  for (const name of hidden) if (layers[name]) setLayer(name, false);
  $('lode-layers').classList.remove('lode-hidden');
  if (d) {
    const stops = [];
    for (let i = 0; i <= 10; ++i) stops.push(`rgb(${diverging(i / 5 - 1).map(Math.round).join(',')}) ${i * 10}%`);
    $('lode-legend-bar').style.background = `linear-gradient(to right, ${stops.join(', ')})`;
    const unit = meta.units === 'ft' ? 'ft' : 'm';
    $('lode-legend-unit').textContent = unit === 'ft' ? 'feet' : 'metres';
    $('lode-scale-unit').textContent = unit;
    $('lode-legend-range').textContent = `(data ${fmt(d.min)} to ${fmt(d.max)} ${unit})`;
    $('lode-scale').addEventListener('change', (e) => {
      const s = Number(e.target.value);
      if (s > 0) { setScale(s); requestRender(); }
    });
    $('lode-legend').classList.remove('lode-hidden');
  }
  setScale(scale);
  reportPanel(meta);
  if (hidden.has('panels'))
    for (const id of ['lode-layers', 'lode-report', 'lode-legend']) $(id).classList.add('lode-hidden');

  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    requestRender();
  });
  $('lode-status').classList.add('lode-hidden');
  render();

  return {
    meta, camera, controls, scene, renderer, render, setCamera, setLayer, setScale: (s) => { setScale(s); render(); },
    layers: () => Object.fromEntries(Object.entries(layers).map(([k, l]) => [k, l.on])),
    project: (w) => {
      const p = local(w).project(camera);
      return [(p.x + 1) / 2 * canvas.clientWidth, (1 - p.y) / 2 * canvas.clientHeight, p.z];
    },
    readPixels: () => {
      render();
      const gl = renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const data = new Uint8Array(4 * w * h);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, data);
      return { width: w, height: h, data };  // rows bottom-up, as GL gives them
    },
  };
}

const t0 = performance.now();
window.lode = { loaded: false };
window.lode.ready = main().then((api) => {
  Object.assign(window.lode, api, { loaded: true, loadSeconds: performance.now() / 1000, scriptSeconds: (performance.now() - t0) / 1000 });
  return window.lode;
}, (e) => {
  window.lodeFail(String(e && e.stack || e));
  window.lode.error = String(e && e.message || e);
  throw e;
});
