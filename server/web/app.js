// gridlight's page: the seed's windows (figure 1.5) over one WebSocket.
// Protocol: docs/serve.md. The page's state is a scene (the same JSON as
// `gridlight render` reads); every render request sends it whole, and the
// server redoes only what changed.
'use strict';

const $ = (id) => document.getElementById(id);

const state = {
  ws: null,
  scene: null,          // the scene being edited
  camera: null,         // resolved camera of the last frame / load
  autoCamera: null,
  outline: null,
  histogram: null,
  colormaps: [],
  cwd: '.',
  inflight: null,       // {id, t0, preview}
  pending: null,        // {preview}
  nextId: 1,
  lastShownId: 0,
  lastFull: null,       // {id, png: Uint8Array, header}
  frames: [],           // timings of recent frames (for the bench)
  selectedColor: -1,
  yMax: 1,
};

// ---------------------------------------------------------------- socket

function connect() {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const ws = new WebSocket(proto + '//' + location.host + '/ws' + location.search);
  ws.binaryType = 'arraybuffer';
  state.ws = ws;
  ws.onopen = () => setStatus('connected');
  ws.onclose = (e) => {
    setStatus('disconnected');
    showError('connection closed' + (e.code ? ' (' + e.code + (e.reason ? ': ' + e.reason : '') + ')' : '') +
              '; reload the page to reconnect');
  };
  ws.onmessage = (e) => {
    if (typeof e.data === 'string') onText(JSON.parse(e.data));
    else onBinary(e.data);
  };
}

function send(msg) {
  if (state.ws && state.ws.readyState === WebSocket.OPEN) state.ws.send(JSON.stringify(msg));
}

function onText(m) {
  switch (m.type) {
    case 'hello':
      $('device').textContent = m.device + ' · data root ' + m.data_root;
      state.colormaps = m.colormaps;
      fillPresets();
      send({ type: 'list', path: '.' });
      break;
    case 'listing': showListing(m); break;
    case 'loaded': onLoaded(m); break;
    case 'progress':
      if (state.inflight && m.id === state.inflight.id) { $('progress').hidden = false; $('progress').value = m.fraction; }
      break;
    case 'saved': setStatus('saved ' + m.path); send({ type: 'list', path: state.cwd }); break;
    case 'error':
      showError((m.request ? m.request + ': ' : '') + m.message);
      requestDone(m.id);
      break;
    case 'cancelled': setStatus('cancelled'); requestDone(m.id); break;
    case 'superseded': requestDone(m.id); break;
  }
}

function onBinary(buf) {
  const bytes = new Uint8Array(buf);
  const n = bytes[0] | (bytes[1] << 8) | (bytes[2] << 16) | (bytes[3] << 24);
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(4, 4 + n)));
  const payload = bytes.subarray(4 + n);
  if (header.type === 'frame') onFrame(header, payload);
  else if (header.type === 'file') download(header.name, new Blob([payload], { type: header.mime }));
}

// ---------------------------------------------------------------- requests

// At most one render request in flight; the newest wanted one waits.
function requestRender(preview) {
  if (!state.scene) return;
  state.pending = { preview: !!preview };
  pump();
}

function pump() {
  if (state.inflight || !state.pending) return;
  const id = state.nextId++;
  state.inflight = { id, t0: performance.now(), preview: state.pending.preview };
  state.pending = null;
  $('cancel').disabled = false;
  send({ type: 'render', id, preview: state.inflight.preview, scene: state.scene });
}

function requestDone(id) {
  if (state.inflight && (id === undefined || id === state.inflight.id)) {
    state.inflight = null;
    $('progress').hidden = true;
    $('cancel').disabled = true;
    pump();
  }
}

