// brdfkit view: the page's script. It builds requests and shows answers;
// every picture and every error is computed by brdfkit on the server.
'use strict';

const $ = (s) => document.querySelector(s);
const SLIDER_STEPS = 1000;
// Half the width of the square a sphere image spans (the sphere has radius
// 1): brdfkit::render::sphere::FRAME_HALF_EXTENT.
const FRAME_HALF_EXTENT = 1.04;

const state = {
  datasets: [],
  tables: {},      // model name -> parameter table
  fits: [],        // fit reports of the current dataset
  dataset: null,   // current dataset
  model: null,     // selected model name
  params: {},      // the edited material's parameters
  light: [-0.4, 0.4, 0.8246],
  exposure: 0,
  errorSeq: 0,
};

async function getJSON(url, opts) {
  const r = await fetch(url, opts);
  const j = await r.json();
  if (!r.ok) throw new Error(`${j.field}: ${j.error}`);
  return j;
}

function status(text, bad) {
  const s = $('#status');
  s.textContent = text;
  s.className = bad ? 'bad' : '';
}

// Sets an image's source, at most one request in flight per image: a newer
// source waits for the current one and replaces any older waiting one.
function setSrc(img, url) {
  if (img.dataset.loading === '1') {
    img.dataset.next = url;
    return;
  }
  if (img.getAttribute('src') === url) return;
  img.dataset.loading = '1';
  img.dataset.state = 'loading';
  img.onload = img.onerror = (ev) => {
    img.dataset.loading = '0';
    const next = img.dataset.next;
    delete img.dataset.next;
    if (next && next !== img.getAttribute('src')) {
      setSrc(img, next);
    } else {
      img.dataset.state = ev.type === 'load' ? 'loaded' : 'failed';
    }
  };
  img.src = url;
}

function materialOf(model, params) {
  return { model, params };
}

function currentMaterial() {
  return materialOf(state.model, state.params);
}

function fitOf(model) {
  return state.fits.find((f) => f.model === model);
}

function sphereURL(query) {
  const q = new URLSearchParams(query);
  q.set('light', state.light.map((x) => x.toFixed(5)).join(','));
  q.set('exposure', String(state.exposure));
  return '/api/sphere.png?' + q.toString();
}

function fmt(x) {
  if (typeof x !== 'number') return String(x);
  if (x === 0) return '0';
  const a = Math.abs(x);
  return a >= 1e4 || a < 1e-3 ? x.toExponential(3) : x.toPrecision(4);
}

// ---- spheres ----

function buildSpheres() {
  const box = $('#spheres');
  box.textContent = '';
  const add = (id, caption, query) => {
    const fig = document.createElement('figure');
    const img = document.createElement('img');
    img.id = id;
    img.className = 'sphere';
    img.alt = caption;
    img.width = 256;
    img.height = 256;
    img.draggable = false;
    img.dataset.query = JSON.stringify(query);
    const cap = document.createElement('figcaption');
    cap.textContent = caption;
    fig.append(img, cap);
    box.append(fig);
    attachDrag(img);
  };
  if (state.dataset.tabulated) add('sphere-data', 'data', { dataset: state.dataset.id });
  for (const f of state.fits) {
    add(`sphere-fit-${f.model}`, `${f.model} (fit)`, { material: JSON.stringify(f.material) });
  }
  add('sphere-current', 'edited', null);
}

function renderSpheres() {
  for (const img of document.querySelectorAll('img.sphere')) {
    const q = JSON.parse(img.dataset.query);
    const query = q === null ? { material: JSON.stringify(currentMaterial()) } : q;
    setSrc(img, sphereURL(query));
  }
  const cap = $('#sphere-current') && $('#sphere-current').nextSibling;
  if (cap) cap.textContent = `${state.model} (edited)`;
}

// Dragging puts the light where the mirror highlight lands on the pointer:
// the light is the view direction (+z) mirrored about the sphere's normal
// under the pointer.
function attachDrag(img) {
  const move = (ev) => {
    const r = img.getBoundingClientRect();
    const a = ((2 * (ev.clientX - r.left)) / r.width - 1) * FRAME_HALF_EXTENT;
    const b = (1 - (2 * (ev.clientY - r.top)) / r.height) * FRAME_HALF_EXTENT;
    const r2 = a * a + b * b;
    if (r2 >= 1) return;
    const n = [a, b, Math.sqrt(1 - r2)];
    state.light = [2 * n[2] * n[0], 2 * n[2] * n[1], 2 * n[2] * n[2] - 1];
    renderSpheres();
  };
  img.addEventListener('pointerdown', (ev) => {
    img.setPointerCapture(ev.pointerId);
    move(ev);
  });
  img.addEventListener('pointermove', (ev) => {
    if (img.hasPointerCapture(ev.pointerId)) move(ev);
  });
}

