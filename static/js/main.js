// The review page: pick or paste a design, preview its axis, run a ride, and
// read the verdict, the coloured axis views, the charts and the danger zones.
// A finished simulation lives at #/simulations/{id}.
import { api, ApiError, axisColumns } from './api.js';
import { createBus } from './bus.js';
import { legendSvg } from './colour.js';
import { createAxisView } from './axisview.js';
import { drawCharts } from './charts.js';
import { createView3d } from './view3d.js';
import { drawZones } from './zones.js';
import { designFromCsv, readFile } from './input.js';
import { gAlongAxis, thinIndices } from './thin.js';

const $ = (id) => document.getElementById(id);
const bus = createBus();
const topView = createAxisView($('top-view'), 'top', bus);
const sideView = createAxisView($('side-view'), 'side', bus);
const view3d = createView3d($('view3d'), bus);
$('legend').innerHTML = legendSvg();

// How many points the page draws at most per series (a 60 s ride has 6,000).
const DRAW_POINTS = 1500;

let previewTimer = null;
let current = { design: null, axis: null };
let pollToken = 0;

function showErrors(box, err) {
  box.innerHTML = '';
  if (!err) return;
  const p = document.createElement('p');
  p.textContent = err instanceof ApiError ? `${err.title}${err.detail ? ': ' + err.detail : ''}` : String(err.message || err);
  box.appendChild(p);
  if (err instanceof ApiError && err.errors.length) {
    const ul = document.createElement('ul');
    for (const e of err.errors) {
      const li = document.createElement('li');
      const code = document.createElement('code');
      code.textContent = e.field || '(design)';
      li.append(code, `: ${e.message}`);
      ul.appendChild(li);
    }
    box.appendChild(ul);
  }
}

function parseDesignText() {
  const text = $('design-text').value.trim();
  if (!text) return null;
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`The design is not valid JSON: ${e.message}`);
  }
}

async function preview() {
  const errBox = $('design-errors');
  let design;
  try {
    design = parseDesignText();
  } catch (e) {
    showErrors(errBox, e);
    return;
  }
  if (!design) return;
  try {
    const geometry = await api.geometry(design);
    showErrors(errBox, null);
    showGeometry(design, geometry);
    topView.draw(current.axis, null, null);
    sideView.draw(current.axis, null, null);
    view3d.build(current.axis, null, null);
  } catch (e) {
    showErrors(errBox, e);
  }
}

// Remembers the design and its sampled axis, and says what the preview found.
function showGeometry(design, geometry) {
  current = { design, axis: axisColumns(geometry) };
  const a = current.axis;
  const info = $('geometry-info');
  info.innerHTML = '';
  const p = document.createElement('p');
  p.textContent = `${geometry.name ? geometry.name + ': ' : ''}axis ${a.length.toFixed(1)} m long${a.drop != null ? `, ${a.drop.toFixed(1)} m drop` : ''}.`;
  info.appendChild(p);
  if (a.audit.length) {
    // The design audit's findings, folded: a long list would push the ride
    // controls out of sight.
    const det = document.createElement('details');
    det.className = 'audit';
    const sum = document.createElement('summary');
    sum.textContent = `Design audit: ${a.audit.length} finding${a.audit.length === 1 ? '' : 's'}`;
    const ul = document.createElement('ul');
    for (const f of a.audit) {
      const li = document.createElement('li');
      li.textContent = f.message || f.detail || JSON.stringify(f);
      ul.appendChild(li);
    }
    det.append(sum, ul);
    info.appendChild(det);
  }
}

function schedulePreview() {
  clearTimeout(previewTimer);
  previewTimer = setTimeout(preview, 350);
}

function options() {
  const num = (id) => {
    const v = $(id).value.trim();
    return v === '' ? undefined : Number(v);
  };
  const o = { rider: $('rider').value };
  const speed = num('start-speed'), friction = num('friction'), filter = num('g-filter');
  if (speed !== undefined) o.start_speed_mps = speed;
  if (friction !== undefined) o.friction = friction;
  if (filter !== undefined) o.g_filter_hz = filter;
  return o;
}

async function run() {
  const errBox = $('run-errors');
  showErrors(errBox, null);
  let design;
  try {
    design = parseDesignText();
    if (!design) throw new Error('Pick an example or paste a design first.');
  } catch (e) {
    showErrors(errBox, e);
    return;
  }
  $('run').disabled = true;
  try {
    const job = await api.submit(design, options());
    location.hash = `#/simulations/${job.id}`;
  } catch (e) {
    showErrors(errBox, e);
    $('run').disabled = false;
  }
}

function setProgress(fraction, text) {
  $('progress-box').hidden = fraction == null;
  $('progress').value = fraction ?? 0;
  $('progress-text').textContent = text || '';
}

async function openSimulation(id) {
  const token = ++pollToken;
  $('run').disabled = true;
  showErrors($('run-errors'), null);
  try {
    let job = await api.job(id);
    while (job.status === 'queued' || job.status === 'running') {
      setProgress(job.progress || 0, `${job.status} ${Math.round((job.progress || 0) * 100)} %`);
      await new Promise((r) => setTimeout(r, 250));
      if (token !== pollToken) return;
      job = await api.job(id);
    }
    setProgress(null);
    if (job.status !== 'done') {
      throw new Error(`Simulation ${id} is ${job.status}${job.error ? ': ' + (job.error.detail || job.error) : ''}`);
    }
    const [series, design] = await Promise.all([api.series(id), job.design ? job.design : api.design(id)]);
    if (token !== pollToken) return;
    if (!current.design || JSON.stringify(current.design) !== JSON.stringify(design)) {
      $('design-text').value = JSON.stringify(design, null, 2);
      $('example').value = '';
      showGeometry(design, await api.geometry(design));
    }
    showResult(id, job.result, series);
  } catch (e) {
    setProgress(null);
    showErrors($('run-errors'), e);
  } finally {
    if (token === pollToken) $('run').disabled = false;
  }
}

