// The page of `lamina serve`: sends the view it wants over a WebSocket, shows
// the JPEG frames that come back (the server lowers their quality while the
// view moves and refines them at rest), and keeps the view in the URL.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const $ = (id) => document.getElementById(id);
const view = $('view');
const viewContext = view.getContext('2d');
const tfCanvas = $('tf');

const defaults = {
  volume: 0, azimuth: 0, elevation: 0, zoom: 1, pan: [0, 0], perspective: false, width: 512, height: 512,
  mode: 'slice3d', rate: 2, shading: false, mip: false, preset: '', opacity: [], background: [0, 0, 0],
  crosshair: [0.5, 0.5, 0.5],
};

// The view: the URL's fragment (#state=JSON) over the defaults.
function stateFromUrl() {
  const hash = new URLSearchParams(location.hash.slice(1)).get('state');
  if (!hash) return { ...defaults };
  try { return { ...defaults, ...JSON.parse(hash) }; } catch (e) { return { ...defaults }; }
}
let state = stateFromUrl();
let hello = null;
let socket = null;
let seq = 0;
let shownSeq = -1;
let dirty = true;            // the view changed since it was last sent
let slicesDirty = true;
let interacting = false;
let histogram = null;        // {range, counts, tf} of the selected volume and preset
const status = { seq: -1, final: false, width: 0, height: 0, bytes: 0, frames: 0, error: '' };
window.laminaStatus = status;

function send(message) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
}

function setStatus(text, error) {
  $('status').textContent = text;
  $('status').classList.toggle('error', !!error);
}

// --- The view's size follows its panel, in device pixels.
function fitView() {
  const ratio = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(view.clientWidth * ratio));
  const h = Math.max(1, Math.round(view.clientHeight * ratio));
  if (w !== state.width || h !== state.height) {
    state.width = Math.min(w, 4096);
    state.height = Math.min(h, 4096);
    changed();
  }
}

function changed() {
  dirty = true;
  status.final = false;
  document.body.dataset.final = 'false';
}

function writeUrl() {
  const fragment = 'state=' + encodeURIComponent(JSON.stringify(state));
  history.replaceState(null, '', location.pathname + location.search + '#' + fragment);
  $('png').href = 'png?token=' + encodeURIComponent(token) + '&state=' + encodeURIComponent(JSON.stringify(state));
}

// One view message an animation frame at most; the server draws the latest.
function tick() {
  if (dirty && hello && volumeLoaded(state.volume)) {
    dirty = false;
    send({ type: 'view', seq: ++seq, interacting, state });
    writeUrl();
  }
  if (slicesDirty && hello && volumeLoaded(state.volume)) {
    slicesDirty = false;
    send({ type: 'slices', seq, state });
  }
  requestAnimationFrame(tick);
}

function volumeLoaded(index) {
  return hello && hello.volumes[index] && hello.volumes[index].loaded;
}

// --- Frames and slices: one binary message, [u32 header length][JSON header][JPEG].
async function onBinary(buffer) {
  const length = new DataView(buffer).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
  const blob = new Blob([new Uint8Array(buffer, 4 + length)], { type: 'image/jpeg' });
  const bitmap = await createImageBitmap(blob);
  if (header.type === 'frame') {
    send({ type: 'ack', frame: header.frame });  // the server draws the next frame once this one has arrived
    if (header.seq < shownSeq) return;
    shownSeq = header.seq;
    view.width = header.view_width;
    view.height = header.view_height;
    viewContext.imageSmoothingEnabled = true;
    viewContext.imageSmoothingQuality = 'high';
    viewContext.drawImage(bitmap, 0, 0, view.width, view.height);
    Object.assign(status, { seq: header.seq, final: header.final && header.seq === seq, width: header.width,
                            height: header.height, bytes: buffer.byteLength, frames: status.frames + 1 });
    document.body.dataset.final = String(status.final);
    setStatus(`${header.width}x${header.height}` + (header.final ? ' full' : ` (1/${header.image_divisor} image, ` +
              `1/${header.sample_factor} samples)`) + `, ${header.ms.toFixed(0)} ms, ` +
              `${(buffer.byteLength / 1024).toFixed(0)} KiB`);
  } else if (header.type === 'slice') {
    drawSlice(header, bitmap);
  }
}