async function onFrame(h, png) {
  const received = performance.now();
  const sent = state.inflight && state.inflight.id === h.id ? state.inflight.t0 : null;
  if (h.id < state.lastShownId) { requestDone(h.id); return; }  // stale: never shown after a newer one
  state.lastShownId = h.id;
  const blob = new Blob([png], { type: 'image/png' });
  const bitmap = await createImageBitmap(blob);
  const decoded = performance.now();
  state.camera = h.camera;
  if (h.color_points) state.colorPoints = h.color_points;
  drawImage(bitmap, h);
  if (!h.preview) {
    state.lastFull = { id: h.id, png: png.slice(), header: h };
    showStats(h);
  }
  const total = sent === null ? null : decoded - sent;
  const t = {
    id: h.id, mode: h.mode, preview: h.preview, total_ms: total,
    render_ms: h.timing.render_ms, encode_ms: h.timing.encode_ms, decode_ms: decoded - received,
    transfer_ms: total === null ? null : total - h.timing.render_ms - h.timing.encode_ms - (decoded - received),
    png_bytes: h.timing.png_bytes, raw_bytes: h.timing.raw_bytes,
  };
  state.frames.push(t);
  if (state.frames.length > 200) state.frames.shift();
  $('frame-info').textContent = h.width + ' x ' + h.height + ' · ' + h.mode +
    (total === null ? '' : ' · ' + total.toFixed(0) + ' ms (render ' + h.timing.render_ms.toFixed(0) + ')');
  setStatus('frame ' + h.id + ' (' + h.mode + ')');
  drawTF();
  requestDone(h.id);
}

// ---------------------------------------------------------------- data

function showListing(m) {
  state.cwd = m.path;
  $('cwd').textContent = m.path;
  const ul = $('listing');
  ul.textContent = '';
  for (const e of m.entries) {
    const li = document.createElement('li');
    li.className = e.dir ? 'dir' : 'file';
    const rel = (m.path === '.' ? '' : m.path + '/') + e.name;
    li.dataset.path = rel;
    const name = document.createElement('span');
    name.textContent = e.name;
    li.appendChild(name);
    if (!e.dir) {
      const size = document.createElement('span');
      size.className = 'size';
      size.textContent = humanSize(e.size);
      li.appendChild(size);
    }
    li.onclick = () => {
      if (e.dir) { send({ type: 'list', path: rel }); return; }
      if (/\.json$/i.test(e.name)) { $('scene-path').value = rel; $('pv-file').value = rel; return; }
      const which = document.querySelector('input[name=fill]:checked').value;
      $(which).value = rel;
      if (which === 'grid') document.querySelector('input[name=fill][value=solution]').checked = true;
    };
    ul.appendChild(li);
  }
}

function humanSize(b) {
  if (b < 1024) return b + ' B';
  if (b < 1 << 20) return (b / 1024).toFixed(1) + ' kB';
  if (b < 1 << 30) return (b / (1 << 20)).toFixed(1) + ' MB';
  return (b / (1 << 30)).toFixed(2) + ' GB';
}

function onLoaded(m) {
  hideError();
  state.scene = m.scene;
  state.camera = m.camera;
  state.autoCamera = m.auto_camera;
  state.outline = m.outline;
  state.histogram = m.histogram;
  state.box = m.box;
  state.colorPoints = Array.isArray(m.scene.transfer_function.color) ? m.scene.transfer_function.color : null;
  state.lastFull = null;
  const info = m.info;
  $('info').textContent = info.path + ': ' + info.blocks + ' block(s), ' + info.nodes + ' nodes, scalar ' + info.scalar +
    (info.warnings.length ? '\nwarnings: ' + info.warnings.join('; ') : '');
  const dl = $('scalars');
  dl.textContent = '';
  for (const s of info.scalars) { const o = document.createElement('option'); o.value = s; dl.appendChild(o); }
  state.yMax = niceMax(state.scene.transfer_function.opacity);
  syncControls();
  resizeCanvases();
  drawView();
  drawTF();
  setStatus('loaded ' + info.path);
  requestRender(false);
}

// ---------------------------------------------------------------- controls

function fillPresets() {
  const sel = $('preset');
  for (const n of state.colormaps) { const o = document.createElement('option'); o.value = n; o.textContent = n; sel.appendChild(o); }
}

