// Another revision: the design on screen (the new one) compared with an old
// one, an example or pasted JSON, by POST /api/v1/diffs with both checked.
// Shown: what changed (the stretches from-to in both chute lengths, those
// that moved), both axes overlaid in a top view and a side elevation with
// the changed stretches marked, both designs' worst G along the chute on
// one chart, and every rule's worst value and margin in both, and the zones
// that appeared, disappeared or moved.
import { api, ApiError, axisColumns } from './api.js';

const $ = (id) => document.getElementById(id);
const SVG = 'http://www.w3.org/2000/svg';
let token = 0;

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

// Takes the comparison off the screen: the design it was of changed.
export function clearDiff() {
  token++;
  const box = $('diff-result');
  if (!box) return;
  box.hidden = true;
  box.removeAttribute('data-state');
  for (const id of ['diff-summary', 'diff-info']) $(id).textContent = '';
  for (const id of ['diff-top', 'diff-side', 'diff-g']) $(id).innerHTML = '';
  for (const id of ['diff-changes', 'diff-rules', 'diff-zones']) {
    const b = document.querySelector(`#${id} tbody`);
    if (b) b.innerHTML = '';
  }
}

const f1 = (x) => (x == null ? '-' : Number(x).toFixed(1));
// Three decimals, and no "-0.000" for a value that rounds to nothing.
const f3 = (x) => (x == null ? '-' : (Math.abs(x) < 5e-4 ? 0 : Number(x)).toFixed(3));
const signed3 = (x) => (x == null ? '-' : (x >= 5e-4 ? '+' : '') + f3(x));

function row(tbody, cells) {
  const tr = document.createElement('tr');
  for (const c of cells) {
    const td = document.createElement('td');
    td.textContent = c;
    tr.appendChild(td);
  }
  tbody.appendChild(tr);
  return tr;
}

// Both axes in one view: `pick` gives a sample's drawn (x, y) from the
// columns. The old one dashed grey, the new one blue, each design's changed
// stretches over it in red.
function drawPair(svg, oldAxis, newAxis, changed, pick, flipY) {
  svg.innerHTML = '';
  const pts = (a) => a.s.map((_, i) => pick(a, i));
  const po = pts(oldAxis);
  const pn = pts(newAxis);
  const all = po.concat(pn);
  let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [x, y] of all) {
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  }
  const pad = Math.max(x1 - x0, y1 - y0, 1) * 0.05;
  const [w, h] = [x1 - x0 + 2 * pad, y1 - y0 + 2 * pad];
  svg.setAttribute('viewBox', `0 0 ${w.toFixed(2)} ${h.toFixed(2)}`);
  svg.setAttribute('preserveAspectRatio', 'xMidYMid meet');
  const tx = ([x, y]) => `${(x - x0 + pad).toFixed(2)},${(flipY ? y1 - y + pad : y - y0 + pad).toFixed(2)}`;
  const stroke = Math.max(w, h) / 250;
  const line = (p, cls, extra) =>
    el('polyline', { points: p.map(tx).join(' '), fill: 'none', class: cls, 'stroke-width': stroke.toFixed(3), 'vector-effect': 'none', ...extra }, svg);
  line(po, 'diff-old', { 'stroke-dasharray': `${(stroke * 3).toFixed(3)} ${(stroke * 2).toFixed(3)}` });
  line(pn, 'diff-new', {});
  const stretch = (a, p, from, to) => p.filter((_, i) => a.s[i] >= from - 1e-6 && a.s[i] <= to + 1e-6);
  for (const c of changed) {
    if (c.new_to_m > c.new_from_m) line(stretch(newAxis, pn, c.new_from_m, c.new_to_m), 'diff-changed', { 'stroke-width': (stroke * 2.5).toFixed(3) });
    if (c.old_to_m > c.old_from_m) line(stretch(oldAxis, po, c.old_from_m, c.old_to_m), 'diff-changed diff-changed-old', { 'stroke-width': (stroke * 2).toFixed(3), 'stroke-dasharray': `${(stroke * 3).toFixed(3)} ${(stroke * 2).toFixed(3)}` });
  }
}

