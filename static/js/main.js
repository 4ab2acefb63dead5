// The review page: pick or paste a design (JSON, or a CAD centreline as CSV,
// which the service reads), preview its axis, run a ride or the acceptance
// check, and read the verdict, the coloured axis views, the charts and the
// danger zones. A finished job lives at #/simulations/{id} or #/checks/{id}.
// What the service knows (defaults, rider presets, rule sets and their G
// limits, the danger-zone kinds, the G colour scale) comes from it:
// GET /api/v1/defaults once, and each result's rule_set.
import { api, ApiError, axisColumns, hasToken, setToken } from './api.js';
import { createBus } from './bus.js';
import { createAxisView } from './axisview.js';
import { drawCharts, drawCheckBudget, drawEnvelopeCharts } from './charts.js';
import { createView3d } from './view3d.js';
import { drawZones } from './zones.js';
import { designText, isJsonText, readFile } from './input.js';
import { colourOf, legendHtml, limitsFor, setName } from './rules.js';
import { gAlongAxis, thinIndices } from './thin.js';
import { airborneStretches, failureMarkers } from './markers.js';
import { setZoneKinds } from './kinds.js';
import { setColourScale } from './colour.js';
import { initMeasured, clearComparison } from './measured.js';
import { initRevisions, clearDiff } from './revisions.js';

const $ = (id) => document.getElementById(id);
const bus = createBus();
const topView = createAxisView($('top-view'), 'top', bus);
const sideView = createAxisView($('side-view'), 'side', bus);
const view3d = createView3d($('view3d'), bus);

// How many points the page draws at most per series (a 60 s ride has 6,000).
const DRAW_POINTS = 1500;

let previewTimer = null;
// The design shown, its sampled axis, and the text it was read from.
let current = { design: null, axis: null, source: null };
// Whether the design on screen could not be read (a bad file or text): then
// nothing runs, and no verdict shows, until it can.
let designBroken = false;

// Takes away the verdict and results on show: the design changed under them.
function clearResult() {
  const v = $('verdict');
  v.removeAttribute('data-verdict');
  v.removeAttribute('data-state');
  v.innerHTML = '';
  $('summary').innerHTML = '';
  $('charts').innerHTML = '';
  $('check-links').innerHTML = '';
  $('share').textContent = '';
  const tbody = document.querySelector('#zones tbody');
  if (tbody) tbody.innerHTML = '';
  showHints(null);
  // A measured run, or an old revision, was compared with the design that
  // was on screen.
  clearComparison();
  clearDiff();
}

// The design on screen could not be read: say so with `err`, and let no
// earlier verdict stand beside it.
function designFailed(err) {
  designBroken = true;
  clearResult();
  // The findings and the length shown were the earlier design's.
  $('geometry-info').innerHTML = '';
  // Nor the earlier design's axis and path.
  topView.draw(null);
  sideView.draw(null);
  view3d.build(null);
  showErrors($('design-errors'), err);
}
let pollToken = 0;
let previewToken = 0;
// GET /api/v1/defaults, or null while unread (or when it failed).
let defaults = null;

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

function parseJson(text) {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`The design is not valid JSON: ${e.message}`);
  }
}

// A CAD centreline read by the service in the units and with the up axis
// chosen beside the upload: its geometry, whose `design` is the design to
// submit.
function readCsv(text, name) {
  const frame = {};
  // Sent only when chosen: metres with z up is the service's own default.
  if ($('csv-units').value !== 'm') frame.units = $('csv-units').value;
  if ($('csv-up').value !== 'z') frame.up_axis = $('csv-up').value;
  return api.geometryCsv(text, { name, ...frame });
}

// The last CSV file uploaded, read again when its units or up axis change.
let lastCsv = null;

// Reads an uploaded CSV centreline and shows the design read from it.
async function openCsv(text, name) {
  const token = ++previewToken;
  try {
    const geometry = await readCsv(text, name);
    if (token !== previewToken) return;
    const shown = designText(geometry.design);
    $('design-text').value = shown;
    $('example').value = '';
    showErrors($('design-errors'), null);
    clearResult();
    designBroken = false;
    showPreview(geometry.design, geometry, shown, true);
    updateCheckUses();
  } catch (err) {
    if (token === previewToken) designFailed(err);
  }
}