function syncControls() {
  const s = state.scene, tf = s.transfer_function;
  $('width').value = s.image.width;
  $('height').value = s.image.height;
  $('spp').value = String(s.image.samples_per_pixel);
  $('model').value = s.render.optical_model;
  $('precision').value = s.render.precision;
  $('termination').value = s.render.termination;
  $('projection').value = s.camera.projection || 'orthographic';
  const auto = tf.range === 'auto';
  $('range-auto').checked = auto;
  const r = auto ? [state.histogram.min, state.histogram.max] : tf.range;
  $('range-min').value = r[0];
  $('range-max').value = r[1];
  $('range-min').disabled = $('range-max').disabled = auto;
  const uauto = tf.unit_distance === 'auto' || tf.unit_distance === undefined;
  $('unit-auto').checked = uauto;
  $('unit-distance').disabled = uauto;
  if (!uauto) $('unit-distance').value = tf.unit_distance;
  $('preset').value = tf.color && tf.color.preset ? tf.color.preset : '';
}

function bindControls() {
  $('demo').onclick = () => send({ type: 'demo' });
  $('open').onclick = () => {
    const m = { type: 'open', grid: $('grid').value.trim() };
    if ($('solution').value.trim()) m.solution = $('solution').value.trim();
    if ($('scalar').value.trim()) m.scalar = $('scalar').value.trim();
    send(m);
  };
  $('up').onclick = () => {
    const p = state.cwd.split('/');
    p.pop();
    send({ type: 'list', path: p.length ? p.join('/') : '.' });
  };
  $('load-scene').onclick = () => send({ type: 'load_scene', path: $('scene-path').value.trim() });
  $('save-scene').onclick = () => state.scene && send({ type: 'save_scene', path: $('scene-path').value.trim(), scene: state.scene });
  $('download-scene').onclick = () => state.scene &&
    download('scene.json', new Blob([JSON.stringify(state.scene, null, 2) + '\n'], { type: 'application/json' }));
  $('upload-scene').onchange = async (e) => {
    const f = e.target.files[0];
    if (f) send({ type: 'load_scene', text: await f.text() });
    e.target.value = '';
  };
  $('cancel').onclick = () => send({ type: 'cancel' });
  $('save-png').onclick = () => state.scene && send({ type: 'export', id: state.nextId++, format: 'png', scene: state.scene });
  $('save-exr').onclick = () => state.scene && send({ type: 'export', id: state.nextId++, format: 'exr', scene: state.scene });
  $('zoom').onchange = () => state.lastBitmap && drawImage(state.lastBitmap, state.lastHeader);
  const setting = (id, fn) => { $(id).onchange = () => { if (!state.scene) return; fn($(id).value); resizeCanvases(); drawView(); requestRender(false); }; };
  setting('width', (v) => { state.scene.image.width = Math.max(1, parseInt(v, 10) || 1); });
  setting('height', (v) => { state.scene.image.height = Math.max(1, parseInt(v, 10) || 1); });
  setting('spp', (v) => { state.scene.image.samples_per_pixel = parseInt(v, 10); });
  setting('model', (v) => { state.scene.render.optical_model = v; });
  setting('precision', (v) => { state.scene.render.precision = v; });
  setting('termination', (v) => { state.scene.render.termination = parseFloat(v); });
  setting('projection', (v) => { explicitCamera(); state.scene.camera.projection = v; });
  $('reset-camera').onclick = () => {
    if (!state.scene) return;
    const c = state.scene.camera;
    state.scene.camera = { projection: c.projection, view_angle: c.view_angle };
    state.camera = Object.assign({}, state.autoCamera, { perspective: c.projection === 'perspective' });
    drawView();
    requestRender(false);
  };
  $('log-hist').onchange = drawTF;
  const tfSetting = (id, fn) => { $(id).onchange = () => { if (!state.scene) return; fn(); syncControls(); drawTF(); requestRender(false); }; };
  tfSetting('range-auto', () => {
    const tf = state.scene.transfer_function;
    tf.range = $('range-auto').checked ? 'auto' : [parseFloat($('range-min').value), parseFloat($('range-max').value)];
  });
  const rangeEdit = () => { state.scene.transfer_function.range = [parseFloat($('range-min').value), parseFloat($('range-max').value)]; };
  tfSetting('range-min', rangeEdit);
  tfSetting('range-max', rangeEdit);
  tfSetting('unit-auto', () => {
    const tf = state.scene.transfer_function;
    tf.unit_distance = $('unit-auto').checked ? 'auto' : (parseFloat($('unit-distance').value) || 1);
  });
  tfSetting('unit-distance', () => { state.scene.transfer_function.unit_distance = parseFloat($('unit-distance').value); });
  tfSetting('preset', () => {
    const v = $('preset').value;
    if (v) state.scene.transfer_function.color = { preset: v };
    else if (state.colorPoints) state.scene.transfer_function.color = state.colorPoints.map((p) => p.slice());
  });
  $('pv-import').onclick = () => {
    if (!state.scene) return;
    const c = { paraview: $('pv-file').value.trim() };
    if ($('pv-name').value.trim()) c.name = $('pv-name').value.trim();
    state.scene.transfer_function.color = c;
    requestRender(false);
  };
  $('color-pick').oninput = () => {
    const pts = editableColors();
    if (!pts || state.selectedColor < 0 || state.selectedColor >= pts.length) return;
    const hex = $('color-pick').value;
    const rgb = [1, 3, 5].map((i) => parseInt(hex.substr(i, 2), 16) / 255);
    pts[state.selectedColor] = [pts[state.selectedColor][0], ...rgb.map((x) => Math.round(x * 1000) / 1000)];
    drawTF();
    requestRender(false);
  };
}