function onText(message) {
  const m = JSON.parse(message);
  if (m.type === 'hello') {
    hello = m;
    fillControls();
    showProgress();
    requestHistogram();
    changed();
  } else if (m.type === 'volume') {
    const was = volumeLoaded(m.volume.index);
    hello.volumes[m.volume.index] = m.volume;
    fillVolumeNames();
    showProgress();
    if (!was && m.volume.loaded && m.volume.index === state.volume) {
      requestHistogram();
      slicesDirty = true;
      changed();
    }
  } else if (m.type === 'histogram') {
    if (m.volume === state.volume && m.preset === state.preset) {
      histogram = m;
      drawTransferFunction();
    }
  } else if (m.type === 'error') {
    status.error = m.message;
    setStatus(m.message, true);
  }
}

function connect() {
  const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
  socket = new WebSocket(`${scheme}//${location.host}/ws?token=${encodeURIComponent(token)}`);
  socket.binaryType = 'arraybuffer';
  socket.onmessage = (e) => (typeof e.data === 'string' ? onText(e.data) : onBinary(e.data));
  socket.onclose = () => { setStatus('disconnected from the server', true); hello = null; };
}

// --- Controls.
function fillVolumeNames() {
  const select = $('volume');
  hello.volumes.forEach((v, i) => {
    const text = v.name + (v.error ? ' (failed)' : v.loaded ? '' : ' (loading)');
    if (select.options[i]) select.options[i].textContent = text;
    else select.add(new Option(text, String(i)));
  });
  select.value = String(state.volume);
}

function fillControls() {
  fillVolumeNames();
  // Only the modes this server draws (lamina-mpi serve: slice3d).
  for (const option of [...$('mode').options]) if (!hello.modes.includes(option.value)) option.remove();
  const preset = $('preset');
  preset.innerHTML = '';
  preset.add(new Option('(volume default)', ''));
  for (const name of hello.presets) preset.add(new Option(name, name));
  syncControls();
}

function syncControls() {
  $('mode').value = state.mode;
  $('rate').value = String(Math.log2(state.rate));
  $('rate-value').textContent = String(state.rate);
  $('shading').checked = state.shading;
  $('mip').checked = state.mip;
  $('perspective').checked = state.perspective;
  $('background').value = state.background.join(',');
  $('preset').value = state.preset;
}

function showProgress() {
  const v = hello.volumes[state.volume];
  const loading = v && !v.loaded && !v.error;
  $('progress').hidden = !loading;
  if (loading) {
    $('progress-text').textContent = `${v.name}: ${v.phase || 'waiting'} ${(100 * v.fraction).toFixed(0)}%`;
    $('progress-bar').value = v.fraction;
  }
  if (v && v.error) setStatus(v.name + ': ' + v.error, true);
}

function requestHistogram() {
  histogram = null;
  if (volumeLoaded(state.volume)) send({ type: 'histogram', volume: state.volume, preset: state.preset });
}

function bindControls() {
  $('volume').onchange = () => {
    state.volume = Number($('volume').value);
    state.opacity = [];
    showProgress();
    requestHistogram();
    slicesDirty = true;
    changed();
  };
  $('mode').onchange = () => { state.mode = $('mode').value; changed(); };
  $('rate').oninput = () => {
    state.rate = Math.pow(2, Number($('rate').value));
    $('rate-value').textContent = String(state.rate);
    changed();
  };
  $('shading').onchange = () => { state.shading = $('shading').checked; if (state.shading) state.mip = false; syncControls(); changed(); };
  $('mip').onchange = () => { state.mip = $('mip').checked; if (state.mip) state.shading = false; syncControls(); changed(); };
  $('perspective').onchange = () => { state.perspective = $('perspective').checked; changed(); };
  $('background').onchange = () => { state.background = $('background').value.split(',').map(Number); changed(); };
  $('preset').onchange = () => { state.preset = $('preset').value; state.opacity = []; requestHistogram(); changed(); };
  $('reset').onclick = () => {
    Object.assign(state, { azimuth: 0, elevation: 0, zoom: 1, pan: [0, 0] });
    changed();
  };
}

// --- Orbit, pan and zoom with mouse, pen and touch (pointer events).
const pointers = new Map();
let pinch = null;