// The design text read: JSON here, CSV by the service. Returns { design, geometry }.
async function readDesign(text) {
  if (isJsonText(text)) {
    const design = parseJson(text);
    return { design, geometry: await api.geometry(design) };
  }
  const geometry = await readCsv(text);
  return { design: geometry.design, geometry };
}

async function preview() {
  const errBox = $('design-errors');
  const text = $('design-text').value;
  if (!text.trim()) return;
  const token = ++previewToken;
  try {
    const { design, geometry } = await readDesign(text);
    if (token !== previewToken) return;
    showErrors(errBox, null);
    if (designBroken || (current.source != null && current.source !== text)) clearResult();
    designBroken = false;
    showPreview(design, geometry, text);
  } catch (e) {
    if (token !== previewToken) return;
    // A service with API keys keeps even the preview for key holders.
    if (e.status === 401) askForToken(errBox, 'the preview follows');
    else designFailed(e);
  }
}

// The service wants a token or an API key (docs/security.md): ask for it in
// the token box; `then` says what happens once it is entered.
function askForToken(errBox, then) {
  $('token-box').hidden = false;
  $('token').focus();
  showErrors(errBox, new Error(hasToken()
    ? `The service refused the API token or key: check it above and ${then}.`
    : `The service asks for an API token or key: enter it above and ${then}.`));
}

function showPreview(design, geometry, source, fromCsv) {
  showGeometry(design, geometry, source, fromCsv);
  current.fromCsvFile = fromCsv === true;
  updateCheckUses();
  topView.draw(current.axis, null, null);
  sideView.draw(current.axis, null, null);
  view3d.build(current.axis, null, null);
}

// The design's top-level fields it leaves to the service's defaults.
function defaultsUsed(design) {
  if (!defaults || !design || typeof design !== 'object') return [];
  const d = defaults.design;
  const out = [];
  if (design.tube_radius_m == null) out.push(`tube radius ${d.tube_radius_m} m`);
  if (design.open_angle_deg == null) out.push(`open angle ${d.open_angle_deg}°${d.open_angle_deg >= 180 ? ' (closed tube)' : ''}`);
  if (design.friction == null) out.push(`friction ${d.friction}`);
  return out;
}

// Remembers the design, its sampled axis and the text it was read from, and
// says what the preview found. `fromCsv`: the service read it from CSV.
function showGeometry(design, geometry, source, fromCsv = source != null && !isJsonText(source)) {
  current = { design, axis: axisColumns(geometry), source };
  const a = current.axis;
  const info = $('geometry-info');
  info.innerHTML = '';
  const p = document.createElement('p');
  const points = Array.isArray(design.points) ? `${design.points.length} points, ` : '';
  p.textContent = `${geometry.name ? geometry.name + ': ' : ''}${fromCsv ? 'a CAD centreline read by the service, ' : ''}${points}axis ${a.length.toFixed(1)} m long${a.drop != null ? `, ${a.drop.toFixed(1)} m drop` : ''}.`;
  info.appendChild(p);
  const used = defaultsUsed(design);
  if (used.length) {
    const q = document.createElement('p');
    q.className = 'defaults-used';
    q.textContent = `The service's defaults apply: ${used.join(', ')}.`;
    info.appendChild(q);
  }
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
  const o = { ...modelOption() };
  if ($('rider').value) o.rider = $('rider').value;
  const speed = num('start-speed'), friction = num('friction'), filter = num('g-filter');
  if (speed !== undefined) o.start_speed_mps = speed;
  if (friction !== undefined) o.friction = friction;
  if (filter !== undefined) o.g_filter_hz = filter;
  return { ...o, ...ruleSetOption() };
}

// The ride model, when another than the service's default.
function modelOption() {
  const m = $('model').value;
  return m && defaults && m !== defaults.options.model ? { model: m } : {};
}

// The rule set to judge by, when another than the default (a ride and a
// check take it alike).
function ruleSetOption() {
  const id = $('rule-set').value;
  return id && defaults && id !== defaults.default_rule_set ? { rule_set: id } : {};
}