function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

function setStatus(s) { $('status').textContent = s; }
function showError(s) { const e = $('error'); e.textContent = s; e.hidden = false; }
function hideError() { $('error').hidden = true; }

function showStats(h) {
  // A re-composite sorts nothing: the view's measures stay those of the
  // frame that sampled the lists.
  if (h.mode !== 'recomposite') state.viewStats = h.stats;
  const v = state.viewStats || h.stats;
  const s = Object.assign({}, v, { time_ms: Object.assign({}, v.time_ms, { total: h.stats.time_ms.total,
    composite: h.stats.time_ms.composite }) });
  const t = s.time_ms || {};
  const rows = [
    ['mode', h.mode],
    ['frame (ms)', (t.total || 0).toFixed(1)],
    ['  transform / sort / render', [t.transform, (t.view_sort_count || 0) + (t.view_sort_allocate || 0) + (t.view_sort_fill || 0), t.render]
      .map((x) => (x || 0).toFixed(1)).join(' / ')],
    ['  composite', (t.composite || 0).toFixed(1)],
    ['T_n faces', s.faces ? s.faces.total : ''],
    ['culled', s.faces ? s.faces.culled : ''],
    ['in image', s.faces ? s.faces.in_image : ''],
    ['R_n (ms)', (s.R_n_ms || 0).toFixed(1)],
    ['B_n (%)', (s.B_n_percent || 0).toFixed(2)],
    ['bucket ratio', (s.bucket_ratio || 0).toFixed(3)],
    ['depth complexity', (s.depth_complexity || 0).toFixed(2)],
    ['intersections', s.intersections],
    ['tiles (non-empty)', s.tiles ? s.tiles.total + ' (' + s.tiles.nonempty + ')' : ''],
    ['PNG', (h.timing.png_bytes / 1024).toFixed(1) + ' kB (' + (h.timing.raw_bytes / h.timing.png_bytes).toFixed(1) + ':1), ' +
      h.timing.encode_ms.toFixed(1) + ' ms'],
  ];
  const table = $('stats');
  table.textContent = '';
  for (const [k, v] of rows) {
    const tr = document.createElement('tr');
    const a = document.createElement('td'); a.textContent = k;
    const b = document.createElement('td'); b.textContent = v;
    tr.append(a, b);
    table.appendChild(tr);
  }
}

// ---------------------------------------------------------------- image