function showResult(id, result, series) {
  const v = $('verdict');
  const pass = result.verdict.pass;
  v.dataset.verdict = pass ? 'pass' : 'fail';
  v.innerHTML = '';
  const big = document.createElement('p');
  big.className = 'big';
  big.textContent = pass ? `PASS (${result.verdict.standard})` : `FAIL (${result.verdict.standard})`;
  v.appendChild(big);
  const lines = pass ? result.verdict.warnings || [] : result.verdict.reasons || [];
  if (lines.length) {
    const h = document.createElement('p');
    h.textContent = pass ? 'Warnings:' : 'Reasons:';
    const ul = document.createElement('ul');
    for (const l of lines) {
      const li = document.createElement('li');
      li.textContent = l;
      ul.appendChild(li);
    }
    v.append(h, ul);
  }
  const s = result.summary;
  const tiles = [
    ['outcome', s.outcome],
    ['ride time', `${s.ride_time_s.toFixed(2)} s`],
    ['exit speed', s.exit_speed_mps == null ? '—' : `${s.exit_speed_mps.toFixed(2)} m/s`],
    ['max speed', `${s.max_speed_mps.toFixed(2)} m/s`],
    ['max G (filtered)', `${s.max_g.toFixed(2)} g at ${s.max_g_at_m.toFixed(1)} m`],
    ['max G (raw)', `${s.max_g_raw.toFixed(2)} g`],
    ['length / drop', `${s.slide_length_m.toFixed(1)} m / ${s.drop_m.toFixed(1)} m`],
    ['rider', s.rider],
  ];
  $('summary').innerHTML = '';
  for (const [k, val] of tiles) {
    const d = document.createElement('div');
    const b = document.createElement('b');
    b.textContent = val;
    d.append(k, b);
    $('summary').appendChild(d);
  }
  // Thin the series for drawing, keeping G peaks.
  const idx = thinIndices(series.t_s.length, DRAW_POINTS, series.g_filtered);
  const pick = (col) => idx.map((i) => col[i]);
  const thin = {};
  for (const k of Object.keys(series)) if (Array.isArray(series[k])) thin[k] = pick(series[k]);
  // Angles are reported in (-180, 180]; drawn unwrapped, a full turn of the
  // rider reads as a turn, not as a jump across the chart.
  for (const k of ['roll_deg', 'yaw_deg', 'wall_angle_deg']) if (thin[k]) thin[k] = unwrapDeg(thin[k]);
  const order = thin.s_m.map((_, i) => i).sort((a, b) => thin.s_m[a] - thin.s_m[b]);
  const ride = { s: thin.s_m, x: thin.x_m, y: thin.y_m, z: thin.z_m, sOrder: order, sSorted: order.map((i) => thin.s_m[i]) };
  const gAxis = gAlongAxis(current.axis.s, series.s_m, series.g_filtered);
  topView.draw(current.axis, gAxis, ride);
  sideView.draw(current.axis, gAxis, ride);
  view3d.build(current.axis, gAxis, ride);
  drawCharts($('charts'), thin, bus);
  drawZones(document.querySelector('#zones tbody'), result.danger_zones, bus);
  const link = `${location.origin}${location.pathname}#/simulations/${id}`;
  $('share').textContent = '';
  const a = document.createElement('a');
  a.href = link;
  a.textContent = link;
  $('share').append('Link to this result: ', a);
}

function unwrapDeg(v) {
  const out = v.slice();
  for (let i = 1; i < out.length; i++) {
    let d = out[i] - out[i - 1];
    d -= 360 * Math.round(d / 360);
    out[i] = out[i - 1] + d;
  }
  return out;
}

function route() {
  const m = location.hash.match(/^#\/simulations\/([^/]+)$/);
  if (m) openSimulation(decodeURIComponent(m[1]));
}

async function init() {
  const sel = $('example');
  try {
    const list = await api.examples();
    const items = Array.isArray(list) ? list : list.examples || [];
    sel.innerHTML = '<option value="">— choose an example —</option>';
    for (const ex of items) {
      const o = document.createElement('option');
      o.value = ex.name;
      o.textContent = ex.title || ex.name;
      sel.appendChild(o);
    }
  } catch (e) {
    sel.innerHTML = '<option value="">(examples unavailable)</option>';
    showErrors($('design-errors'), e);
  }
  sel.addEventListener('change', async () => {
    if (!sel.value) return;
    try {
      const design = await api.example(sel.value);
      $('design-text').value = JSON.stringify(design, null, 2);
      await preview();
    } catch (e) {
      showErrors($('design-errors'), e);
    }
  });
  $('design-text').addEventListener('input', schedulePreview);
  $('design-file').addEventListener('change', async (e) => {
    const f = e.target.files[0];
    if (!f) return;
    $('design-text').value = await readFile(f);
    await preview();
  });
  $('csv-file').addEventListener('change', async (e) => {
    const f = e.target.files[0];
    if (!f) return;
    try {
      const design = designFromCsv(await readFile(f), f.name.replace(/\.[^.]*$/, ''));
      $('design-text').value = JSON.stringify(design, null, 2);
      await preview();
    } catch (err) {
      showErrors($('design-errors'), err);
    }
  });
  $('run').addEventListener('click', run);
  window.addEventListener('hashchange', route);
  route();
}

init();