// The ride choices a check takes, where they differ from the defaults:
// the chosen rider as its one rider, a friction as its one friction, a
// push-off speed as its one speed, and the G filter.
function checkChoices() {
  const o = {};
  if (!defaults) return o;
  const num = (id) => {
    const v = $(id).value.trim();
    return v === '' ? undefined : Number(v);
  };
  const rider = $('rider').value;
  if (rider && rider !== defaults.options.rider) o.riders = [rider];
  const friction = num('friction');
  if (friction !== undefined) o.friction = [friction];
  const speed = num('start-speed');
  if (speed !== undefined && speed !== defaults.options.start_speed_mps) o.start_speed_mps = [speed];
  const filter = num('g-filter');
  if (filter !== undefined && filter !== defaults.options.g_filter_hz) o.g_filter_hz = filter;
  return o;
}

// The check's options: the rule set, the model, the ride choices made
// above, and the hints when asked for.
function checkOptions() {
  const o = { ...ruleSetOption(), ...modelOption(), ...checkChoices() };
  if ($('check-hints').checked) o.hints = true;
  return Object.keys(o).length ? o : undefined;
}

// Says beside the check's button which population it rides: the default
// grid, or the choices made above in place of its parts.
function updateCheckUses() {
  const box = $('check-uses');
  if (!defaults) { box.textContent = ''; return; }
  const c = defaults.check;
  const o = checkChoices();
  const model = $('model').value || defaults.options.model;
  const vehicle = current.design && current.design.vehicle;
  const vehicleRiders = vehicle && c.vehicle_riders ? c.vehicle_riders[vehicle] : null;
  const riders = o.riders || vehicleRiders || c.riders;
  const friction = o.friction || (model === 'seed' ? c.seed_friction : c.friction);
  const speeds = o.start_speed_mps || c.start_speed_mps;
  const cases = riders.length * friction.length * speeds.length;
  const parts = [
    `${riders.join(', ')}${o.riders ? ' (the rider chosen)' : vehicleRiders ? ` (the design's vehicle, ${vehicle}; those that fit)` : ''}`,
    `friction ${friction.join(' / ')}${o.friction ? ' (the friction given)' : ''}`,
    `push-off ${speeds.join(' / ')} m/s${o.start_speed_mps ? ' (the speed chosen)' : ''}`,
  ];
  const filter = o.g_filter_hz !== undefined ? `; G filter ${o.g_filter_hz} Hz` : '';
  box.textContent = `The check rides ${vehicleRiders && !o.riders ? 'at most ' : ''}${cases} case${cases === 1 ? '' : 's'}: ${parts.join(' × ')}${filter}.`;
  $('run-check').title = box.textContent;
}

// The check's hints, where it was asked for them: one line per failing
// zone, numbered as the zones are, with what the search cost.
function showHints(h) {
  const box = $('hints');
  const list = $('hints-list');
  list.innerHTML = '';
  box.hidden = !h;
  if (!h) return;
  $('hints-note').textContent = `Each failing zone's governing parameter, searched by riding its governing case, then the whole check run again with the value found: ${h.rides} rides of at most ${h.max_rides}${h.capped ? ', cut short by the cap' : ''}. Each line is one change on its own.`;
  if (!h.items.length) {
    const li = document.createElement('li');
    li.textContent = 'No zone fails: nothing to search.';
    list.append(li);
  }
  for (const item of h.items) {
    const li = document.createElement('li');
    li.dataset.finding = item.finding;
    if (item.field) li.dataset.field = item.field;
    li.textContent = item.text;
    list.append(li);
  }
}

async function run(kind) {
  const errBox = $('run-errors');
  showErrors(errBox, null);
  const text = $('design-text').value;
  if (!text.trim()) {
    showErrors(errBox, new Error('Pick an example or paste a design first.'));
    return;
  }
  if (designBroken) {
    showErrors(errBox, new Error('The design on screen could not be read (see the errors above): fix it, or pick a file or an example, before running.'));
    return;
  }
  setBusy(true);
  startRun(kind === 'check' ? 'Submitting the acceptance check…' : 'Submitting the simulation…');
  try {
    // The design shown, as read for the preview (for CSV, the service's
    // reading); text not previewed yet is read now.
    const design = current.source === text && current.design
      ? current.design
      : isJsonText(text) ? parseJson(text) : (await readCsv(text)).design;
    // An identical earlier job comes back as it was: its link is the one
    // open already, so it is opened again rather than waiting for a change.
    const open = (hash) => { if (location.hash === hash) route(); else location.hash = hash; };
    if (kind === 'check') {
      const job = await api.submitCheck(design, checkOptions());
      open(`#/checks/${job.id}`);
    } else {
      const job = await api.submit(design, options());
      open(`#/simulations/${job.id}`);
    }
  } catch (e) {
    if (e.status === 401) {
      clearResult();
      askForToken(errBox, 'run again');
    } else {
      runFailed(e);
    }
    setBusy(false);
  }
}

function setBusy(busy) {
  $('run').disabled = busy;
  $('run-check').disabled = busy;
}

// Polls a job until it ends; `get` reads it. Returns the finished job, or
// null when another job was opened meanwhile.
async function waitFor(get, id, token) {
  let job = await get(id);
  while (job.status === 'queued' || job.status === 'running') {
    setProgress(job.progress || 0, `${job.status} ${Math.round((job.progress || 0) * 100)} %`);
    await new Promise((r) => setTimeout(r, 250));
    if (token !== pollToken) return null;
    job = await get(id);
  }
  setProgress(null);
  if (job.status !== 'done') {
    // The job's problem as the service gave it, with each field it names.
    const e = job.error || {};
    throw new ApiError(e.status || 422, {
      ...e,
      title: `The ${job.kind || 'job'} ${id} ${job.status === 'cancelled' ? 'was cancelled' : 'failed'}${e.title ? ': ' + e.title : ''}`,
      detail: e.detail || '',
    });
  }
  return job;
}

// JSON with every object's keys sorted: one text for one design, whatever
// order its keys were written in.
function canonical(v) {
  if (Array.isArray(v)) return `[${v.map(canonical).join(',')}]`;
  if (v && typeof v === 'object') {
    return `{${Object.keys(v).sort().map((k) => `${JSON.stringify(k)}:${canonical(v[k])}`).join(',')}}`;
  }
  return JSON.stringify(v);
}

// The job's design on screen: the text stays as the user wrote it where it
// is this design (keys in any order), and is replaced only by another.
async function loadDesign(design) {
  // A result's own design is on screen now, whatever failed before.
  designBroken = false;
  if (!current.design || canonical(current.design) !== canonical(design)) {
    const text = designText(design);
    $('design-text').value = text;
    $('example').value = '';
    // The errors shown were about the text just replaced.
    showErrors($('design-errors'), null);
    showGeometry(design, await api.geometry(design), text);
  }
}

// The top, side and 3D views of the axis coloured by `gAxis` (with the
// rider's path `ride`, if any) on the scale of the result's rule set, with
// the zones' failures that are not G marked and their flights shown, and the
// legend; returns the limits drawn.
function drawAxisViews(gAxis, ride, ruleSet, zones) {
  const limits = limitsFor(ruleSet, defaults);
  const colour = colourOf(limits);
  const marks = { markers: failureMarkers(zones), air: airborneStretches(zones) };
  topView.draw(current.axis, gAxis, ride, colour, marks);
  sideView.draw(current.axis, gAxis, ride, colour, marks);
  view3d.build(current.axis, gAxis, ride, colour, marks);
  showLegend(limits);
  return limits;
}

// On a narrow screen the result sits below the inputs: bring the verdict
// into sight when a result arrives.
function revealVerdict() {
  const v = $('verdict');
  const r = v.getBoundingClientRect();
  if (r.top < 0 || r.bottom > window.innerHeight) v.scrollIntoView({ block: 'start' });
}

// The legend: the colour scale of the limits shown, and what they are.
function showLegend(limits) {
  $('legend').innerHTML = legendHtml(limits);
}

function setProgress(fraction, text) {
  $('progress-box').hidden = fraction == null;
  $('progress').value = fraction ?? 0;
  $('progress-text').textContent = text || '';
}

// A run begins: the result on screen was another run's, so it goes, and the
// result panel says what is coming (the progress bar shows under it).
function startRun(what) {
  clearResult();
  const v = $('verdict');
  v.dataset.state = 'running';
  const p = document.createElement('p');
  p.className = 'muted';
  p.textContent = what;
  v.appendChild(p);
}

// The result panel after a run that produced none: no verdict, and the
// reason below the inputs and here.
function runFailed(e) {
  setProgress(null);
  showErrors($('run-errors'), e);
  const v = $('verdict');
  v.removeAttribute('data-verdict');
  v.dataset.state = 'failed';
  showErrors(v, e);
}

async function openSimulation(id) {
  const token = ++pollToken;
  setBusy(true);
  showErrors($('run-errors'), null);
  startRun(`Simulation ${id}: waiting for the ride…`);
  try {
    const job = await waitFor(api.job, id, token);
    if (!job) return;
    const [series, design] = await Promise.all([api.series(id), job.design ? job.design : api.design(id)]);
    if (token !== pollToken) return;
    await loadDesign(design);
    showResult(id, job.result, series);
  } catch (e) {
    if (token === pollToken) runFailed(e);
  } finally {
    if (token === pollToken) setBusy(false);
  }
}

async function openCheck(id) {
  const token = ++pollToken;
  setBusy(true);
  showErrors($('run-errors'), null);
  startRun(`Acceptance check ${id}: waiting for the rides…`);
  try {
    const job = await waitFor(api.check, id, token);
    if (!job) return;
    const design = job.design ? job.design : await api.checkDesign(id);
    if (token !== pollToken) return;
    await loadDesign(design);
    showCheck(id, job.result);
  } catch (e) {
    if (token === pollToken) runFailed(e);
  } finally {
    if (token === pollToken) setBusy(false);
  }
}

// `outcome` is a check's `verdict.outcome` (pass, fail, or within /
// outside an informative set's envelopes, neither an acceptance) or a
// ride's pass or fail; `big` the line in large type.
function showVerdict(outcome, big_text, head, lines) {
  const v = $('verdict');
  v.removeAttribute('data-state');
  const pass = outcome === 'pass' || outcome === 'within';
  v.dataset.verdict = outcome === 'pass' || outcome === 'fail' ? outcome : 'informative';
  v.innerHTML = '';
  const big = document.createElement('p');
  big.className = 'big';
  big.textContent = big_text;
  v.appendChild(big);
  if (head) {
    const p = document.createElement('p');
    p.textContent = head;
    v.appendChild(p);
  }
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
}

function showTiles(tiles) {
  $('summary').innerHTML = '';
  for (const [k, val] of tiles) {
    const d = document.createElement('div');
    const b = document.createElement('b');
    b.textContent = val;
    d.append(k, b);
    $('summary').appendChild(d);
  }
}

function showLink(path) {
  const link = `${location.origin}${location.pathname}#${path}`;
  $('share').textContent = '';
  const a = document.createElement('a');
  a.href = link;
  a.textContent = link;
  $('share').append('Link to this result: ', a);
}

// How a case's ride ended when it did not leave the chute, in words.
function endedHow(c) {
  const how = {
    stalled: 'stops in the chute',
    time_limit: 'hits the time limit before the end',
    ejected: 'is thrown out of the chute',
    diverged: 'goes through the wall',
  };
  return (c && how[c.outcome]) || 'does not reach the end';
}

// The acceptance check: one verdict over the population, the axis coloured
// by the worst case's G, the envelope charts, zones with their governing case.
function showCheck(id, r) {
  const v = r.verdict;
  // The headline's first word in large type, the rest under it: which rules
  // failed and what kind of limit each is.
  const cut = v.headline.indexOf(': ');
  const word = cut < 0 ? v.headline : v.headline.slice(0, cut);
  const rest = cut < 0 ? '' : v.headline.slice(cut + 2);
  const ok = v.outcome === 'pass' || v.outcome === 'within';
  showVerdict(v.outcome, word, `${rest}. ${v.cases_failed} of ${v.cases_run} cases fail (rule set ${v.rule_set}, revision ${v.rule_set_version}${v.modified ? ', limits changed by the user' : ''}).`, ok ? v.warnings || [] : v.reasons || []);
  const d = r.dispatch || {};
  showTiles([
    ['cases', `${v.cases_run} (${v.cases_failed} fail)`],
    ['dispatch interval', d.interval_s == null ? (d.blocked_by_case != null ? `none: case ${d.blocked_by_case + 1} ${endedHow((r.cases || [])[d.blocked_by_case])}` : '—') : `${d.interval_s.toFixed(2)} s (gap ${d.gap_m} m)`],
    ['length / drop', `${r.design.slide_length_m.toFixed(1)} m / ${r.design.drop_m.toFixed(1)} m`],
    ['audit findings', String((r.audit || []).length)],
  ]);
  const env = r.envelope;
  const mid = env.from_m.map((a, i) => (a + env.to_m[i]) / 2);
  const gAxis = current.axis.s.map((s) => {
    let k = mid.findIndex((m, i) => s >= env.from_m[i] && s <= env.to_m[i]);
    if (k < 0) k = s < mid[0] ? 0 : mid.length - 1;
    const g = env.g_filtered.value[k];
    return g == null ? NaN : g;
  });
  const limits = drawAxisViews(gAxis, null, r.rule_set, r.danger_zones);
  drawEnvelopeCharts($('charts'), env, bus, limits);
  drawCheckBudget($('charts'), r.budget, bus);
  const zones = r.danger_zones.map((z) => ({
    ...z,
    reason: `${z.reason || ''} [governing case ${z.case + 1}: ${z.rider}, friction ${z.friction}, push-off ${z.start_speed_mps} m/s; ${z.cases.length} of ${v.cases_run} cases]`,
  }));
  drawZones(document.querySelector('#zones tbody'), zones, bus);
  showHints(r.hints);
  $('check-links').innerHTML = '';
  const a = document.createElement('a');
  a.href = `/api/v1/checks/${encodeURIComponent(id)}/report`;
  a.textContent = 'Printable report';
  a.target = '_blank';
  $('check-links').append(a);
  showLink(`/checks/${id}`);
  revealVerdict();
}

function showResult(id, result, series) {
  const pass = result.verdict.pass;
  showVerdict(pass ? 'pass' : 'fail', `${pass ? 'PASS' : 'FAIL'} (${result.verdict.standard})`, null, pass ? result.verdict.warnings || [] : result.verdict.reasons || []);
  $('check-links').innerHTML = '';
  const s = result.summary;
  showTiles([
    ['outcome', s.outcome],
    ['ride time', `${s.ride_time_s.toFixed(2)} s`],
    ['exit speed', s.exit_speed_mps == null ? '—' : `${s.exit_speed_mps.toFixed(2)} m/s`],
    ['max speed', `${s.max_speed_mps.toFixed(2)} m/s`],
    ['max G (filtered)', `${s.max_g.toFixed(2)} g at ${s.max_g_at_m.toFixed(1)} m`],
    ['max G (raw)', `${s.max_g_raw.toFixed(2)} g`],
    ['length / drop', `${s.slide_length_m.toFixed(1)} m / ${s.drop_m.toFixed(1)} m`],
    ['rider', s.rider],
    ['model', s.model],
    ...(s.energy ? [['energy lost to', `friction ${(s.energy.loss_friction_j / 1000).toFixed(1)} kJ, air ${(s.energy.loss_air_j / 1000).toFixed(2)} kJ, water ${(s.energy.loss_water_j / 1000).toFixed(2)} kJ`]] : []),
  ]);
  // Thin the series for drawing, keeping G peaks.
  const idx = thinIndices(series.t_s.length, DRAW_POINTS, series.g_filtered);
  const pick = (col) => idx.map((i) => col[i]);
  const thin = {};
  for (const k of Object.keys(series)) if (Array.isArray(series[k])) thin[k] = pick(series[k]);
  const order = thin.s_m.map((_, i) => i).sort((a, b) => thin.s_m[a] - thin.s_m[b]);
  const ride = { s: thin.s_m, x: thin.x_m, y: thin.y_m, z: thin.z_m, sOrder: order, sSorted: order.map((i) => thin.s_m[i]) };
  const gAxis = gAlongAxis(current.axis.s, series.s_m, series.g_filtered);
  const limits = drawAxisViews(gAxis, ride, result.rule_set, result.danger_zones);
  drawCharts($('charts'), thin, bus, limits);
  drawZones(document.querySelector('#zones tbody'), result.danger_zones, bus);
  showLink(`/simulations/${id}`);
  revealVerdict();
}

function route() {
  const m = location.hash.match(/^#\/(simulations|checks)\/([^/]+)$/);
  if (!m) return;
  const id = decodeURIComponent(m[2]);
  if (m[1] === 'checks') openCheck(id); else openSimulation(id);
}

// The ride and check controls from the service's defaults: rider presets,
// push-off speed, G filter, rule sets, the check's grid.
function applyDefaults(d) {
  const rider = $('rider');
  rider.innerHTML = '';
  for (const r of d.riders) {
    const o = document.createElement('option');
    o.value = r.name;
    o.textContent = `${r.name} (${r.mass_kg} kg)`;
    rider.appendChild(o);
  }
  rider.value = d.options.rider;
  const model = $('model');
  model.innerHTML = '';
  for (const m of d.options.models) {
    const o = document.createElement('option');
    o.value = m;
    o.textContent = m === 'full' ? 'full (air, water, a rider who holds on)' : 'seed (the seed paper\'s passive rider)';
    model.appendChild(o);
  }
  model.value = d.options.model;
  $('start-speed').value = d.options.start_speed_mps;
  $('g-filter').value = d.options.g_filter_hz;
  $('friction').title = `Empty: the design's friction (where the design gives none: ${d.design.friction_by_model.full} in the full model, ${d.design.friction_by_model.seed} in the seed's)`;
  const rs = $('rule-set');
  rs.innerHTML = '';
  for (const r of d.rule_sets) {
    const o = document.createElement('option');
    o.value = r.id;
    o.textContent = `${setName(r)}${r.id === d.default_rule_set ? ' (default)' : ''}`;
    o.title = r.title;
    rs.appendChild(o);
  }
  rs.value = d.default_rule_set;
  updateCheckUses();
}

async function init() {
  // Every listener first: a design pasted, or Run pressed, while the
  // defaults and the examples are still on their way is handled as later.
  const sel = $('example');
  sel.addEventListener('change', async () => {
    if (!sel.value) return;
    try {
      const design = await api.example(sel.value);
      $('design-text').value = designText(design);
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
  // A CAD centreline file: read by the service, and shown as the design
  // JSON it read (to edit the tube radius, friction or sections there).
  $('csv-file').addEventListener('change', async (e) => {
    const f = e.target.files[0];
    if (!f) return;
    lastCsv = { text: await readFile(f), name: f.name.replace(/\.[^.]*$/, '') };
    await openCsv(lastCsv.text, lastCsv.name);
  });
  // Another frame for the CSV: the file uploaded is read again in it, or
  // CSV text pasted in the design box previewed again.
  for (const id of ['csv-units', 'csv-up']) {
    $(id).addEventListener('change', () => {
      const text = $('design-text').value;
      if (text.trim() && !isJsonText(text)) preview();
      else if (lastCsv && (designBroken || current.fromCsvFile)) openCsv(lastCsv.text, lastCsv.name);
    });
  }
  for (const id of ['rider', 'start-speed', 'friction', 'g-filter', 'model']) {
    $(id).addEventListener('input', updateCheckUses);
    $(id).addEventListener('change', updateCheckUses);
  }
  if (hasToken()) $('token-box').hidden = false;
  $('token').addEventListener('change', () => {
    setToken($('token').value);
    preview();
  });
  $('run').addEventListener('click', () => run('simulation'));
  $('run-check').addEventListener('click', () => run('check'));
  // Both asked at once; each is shown as it comes.
  const examples = api.examples().then((list) => ({ list }), (error) => ({ error }));
  try {
    defaults = await api.defaults();
    setZoneKinds(defaults.zone_kinds);
    setColourScale(defaults.colour_scale);
    applyDefaults(defaults);
  } catch (e) {
    // Without them the service's own defaults still apply to every request;
    // only what the page would show of them is missing.
    $('rider').innerHTML = '<option value="">(the service\'s default rider)</option>';
    showErrors($('run-errors'), e);
  }
  showLegend(limitsFor(null, defaults));
  try {
    const { list, error } = await examples;
    if (error) throw error;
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
  initMeasured({ design: () => (designBroken ? null : current.design), options, showErrors });
  initRevisions({
    design: () => (designBroken ? null : current.design),
    showErrors,
    examples: examples.then(({ list }) => (Array.isArray(list) ? list : (list && list.examples) || [])),
  });
  window.addEventListener('hashchange', route);
  route();
}

init();