function resizeCanvases() {
  if (!state.scene) return;
  const w = state.scene.image.width, h = state.scene.image.height;
  const scale = Math.min(1, 512 / Math.max(w, h));
  const v = $('view');
  v.width = Math.round(w * scale);
  v.height = Math.round(h * scale);
}

function drawImage(bitmap, h) {
  state.lastBitmap = bitmap;
  state.lastHeader = h;
  const c = $('image');
  const zoom = parseInt($('zoom').value, 10);
  const W = state.scene.image.width * zoom, H = state.scene.image.height * zoom;
  if (c.width !== W || c.height !== H) { c.width = W; c.height = H; }
  const ctx = c.getContext('2d');
  ctx.imageSmoothingEnabled = true;   // bilinear enlargement (and preview frames at half size)
  ctx.imageSmoothingQuality = 'low';
  ctx.drawImage(bitmap, 0, 0, W, H);
}

// ---------------------------------------------------------------- camera

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => mul(a, 1 / Math.hypot(a[0], a[1], a[2]));

// SPEC 4's basis.
function basis(c) {
  const w = norm(sub(c.position, c.focal_point));
  const u = norm(cross(c.view_up, w));
  return { w, u, v: cross(w, u) };
}

// Rodrigues rotation of p about unit axis k.
function rotate(p, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(mul(p, c), mul(cross(k, p), s)), mul(k, dot(k, p) * (1 - c)));
}

// The page's camera becomes explicit in the scene (from the resolved one).
function explicitCamera() {
  const c = state.camera, sc = state.scene.camera;
  sc.position = c.position.slice();
  sc.focal_point = c.focal_point.slice();
  sc.view_up = c.view_up.slice();
  sc.parallel_scale = c.parallel_scale;
  sc.view_angle = c.view_angle;
}

function setCamera(c) {
  state.camera = c;
  const sc = state.scene.camera;
  sc.position = c.position.map(round9);
  sc.focal_point = c.focal_point.map(round9);
  sc.view_up = c.view_up.map(round9);
  sc.parallel_scale = round9(c.parallel_scale);
}

function round9(x) { return Math.round(x * 1e9) / 1e9; }

function orbit(dx, dy) {
  const c = state.camera, b = basis(c);
  const k = Math.PI / 360;
  let off = sub(c.position, c.focal_point), up = c.view_up;
  off = rotate(off, b.v, -dx * k); up = rotate(up, b.v, -dx * k);
  const u2 = norm(cross(up, norm(off)));
  off = rotate(off, u2, -dy * k); up = rotate(up, u2, -dy * k);
  setCamera(Object.assign({}, c, { position: add(c.focal_point, off), view_up: norm(up) }));
}

function pan(dx, dy) {
  const c = state.camera, b = basis(c), H = $('view').height;
  const dist = Math.hypot(...sub(c.position, c.focal_point));
  const perPixel = (c.perspective ? 2 * dist * Math.tan(c.view_angle * Math.PI / 360) : 2 * c.parallel_scale) / H;
  const d = add(mul(b.u, -dx * perPixel), mul(b.v, dy * perPixel));
  setCamera(Object.assign({}, c, { position: add(c.position, d), focal_point: add(c.focal_point, d) }));
}

function zoom(factor) {
  const c = state.camera;
  if (c.perspective) {
    setCamera(Object.assign({}, c, { position: add(c.focal_point, mul(sub(c.position, c.focal_point), factor)) }));
  } else {
    setCamera(Object.assign({}, c, { parallel_scale: c.parallel_scale * factor }));
  }
}