// ---- parameter controls ----

function sliderRange(spec, value) {
  let [lo, hi] = spec.search;
  if (!(isFinite(lo) && isFinite(hi)) || hi <= lo) [lo, hi] = spec.range;
  if (!isFinite(hi)) hi = Math.max(1, lo * 10);
  if (typeof value === 'number') {
    lo = Math.min(lo, value);
    hi = Math.max(hi, value);
  }
  if (spec.log && lo <= 0) lo = Math.min(hi * 1e-6, typeof value === 'number' && value > 0 ? value : hi * 1e-6);
  return [lo, hi];
}

function toSlider(spec, [lo, hi], v) {
  const t = spec.log ? Math.log(v / lo) / Math.log(hi / lo) : (v - lo) / (hi - lo);
  return Math.round(Math.min(1, Math.max(0, t)) * SLIDER_STEPS);
}

function fromSlider(spec, [lo, hi], s) {
  const t = s / SLIDER_STEPS;
  return spec.log ? lo * Math.pow(hi / lo, t) : lo + (hi - lo) * t;
}

function channelNames(n) {
  const ch = state.dataset.channels;
  if (Array.isArray(ch) && ch.length === n) return ch;
  if (ch && ch.lambda_nm && ch.lambda_nm.length === n) return ch.lambda_nm.map((l) => `${l} nm`);
  return Array.from({ length: n }, (_, i) => String(i));
}

// One slider: `get()` reads the value, `set(v)` stores it.
function slider(box, label, spec, value, set, enabled) {
  const row = document.createElement('label');
  const name = document.createElement('span');
  name.textContent = label;
  name.title = `${spec.meaning} (accepted ${spec.open_below ? '(' : '['}${spec.range[0]}, ${spec.range[1]}]${spec.log ? ', log scale' : ''})`;
  const input = document.createElement('input');
  input.type = 'range';
  input.min = '0';
  input.max = String(SLIDER_STEPS);
  input.step = '1';
  input.name = label;
  const out = document.createElement('output');
  const range = sliderRange(spec, value);
  input.value = String(toSlider(spec, range, value));
  out.textContent = fmt(value);
  input.addEventListener('input', () => {
    const v = fromSlider(spec, range, Number(input.value));
    out.textContent = fmt(v);
    set(v);
    changed(false);
  });
  input.addEventListener('change', () => changed(true));
  row.append(name, input, out);
  if (enabled === false) row.classList.add('off');
  box.append(row);
  return row;
}

// Many bands: one slider scales the fitted values (each kept in the
// parameter's accepted range).
function scaleSlider(box, spec, values, set) {
  const base = values.slice();
  const scaleSpec = { ...spec, range: [0, 4], search: [0, 2], log: false, meaning: `${spec.meaning}: × the fitted spectrum` };
  slider(box, `${spec.name}×`, scaleSpec, 1, (k) => {
    set(base.map((x) => Math.min(spec.range[1], Math.max(spec.range[0], x * k))));
  });
}

function buildParams() {
  const box = $('#params');
  box.textContent = '';
  const table = state.tables[state.model];
  const fitted = fitOf(state.model).material.params;
  state.params = JSON.parse(JSON.stringify(fitted));
  for (const spec of table) {
    const v = state.params[spec.name];
    if (spec.role === 'choice') {
      const row = document.createElement('label');
      const name = document.createElement('span');
      name.textContent = spec.name;
      name.title = spec.meaning;
      const sel = document.createElement('select');
      sel.name = spec.name;
      for (const c of spec.choices) sel.add(new Option(c, c, false, c === (v || spec.choices[0])));
      sel.addEventListener('change', () => {
        state.params[spec.name] = sel.value;
        changed(true);
      });
      row.append(name, sel, document.createElement('span'));
      box.append(row);
    } else if (Array.isArray(v)) {
      const names = channelNames(v.length);
      if (v.length <= 3) {
        v.forEach((x, i) => slider(box, `${spec.name}[${names[i]}]`, spec, x, (y) => { state.params[spec.name][i] = y; }));
      } else {
        scaleSlider(box, spec, v, (xs) => { state.params[spec.name] = xs; });
      }
    } else if (v && typeof v === 'object' && Array.isArray(v.values)) {
      // A sampled spectrum {lambda_nm, values}.
      scaleSlider(box, spec, v.values, (xs) => { state.params[spec.name] = { ...v, values: xs }; });
    } else if (typeof v === 'number') {
      slider(box, spec.name, spec, v, (y) => { state.params[spec.name] = y; });
    } else {
      // Not in the fitted material (an exact-Fresnel η when the fit used
      // Schlick): a slider that enters the material once moved.
      const mid = spec.log ? Math.sqrt(Math.max(spec.search[0], 1e-6) * spec.search[1]) : (spec.search[0] + spec.search[1]) / 2;
      const row = slider(box, spec.name, spec, isFinite(mid) ? mid : 1, (y) => {
        state.params[spec.name] = y;
        row.classList.remove('off');
      }, false);
    }
  }
}