// Both designs' worst filtered G per bin, each along its own chute.
function drawG(svg, env) {
  svg.innerHTML = '';
  const [w, h, l, r, t, b] = [640, 220, 46, 12, 12, 30];
  svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
  const xs = env.old_from_m.concat(env.new_from_m);
  const ys = env.old_g_filtered.concat(env.new_g_filtered).filter((v) => v != null);
  const xMax = Math.max(1, ...xs);
  const yMax = Math.max(4.4, ...ys) * 1.08;
  const px = (x) => l + ((w - l - r) * x) / xMax;
  const py = (y) => h - b - ((h - t - b) * y) / yMax;
  el('rect', { x: l, y: t, width: w - l - r, height: h - t - b, fill: 'none', stroke: '#999' }, svg);
  for (let g = 0; g <= yMax; g += 2) {
    const tx = el('text', { x: l - 4, y: py(g) + 3, 'text-anchor': 'end', 'font-size': 10 }, svg);
    tx.textContent = g.toFixed(0);
  }
  for (const [g, label] of [[2.6, '2.6 g'], [4, '4 g']]) {
    el('line', { x1: l, x2: w - r, y1: py(g), y2: py(g), class: 'diff-limit' }, svg);
    const tx = el('text', { x: w - r - 3, y: py(g) - 3, 'text-anchor': 'end', 'font-size': 10 }, svg);
    tx.textContent = label;
  }
  const step = xMax > 500 ? 100 : xMax > 100 ? 50 : 20;
  for (let x = 0; x <= xMax + 1e-9; x += step) {
    const tx = el('text', { x: px(x), y: h - b + 13, 'text-anchor': 'middle', 'font-size': 10 }, svg);
    tx.textContent = x.toFixed(0);
  }
  const cap = el('text', { x: l + (w - l - r) / 2, y: h - 3, 'text-anchor': 'middle', 'font-size': 10 }, svg);
  cap.textContent = 'chute length (m)';
  const poly = (fx, fy, cls) => {
    const p = fx.map((x, i) => (fy[i] == null ? null : `${px(x).toFixed(1)},${py(fy[i]).toFixed(1)}`)).filter(Boolean);
    el('polyline', { points: p.join(' '), fill: 'none', class: cls }, svg);
  };
  poly(env.old_from_m, env.old_g_filtered, 'diff-old');
  poly(env.new_from_m, env.new_g_filtered, 'diff-new');
}

async function waitDone(id, my) {
  for (;;) {
    const job = await api.diff(id);
    if (my !== token) return null;
    if (job.status === 'done') return job;
    if (job.status === 'failed' || job.status === 'cancelled') {
      const why = job.error ? job.error.detail || job.error.title : job.status;
      throw new Error(`The comparison ${job.status}: ${why}`);
    }
    $('diff-info').textContent = `Comparing: ${Math.round((job.progress || 0) * 100)} %`;
    await new Promise((r) => setTimeout(r, 250));
  }
}