// The outline, projected as SPEC 4 projects samples.
function drawView() {
  const cv = $('view'), ctx = cv.getContext('2d');
  ctx.fillStyle = '#000';
  ctx.fillRect(0, 0, cv.width, cv.height);
  if (!state.outline || !state.camera) return;
  const c = state.camera, b = basis(c), W = cv.width, H = cv.height;
  const h = c.perspective ? 2 * Math.tan(c.view_angle * Math.PI / 360) : 2 * c.parallel_scale;
  const wd = h * W / H;
  const P = c.position;
  const project = (x, y, z) => {
    const d = [x - P[0], y - P[1], z - P[2]];
    let sx = dot(d, b.u), sy = dot(d, b.v);
    if (c.perspective) {
      const depth = -dot(d, b.w);
      if (depth <= 1e-9) return null;
      sx /= depth; sy /= depth;
    }
    return [(sx / wd + 0.5) * W, (0.5 - sy / h) * H];
  };
  ctx.strokeStyle = 'rgba(120, 200, 255, 0.55)';
  ctx.lineWidth = 1;
  ctx.beginPath();
  const L = state.outline.lines;
  for (let i = 0; i + 5 < L.length; i += 6) {
    const p = project(L[i], L[i + 1], L[i + 2]), q = project(L[i + 3], L[i + 4], L[i + 5]);
    if (!p || !q) continue;
    ctx.moveTo(p[0], p[1]);
    ctx.lineTo(q[0], q[1]);
  }
  ctx.stroke();
  ctx.fillStyle = 'rgba(255, 210, 120, 0.7)';
  const Q = state.outline.points;
  for (let i = 0; i + 2 < Q.length; i += 3) {
    const p = project(Q[i], Q[i + 1], Q[i + 2]);
    if (p) ctx.fillRect(p[0], p[1], 1.5, 1.5);
  }
}

function bindView() {
  const cv = $('view');
  let drag = null;
  cv.addEventListener('pointerdown', (e) => {
    if (!state.camera) return;
    explicitCamera();
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    cv.setPointerCapture(e.pointerId);
  });
  cv.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (!dx && !dy) return;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) pan(dx, dy); else orbit(dx, dy);
    drawView();
    requestRender(true);
  });
  const end = () => { if (drag) { drag = null; requestRender(false); } };
  cv.addEventListener('pointerup', end);
  cv.addEventListener('pointercancel', end);
  cv.addEventListener('contextmenu', (e) => e.preventDefault());
  let wheelTimer = null;
  cv.addEventListener('wheel', (e) => {
    if (!state.camera) return;
    e.preventDefault();
    explicitCamera();
    zoom(Math.exp(e.deltaY * 0.001));
    drawView();
    requestRender(true);
    clearTimeout(wheelTimer);
    wheelTimer = setTimeout(() => requestRender(false), 200);
  }, { passive: false });
}

// ---------------------------------------------------------------- transfer function

const TF = { top: 8, plot: 170, stripTop: 186, stripH: 26, left: 8, right: 8 };

function niceMax(opacity) {
  let m = 0;
  for (const p of opacity) m = Math.max(m, p[1]);
  if (m <= 0) return 1;
  const e = Math.pow(10, Math.floor(Math.log10(m * 1.25)));
  for (const s of [1, 2, 5, 10]) if (s * e >= m * 1.25) return s * e;
  return 10 * e;
}

function tfRange() {
  const r = state.scene.transfer_function.range;
  return r === 'auto' ? [state.histogram.min, state.histogram.max] : r;
}

function editableColors() {
  const tf = state.scene.transfer_function;
  if (!Array.isArray(tf.color)) {
    if (!state.colorPoints) return null;
    tf.color = state.colorPoints.map((p) => p.slice());
    $('preset').value = '';
  }
  return tf.color;
}

function colorAt(pts, u) {
  if (!pts || !pts.length) return [0.5, 0.5, 0.5];
  if (u <= pts[0][0]) return pts[0].slice(1);
  for (let i = 1; i < pts.length; i++) {
    if (u <= pts[i][0]) {
      const a = pts[i - 1], b = pts[i], t = b[0] > a[0] ? (u - a[0]) / (b[0] - a[0]) : 0;
      return [1, 2, 3].map((k) => a[k] + t * (b[k] - a[k]));
    }
  }
  return pts[pts.length - 1].slice(1);
}

function tfX(u) { const W = $('tf').width - TF.left - TF.right; return TF.left + u * W; }
function tfU(x) { const W = $('tf').width - TF.left - TF.right; return Math.min(1, Math.max(0, (x - TF.left) / W)); }
function tfY(a) { return TF.top + TF.plot * (1 - a / state.yMax); }
function tfA(y) { return Math.min(state.yMax, Math.max(0, (1 - (y - TF.top) / TF.plot) * state.yMax)); }