// ---- updates ----

let pending = null;
function changed(full) {
  pending = pending === 'full' || full ? 'full' : 'quick';
  requestAnimationFrame(() => {
    if (!pending) return;
    const kind = pending;
    pending = null;
    renderSpheres();
    updateError();
    if (kind === 'full') renderSlice();
    updateDownload();
  });
}

async function updateError() {
  const seq = ++state.errorSeq;
  const el = $('#error');
  try {
    const r = await getJSON(`/api/error?dataset=${encodeURIComponent(state.dataset.id)}`, {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(currentMaterial()),
    });
    if (seq !== state.errorSeq) return;
    const fit = fitOf(state.model);
    el.textContent = `${r.metric} RMSE ${fmt(r.error.metric_rmse)} (fit ${fmt(fit.error.metric_rmse)}), max |error| ${fmt(r.error.max_abs)}`;
    el.className = '';
    el.dataset.value = String(r.error.metric_rmse);
  } catch (e) {
    if (seq !== state.errorSeq) return;
    el.textContent = `error: ${e.message}`;
    el.className = 'bad';
    el.dataset.value = '';
  }
}

function renderSlice() {
  const q = new URLSearchParams({
    dataset: state.dataset.id,
    theta_i: $('#theta-i').value,
    scale: $('#scale').value,
    material: JSON.stringify(currentMaterial()),
  });
  setSrc($('#slice'), '/api/slice.svg?' + q.toString());
}

function updateDownload() {
  const a = $('#download');
  if (a.href.startsWith('blob:')) URL.revokeObjectURL(a.href);
  a.href = URL.createObjectURL(new Blob([JSON.stringify(currentMaterial(), null, 2) + '\n'], { type: 'application/json' }));
  a.download = `${state.model}.json`;
}

function fillFits() {
  const body = $('#fits tbody');
  body.textContent = '';
  for (const f of state.fits) {
    const tr = document.createElement('tr');
    for (const c of [f.model, f.solver, fmt(f.error.metric_rmse), fmt(f.seconds), String(f.converged)]) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.append(td);
    }
    body.append(tr);
  }
}

async function selectDataset(id) {
  state.dataset = state.datasets.find((d) => d.id === id);
  state.fits = await getJSON(`/api/fits?dataset=${encodeURIComponent(id)}`);
  const ms = $('#model');
  ms.textContent = '';
  for (const f of state.fits) ms.add(new Option(f.model, f.model));
  const best = state.fits.reduce((a, b) => (b.error.metric_rmse < a.error.metric_rmse ? b : a));
  state.model = best.model;
  ms.value = best.model;
  const ts = $('#theta-i');
  ts.textContent = '';
  for (const t of state.dataset.slice_theta_i_deg) ts.add(new Option(`${t}°`, String(t)));
  fillFits();
  buildSpheres();
  buildParams();
  setSrc($('#error-time'), `/api/error_time.svg?dataset=${encodeURIComponent(id)}`);
  const failed = state.dataset.failed.map((f) => `${f.model} failed: ${f.error}`).join('; ');
  status(`${state.dataset.name}: ${state.dataset.samples} samples (${state.dataset.format}), ${state.fits.length} fits${failed ? '; ' + failed : ''}`, !!failed);
  changed(true);
}

async function main() {
  try {
    const [datasets, models] = await Promise.all([getJSON('/api/datasets'), getJSON('/api/models')]);
    state.datasets = datasets;
    for (const m of models) state.tables[m.name] = m.params;
    const ds = $('#dataset');
    for (const d of datasets) ds.add(new Option(d.name, d.id));
    ds.addEventListener('change', () => selectDataset(ds.value).catch((e) => status(e.message, true)));
    $('#model').addEventListener('change', () => {
      state.model = $('#model').value;
      buildParams();
      changed(true);
    });
    $('#reset').addEventListener('click', () => {
      buildParams();
      changed(true);
    });
    $('#exposure').addEventListener('input', () => {
      state.exposure = Number($('#exposure').value);
      $('#exposure-out').textContent = `${state.exposure} EV`;
      renderSpheres();
    });
    $('#theta-i').addEventListener('change', renderSlice);
    $('#scale').addEventListener('change', renderSlice);
    if (datasets.length === 0) {
      status('no datasets', true);
      return;
    }
    await selectDataset(datasets[0].id);
  } catch (e) {
    status(`error: ${e.message}`, true);
  }
}

main();