function show(result, oldGeo, newGeo) {
  const g = result.geometry;
  $('diff-summary').textContent = g.same_shape
    ? `${result.old.name} and ${result.new.name}: the same axis and cross-sections.`
    : `${result.old.name} (${f1(g.old_length_m)} m) to ${result.new.name} (${f1(g.new_length_m)} m): ${g.changed.length} stretch${g.changed.length === 1 ? '' : 'es'} changed, ${g.moved.length} moved; ${f1(g.unchanged_m)} m of the new chute keeps the old shape.`;
  const oldAxis = axisColumns(oldGeo);
  const newAxis = axisColumns(newGeo);
  drawPair($('diff-top'), oldAxis, newAxis, g.changed, (a, i) => [a.x[i], a.y[i]], true);
  drawPair($('diff-side'), oldAxis, newAxis, g.changed, (a, i) => [a.s[i], a.z[i]], true);
  const changes = document.querySelector('#diff-changes tbody');
  for (const c of g.changed) row(changes, ['changed', `${f1(c.old_from_m)}-${f1(c.old_to_m)}`, `${f1(c.new_from_m)}-${f1(c.new_to_m)}`, c.description]);
  for (const m of g.moved) row(changes, ['moved', `${f1(m.old_from_m)}-${f1(m.old_to_m)}`, `${f1(m.new_from_m)}-${f1(m.new_to_m)}`, `same shape, ${m.shift_m >= 0 ? '+' : ''}${m.shift_m.toFixed(2)} m along the chute, up to ${m.max_offset_m.toFixed(2)} m in space`]);
  if (!g.changed.length && !g.moved.length) row(changes, ['-', '-', '-', 'nothing changed']);
  const c = result.check;
  if (c) {
    $('diff-info').textContent = `Verdict: ${c.old_verdict.headline} → ${c.new_verdict.headline}`;
    const rules = document.querySelector('#diff-rules tbody');
    for (const x of c.rules) {
      const tr = row(rules, [x.rule, f3(x.old.worst), f3(x.new.worst), f3(x.old.margin), f3(x.new.margin), signed3(x.margin_change), `${x.old.status} → ${x.new.status}`]);
      tr.dataset.rule = x.rule;
    }
    const zones = document.querySelector('#diff-zones tbody');
    const at = (a, b) => (a == null ? '-' : `${f1(a)}-${f1(b)}`);
    for (const z of c.zones) {
      const tr = row(zones, [z.kind, z.change, at(z.old_from_m, z.old_to_m), at(z.new_from_m, z.new_to_m)]);
      tr.dataset.change = z.change;
    }
    if (!c.zones.length) row(zones, ['-', 'neither design has a danger zone', '-', '-']);
  }
  if (result.g_envelope) drawG($('diff-g'), result.g_envelope);
  $('diff-result').hidden = false;
  $('diff-result').dataset.state = 'done';
}

// `design()` is the design on screen (null when it cannot be read),
// `options()` the ride options (the check takes its own population),
// `showErrors(box, err)` the page's error display.
export function initRevisions({ design, showErrors, examples }) {
  const sel = $('old-example');
  examples.then((items) => {
    sel.innerHTML = '<option value="">— or choose an example —</option>';
    for (const ex of items || []) {
      const o = document.createElement('option');
      o.value = ex.name;
      o.textContent = ex.title || ex.name;
      sel.appendChild(o);
    }
  });
  sel.addEventListener('change', async () => {
    if (!sel.value) return;
    try {
      $('old-text').value = JSON.stringify(await api.example(sel.value), null, 2);
    } catch (e) {
      showErrors($('diff-errors'), e);
    }
  });
  $('run-diff').addEventListener('click', async () => {
    clearDiff();
    const my = token;
    const errBox = $('diff-errors');
    showErrors(errBox, null);
    const now = design();
    if (!now) {
      showErrors(errBox, new Error('The design on screen cannot be read: fix it first.'));
      return;
    }
    let old;
    try {
      old = JSON.parse($('old-text').value);
    } catch (e) {
      showErrors(errBox, new Error(`The old revision is not valid JSON: ${e.message}`));
      return;
    }
    $('diff-result').hidden = false;
    $('diff-result').dataset.state = 'running';
    $('diff-info').textContent = 'Comparing…';
    try {
      const job = await api.submitDiff({ design: now, old_design: old, check: true });
      const done = job.status === 'done' ? job : await waitDone(job.id, my);
      if (!done || my !== token) return;
      const [oldGeo, newGeo] = await Promise.all([api.geometry(old), api.geometry(now)]);
      if (my !== token) return;
      show(done.result, oldGeo, newGeo);
    } catch (e) {
      if (my !== token) return;
      $('diff-result').hidden = true;
      showErrors(errBox, e instanceof ApiError ? e : new Error(String(e.message || e)));
    }
  });
}