function drawTF() {
  const cv = $('tf'), ctx = cv.getContext('2d');
  ctx.clearRect(0, 0, cv.width, cv.height);
  if (!state.scene || !state.histogram) return;
  const hist = state.histogram, [r0, r1] = tfRange();
  const logScale = $('log-hist').checked;
  const counts = hist.counts.map((c) => (logScale ? Math.log1p(c) : c));
  const cmax = Math.max(1e-9, ...counts);
  ctx.fillStyle = '#3a4250';
  const bw = (hist.max - hist.min) / counts.length;
  for (let i = 0; i < counts.length; i++) {
    const v0 = hist.min + i * bw, v1 = v0 + bw;
    const x0 = tfX((v0 - r0) / (r1 - r0)), x1 = tfX((v1 - r0) / (r1 - r0));
    const hgt = TF.plot * counts[i] / cmax;
    ctx.fillRect(x0, TF.top + TF.plot - hgt, Math.max(1, x1 - x0 - 0.5), hgt);
  }
  ctx.fillStyle = '#889';
  ctx.font = '10px sans-serif';
  ctx.fillText('opacity ' + state.yMax, TF.left + 2, TF.top + 10);
  ctx.fillText(fmt(r0), TF.left, cv.height - 2);
  const t1 = fmt(r1);
  ctx.fillText(t1, cv.width - TF.right - ctx.measureText(t1).width, cv.height - 2);
  // opacity curve
  const op = state.scene.transfer_function.opacity;
  ctx.strokeStyle = '#fff';
  ctx.beginPath();
  op.forEach((p, i) => (i ? ctx.lineTo(tfX(p[0]), tfY(p[1])) : ctx.moveTo(tfX(p[0]), tfY(p[1]))));
  ctx.stroke();
  ctx.fillStyle = '#fff';
  for (const p of op) { ctx.beginPath(); ctx.arc(tfX(p[0]), tfY(p[1]), 4, 0, 2 * Math.PI); ctx.fill(); }
  // colour strip
  const pts = Array.isArray(state.scene.transfer_function.color) ? state.scene.transfer_function.color : state.colorPoints;
  const W = cv.width - TF.left - TF.right;
  for (let x = 0; x < W; x++) {
    const c = colorAt(pts, x / (W - 1));
    ctx.fillStyle = 'rgb(' + c.map((v) => Math.round(255 * Math.min(1, Math.max(0, v)))).join(',') + ')';
    ctx.fillRect(TF.left + x, TF.stripTop, 1, TF.stripH);
  }
  if (pts) pts.forEach((p, i) => {
    const x = tfX(p[0]);
    ctx.fillStyle = i === state.selectedColor ? '#ff0' : '#fff';
    ctx.beginPath();
    ctx.moveTo(x, TF.stripTop - 1); ctx.lineTo(x - 5, TF.stripTop - 9); ctx.lineTo(x + 5, TF.stripTop - 9);
    ctx.fill();
  });
}

function fmt(v) { return Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-2 && v !== 0) ? v.toExponential(3) : v.toPrecision(4); }

// The handle under (x, y): {kind: 'opacity'|'color', index} or null.
function tfHit(x, y) {
  if (y >= TF.stripTop - 12) {
    const pts = Array.isArray(state.scene.transfer_function.color) ? state.scene.transfer_function.color : state.colorPoints;
    if (!pts) return null;
    for (let i = 0; i < pts.length; i++) if (Math.abs(tfX(pts[i][0]) - x) <= 6) return { kind: 'color', index: i };
    return null;
  }
  const op = state.scene.transfer_function.opacity;
  for (let i = 0; i < op.length; i++)
    if (Math.hypot(tfX(op[i][0]) - x, tfY(op[i][1]) - y) <= 7) return { kind: 'opacity', index: i };
  return null;
}