function bindView() {
  view.addEventListener('pointerdown', (e) => {
    view.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, button: e.button, shift: e.shiftKey });
    interacting = true;
    pinch = pointers.size === 2 ? pinchOf() : null;
  });
  view.addEventListener('pointermove', (e) => {
    const p = pointers.get(e.pointerId);
    if (!p) return;
    const dx = e.clientX - p.x, dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    if (pointers.size === 2) {
      const now = pinchOf();
      state.zoom = clamp(state.zoom * now.distance / Math.max(1, pinch.distance), 0.01, 100);
      panBy(now.x - pinch.x, now.y - pinch.y);
      pinch = now;
    } else if (p.button === 2 || p.button === 1 || p.shift) {
      panBy(dx, dy);
    } else {
      state.azimuth -= 0.4 * dx;
      state.elevation = clamp(state.elevation + 0.4 * dy, -90, 90);
    }
    changed();
  });
  const end = (e) => {
    pointers.delete(e.pointerId);
    pinch = pointers.size === 2 ? pinchOf() : null;
    if (pointers.size === 0) { interacting = false; changed(); }
  };
  view.addEventListener('pointerup', end);
  view.addEventListener('pointercancel', end);
  view.addEventListener('contextmenu', (e) => e.preventDefault());
  view.addEventListener('wheel', (e) => {
    e.preventDefault();
    state.zoom = clamp(state.zoom * Math.pow(1.15, -Math.sign(e.deltaY)), 0.01, 100);
    changed();
  }, { passive: false });
}

function pinchOf() {
  const [a, b] = [...pointers.values()];
  return { x: (a.x + b.x) / 2, y: (a.y + b.y) / 2, distance: Math.hypot(a.x - b.x, a.y - b.y) };
}

// Pan in bounding radii: the view's height spans 2 / zoom of them.
function panBy(dx, dy) {
  const perPixel = 2 / state.zoom / Math.max(1, view.clientHeight);
  state.pan = [clamp(state.pan[0] - dx * perPixel, -100, 100), clamp(state.pan[1] + dy * perPixel, -100, 100)];
}

function clamp(x, lo, hi) { return Math.min(hi, Math.max(lo, x)); }

// --- The transfer-function editor: the histogram (log counts), the preset's
// colours, and the opacity points, in data values.
function opacityPoints() {
  if (state.opacity.length) {
    const out = [];
    for (let i = 0; i < state.opacity.length; i += 2) out.push([state.opacity[i], state.opacity[i + 1]]);
    return out;
  }
  if (!histogram) return [];
  const p = histogram.tf.Points || [];
  const out = [];
  for (let i = 0; i + 1 < p.length; i += 4) out.push([p[i], p[i + 1]]);
  return out;
}

function tfX(x) { const r = histogram.range; return (x - r[0]) / Math.max(1e-30, r[1] - r[0]) * tfCanvas.width; }
function tfValue(px) { const r = histogram.range; return r[0] + px / tfCanvas.width * (r[1] - r[0]); }
function tfY(a) { return (1 - a) * (tfCanvas.height - 12); }

function colorAt(x) {
  const c = histogram.tf.RGBPoints || [];
  if (c.length < 4) return [1, 1, 1];
  if (x <= c[0]) return [c[1], c[2], c[3]];
  for (let i = 4; i + 3 < c.length; i += 4) {
    if (x <= c[i]) {
      const t = (x - c[i - 4]) / Math.max(1e-30, c[i] - c[i - 4]);
      return [0, 1, 2].map((k) => c[i - 3 + k] + t * (c[i + 1 + k] - c[i - 3 + k]));
    }
  }
  return [c[c.length - 3], c[c.length - 2], c[c.length - 1]];
}

function drawTransferFunction() {
  const g = tfCanvas.getContext('2d');
  g.clearRect(0, 0, tfCanvas.width, tfCanvas.height);
  if (!histogram) return;
  const counts = histogram.counts;
  const top = Math.log1p(Math.max(...counts));
  g.fillStyle = '#555';
  const barHeight = tfCanvas.height - 12;
  for (let b = 0; b < counts.length; ++b) {
    const h = barHeight * Math.log1p(counts[b]) / Math.max(1e-30, top);
    g.fillRect(b / counts.length * tfCanvas.width, barHeight - h, Math.max(1, tfCanvas.width / counts.length), h);
  }
  for (let px = 0; px < tfCanvas.width; ++px) {
    const c = colorAt(tfValue(px + 0.5)).map((v) => Math.round(255 * clamp(v, 0, 1)));
    g.fillStyle = `rgb(${c[0]},${c[1]},${c[2]})`;
    g.fillRect(px, tfCanvas.height - 10, 1, 10);
  }
  const points = opacityPoints();
  g.strokeStyle = '#fff';
  g.beginPath();
  points.forEach(([x, a], i) => (i ? g.lineTo(tfX(x), tfY(a)) : g.moveTo(tfX(x), tfY(a))));
  g.stroke();
  g.fillStyle = '#fc4';
  for (const [x, a] of points) g.fillRect(tfX(x) - 3, tfY(a) - 3, 6, 6);
}