// Keeps point i between its neighbours (the list stays sorted by u).
function placeU(list, i, u) {
  const lo = i > 0 ? list[i - 1][0] : 0, hi = i + 1 < list.length ? list[i + 1][0] : 1;
  return Math.min(hi, Math.max(lo, u));
}

function r4(x) { return Math.round(x * 1e4) / 1e4; }

function bindTF() {
  const cv = $('tf');
  let drag = null;
  const pos = (e) => { const r = cv.getBoundingClientRect(); return [(e.clientX - r.left) * cv.width / r.width, (e.clientY - r.top) * cv.height / r.height]; };
  cv.addEventListener('pointerdown', (e) => {
    if (!state.scene) return;
    const [x, y] = pos(e);
    let hit = tfHit(x, y);
    const tf = state.scene.transfer_function;
    if (!hit) {
      const u = r4(tfU(x));
      if (y >= TF.stripTop - 12) {
        const pts = editableColors();
        if (!pts) return;
        let i = pts.findIndex((p) => p[0] > u);
        if (i < 0) i = pts.length;
        pts.splice(i, 0, [u, ...colorAt(pts, u).map(r4)]);
        hit = { kind: 'color', index: i };
      } else {
        let i = tf.opacity.findIndex((p) => p[0] > u);
        if (i < 0) i = tf.opacity.length;
        tf.opacity.splice(i, 0, [u, r4(tfA(y))]);
        hit = { kind: 'opacity', index: i };
      }
      requestRender(false);
    }
    if (hit.kind === 'color') {
      state.selectedColor = hit.index;
      const pts = editableColors();
      const c = pts[hit.index];
      $('color-pick').value = '#' + [1, 2, 3].map((k) => Math.round(255 * c[k]).toString(16).padStart(2, '0')).join('');
    }
    drag = hit;
    cv.setPointerCapture(e.pointerId);
    drawTF();
  });
  cv.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const [x, y] = pos(e);
    const tf = state.scene.transfer_function;
    if (drag.kind === 'opacity') {
      const p = tf.opacity[drag.index];
      p[0] = r4(placeU(tf.opacity, drag.index, tfU(x)));
      p[1] = r4(tfA(y));
    } else {
      const pts = editableColors();
      pts[drag.index][0] = r4(placeU(pts, drag.index, tfU(x)));
    }
    drawTF();
    requestRender(false);
  });
  const end = () => { drag = null; };
  cv.addEventListener('pointerup', end);
  cv.addEventListener('pointercancel', end);
  cv.addEventListener('dblclick', (e) => {
    if (!state.scene) return;
    const [x, y] = pos(e);
    const hit = tfHit(x, y);
    if (!hit) return;
    if (hit.kind === 'opacity') {
      const op = state.scene.transfer_function.opacity;
      if (op.length > 1) op.splice(hit.index, 1);
    } else {
      const pts = editableColors();
      if (pts.length > 1) pts.splice(hit.index, 1);
      state.selectedColor = -1;
    }
    drawTF();
    requestRender(false);
  });
}

// ---------------------------------------------------------------- test and bench hooks

// Read by tests/browser (what the page shows, where its handles are).
window.gridlight = {
  ready: () => !!state.lastFull && !state.inflight && !state.pending,
  lastFullId: () => (state.lastFull ? state.lastFull.id : 0),
  lastFullPng: () => {
    if (!state.lastFull) return null;
    let s = '';
    const b = state.lastFull.png;
    for (let i = 0; i < b.length; i += 0x8000) s += String.fromCharCode.apply(null, b.subarray(i, i + 0x8000));
    return btoa(s);
  },
  scene: () => state.scene,
  lastFullHeader: () => (state.lastFull ? state.lastFull.header : null),
  frames: () => state.frames.slice(),
  opacityHandle: (i) => {
    const cv = $('tf'), r = cv.getBoundingClientRect(), p = state.scene.transfer_function.opacity[i];
    return { x: r.left + tfX(p[0]) * r.width / cv.width, y: r.top + tfY(p[1]) * r.height / cv.height };
  },
};

bindControls();
bindView();
bindTF();
connect();