let tfDrag = -1;

function tfEvent(e) {
  const r = tfCanvas.getBoundingClientRect();
  return [(e.clientX - r.left) * tfCanvas.width / r.width, (e.clientY - r.top) * tfCanvas.height / r.height];
}

function setOpacity(points) {
  points.sort((p, q) => p[0] - q[0]);
  const flat = [];
  let last = -Infinity;
  for (const [x, a] of points) {
    if (x <= last) continue;  // the server wants strictly increasing x
    flat.push(x, clamp(a, 0, 1));
    last = x;
  }
  state.opacity = flat;
  drawTransferFunction();
  changed();
}

function bindTransferFunction() {
  tfCanvas.addEventListener('pointerdown', (e) => {
    if (!histogram) return;
    const [px, py] = tfEvent(e);
    const points = opacityPoints();
    tfDrag = points.findIndex(([x, a]) => Math.abs(tfX(x) - px) < 6 && Math.abs(tfY(a) - py) < 6);
    if (tfDrag < 0) {
      points.push([tfValue(px), 1 - py / (tfCanvas.height - 12)]);
      setOpacity(points);
      tfDrag = opacityPoints().findIndex(([x]) => Math.abs(tfX(x) - px) < 1);
    }
    tfCanvas.setPointerCapture(e.pointerId);
    interacting = true;
  });
  tfCanvas.addEventListener('pointermove', (e) => {
    if (tfDrag < 0 || !histogram) return;
    const [px, py] = tfEvent(e);
    const points = opacityPoints();
    const lo = tfDrag > 0 ? tfX(points[tfDrag - 1][0]) + 1 : 0;
    const hi = tfDrag + 1 < points.length ? tfX(points[tfDrag + 1][0]) - 1 : tfCanvas.width;
    points[tfDrag] = [tfValue(clamp(px, lo, hi)), clamp(1 - py / (tfCanvas.height - 12), 0, 1)];
    setOpacity(points);
  });
  const end = () => { tfDrag = -1; interacting = false; changed(); };
  tfCanvas.addEventListener('pointerup', end);
  tfCanvas.addEventListener('pointercancel', end);
  tfCanvas.addEventListener('dblclick', (e) => {
    if (!histogram) return;
    const [px, py] = tfEvent(e);
    const points = opacityPoints().filter(([x, a]) => !(Math.abs(tfX(x) - px) < 6 && Math.abs(tfY(a) - py) < 6));
    if (points.length >= 2) setOpacity(points);
  });
}

// --- The slice views: click or drag moves the crosshair.
function drawSlice(header, bitmap) {
  const canvas = $('slice-' + header.axis);
  canvas.width = header.width;
  canvas.height = header.height;
  canvas.style.aspectRatio = `${header.extent[0]} / ${header.extent[1]}`;
  const g = canvas.getContext('2d');
  g.drawImage(bitmap, 0, 0);
  const [u, v, up] = [[1, 2, true], [0, 2, true], [0, 1, false]][header.axis];
  const cx = state.crosshair[u] * header.width;
  const cy = (up ? 1 - state.crosshair[v] : state.crosshair[v]) * header.height;
  g.strokeStyle = '#4f4';
  g.beginPath();
  g.moveTo(cx, 0); g.lineTo(cx, header.height);
  g.moveTo(0, cy); g.lineTo(header.width, cy);
  g.stroke();
}

function bindSlices() {
  for (const axis of [0, 1, 2]) {
    const canvas = $('slice-' + axis);
    const move = (e) => {
      if (e.type === 'pointermove' && !e.buttons) return;
      const r = canvas.getBoundingClientRect();
      const [u, v, up] = [[1, 2, true], [0, 2, true], [0, 1, false]][axis];
      const fx = clamp((e.clientX - r.left) / r.width, 0, 1), fy = clamp((e.clientY - r.top) / r.height, 0, 1);
      state.crosshair[u] = fx;
      state.crosshair[v] = up ? 1 - fy : fy;
      slicesDirty = true;
      writeUrl();
    };
    canvas.addEventListener('pointerdown', move);
    canvas.addEventListener('pointermove', move);
  }
}

bindControls();
bindView();
bindTransferFunction();
bindSlices();
window.addEventListener('resize', fitView);
fitView();
writeUrl();
connect();
requestAnimationFrame(tick);
