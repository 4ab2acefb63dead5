// Measured runs (docs/measured.md): a logger file compared with the design on
// screen through POST /api/v1/comparisons; the verdict on the measurement
// (pass, fail, or inconclusive when the recording cannot be of the design),
// measured G drawn on the simulated along the chute with the misfit below,
// the misfit table, and with calibration the fitted friction and how the
// population check changed.

import { api, ApiError } from './api.js';

const NS = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
const f = (x, d = 3) => (x === null || x === undefined || Number.isNaN(x) ? '—' : Number(x).toFixed(d));

// The chosen logger files, one a run, each with who rode it: `rider` a
// preset's name or '' (the ride's rider), `mass` a mass in kg or ''.
let files = [];
const RIDERS = ['adult', 'child', 'heavy', 'tube', 'double-tube', 'raft'];

function el(name, attrs, parent) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

// Each overlay drawn, with what it was drawn from, to draw it again when its
// width changes (a phone turned, a window resized).
const drawn = new Map();
// Drawn again in the next frame, not inside the observer's callback: a
// redraw changes the chart's height, which the observer would have to
// report again in the same frame.
const onResize = typeof ResizeObserver === 'function'
  ? new ResizeObserver((entries) => requestAnimationFrame(() => {
    for (const e of entries) {
      const d = drawn.get(e.target);
      if (d && Math.round(e.target.clientWidth) !== d.width) drawOverlay(e.target, d.overlay, d.rms, d.key);
    }
  }))
  : null;
// Bumped whenever the shown result is cleared: a comparison that finishes
// after that (the design changed, another started) is not shown.
let shown = 0;

// Measured on simulated |G| (upper panel) and their difference with the RMS
// band (lower panel), against chute length. The SVG is drawn at the width it
// is shown at, one unit to a CSS pixel, so its text is the stylesheet's 11 px
// on a phone as on a desktop; the key is HTML (`key`), which wraps.
export function drawOverlay(svg, overlay, rms, key) {
  svg.innerHTML = '';
  const s = overlay.s_m || [];
  const W = Math.round(svg.clientWidth) || 720, H = 300, L = 44, R = 12, T = 12, top = 190, gap = 24, B = 26;
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  svg.dataset.points = String(s.length);
  drawn.set(svg, { overlay, rms, key, width: W });
  if (onResize) onResize.observe(svg);
  if (key) {
    key.innerHTML = `<span class="key measured">measured</span> <span class="key simulated">simulated</span> <span class="key misfit">misfit: this run's |G|, measured minus simulated (RMS ${f(rms)} g)</span>`;
  }
  if (s.length < 2) return;
  const sMax = Math.max(...s, 1e-6);
  const gMax = Math.ceil(Math.max(1, ...overlay.measured_g, ...overlay.simulated_g));
  const diff = overlay.measured_g.map((m, i) => m - overlay.simulated_g[i]);
  const dMax = Math.max(0.05, ...diff.map(Math.abs), rms || 0) * 1.1;
  const x = (v) => L + (W - L - R) * v / sMax;
  const y = (g) => T + (top - T) * (1 - g / gMax);
  const y2 = (d) => top + gap + (H - B - top - gap) * (0.5 - d / (2 * dMax));
  for (let k = 0; k <= gMax; k++) {
    el('line', { x1: L, x2: W - R, y1: y(k), y2: y(k), stroke: '#e3e3e3' }, svg);
    el('text', { x: 4, y: y(k) + 4 }, svg).textContent = `${k} g`;
  }
  const pts = (v, yy) => s.map((si, i) => `${x(si).toFixed(1)},${yy(v[i]).toFixed(1)}`).join(' ');
  el('polyline', { class: 'simulated-line', fill: 'none', 'stroke-width': 1.6, points: pts(overlay.simulated_g, y) }, svg);
  el('polyline', { class: 'measured-line', fill: 'none', 'stroke-width': 1.6, points: pts(overlay.measured_g, y) }, svg);
  // The misfit: the RMS band about zero, the difference along the chute.
  if (rms) el('rect', { class: 'band', x: L, width: W - L - R, y: y2(rms), height: y2(-rms) - y2(rms) }, svg);
  el('line', { x1: L, x2: W - R, y1: y2(0), y2: y2(0), stroke: '#999' }, svg);
  el('polyline', { class: 'diff-line', fill: 'none', 'stroke-width': 1.2, points: pts(diff, y2) }, svg);
  el('text', { x: 4, y: y2(0) + 4 }, svg).textContent = 'Δ 0';
  el('text', { x: 4, y: y2(dMax * 0.8) + 4 }, svg).textContent = `+${dMax.toFixed(2)}`;
  el('text', { x: L, y: H - 8 }, svg).textContent = '0 m';
  el('text', { x: W - R, y: H - 8, 'text-anchor': 'end' }, svg).textContent = `${sMax.toFixed(0)} m along the chute`;
}

// Takes the shown comparison off the page: its verdict, overlays, tables
// and calibration, so that none of it stands beside a comparison running,
// failed, or of another design.
export function clearComparison() {
  shown++;
  const box = $('measured-result');
  box.hidden = true;
  delete box.dataset.comparison;
  delete box.dataset.verdict;
  const v = $('measured-verdict');
  delete v.dataset.verdict;
  v.innerHTML = '';
  for (const id of ['overlay', 'overlay-calibrated']) {
    const svg = $(id);
    svg.innerHTML = '';
    delete svg.dataset.points;
    drawn.delete(svg);
    if (onResize) onResize.unobserve(svg);
  }
  for (const id of ['overlay-key', 'overlay-calibrated-key']) $(id).innerHTML = '';
  $('overlay-calibrated-box').hidden = true;
  $('misfit').querySelector('tbody').innerHTML = '';
  $('calibration').innerHTML = '';
  $('runs-wrap').hidden = true;
  $('runs').querySelector('tbody').innerHTML = '';
}

const HEADLINE = {
  pass: 'MEASUREMENT PASSES',
  fail: 'MEASUREMENT FAILS',
  inconclusive: 'INCONCLUSIVE: this recording cannot be of this design',
};

// Who rode a run, in words.
const riderText = (x) => (x ? `${x.name}${/ kg$/.test(x.name) ? '' : `, ${f(x.mass_kg, 0)} kg`}` : '—');

function showComparison(id, r) {
  const box = $('measured-result');
  box.hidden = false;
  box.dataset.comparison = id;
  // `inconclusive` (the recording cannot be of the design) is neither pass
  // nor fail, though `verdict.pass` is false for it. The verdict is the
  // worst run's; the run shown first is that one.
  const status = r.verdict.status || (r.verdict.pass ? 'pass' : 'fail');
  box.dataset.verdict = status;
  $('measured-verdict').dataset.verdict = status;
  const first = r.verdict.worst_run ? r.verdict.worst_run.run : 0;
  showRuns(r, first);
  showRun(r, first);
  showCalibration(r);
}

// Several runs: a row each (rider, verdict, peak G, misfit), the worst
// marked; a row picked shows that run below.
function showRuns(r, picked) {
  const wrap = $('runs-wrap');
  wrap.hidden = r.runs.length < 2;
  const worst = r.verdict.worst_run ? r.verdict.worst_run.run : -1;
  const g = (m) => (m.find((x) => x.signal === 'g') || { rms: null }).rms;
  const cell = (label, v) => `<td data-label="${label}">${v}</td>`;
  const body = $('runs').querySelector('tbody');
  body.innerHTML = r.runs.map((run, i) => {
    const m = run.measured;
    const misfit = run.calibrated ? `${f(g(run.misfit))} g, calibrated ${f(g(run.calibrated.misfit))} g` : `${f(g(run.misfit))} g`;
    return `<tr data-run="${i}"${i === picked ? ' aria-selected="true"' : ''}><td><button type="button" class="link">${esc(run.name)}</button>${i === worst ? ' (worst)' : ''}</td>${cell('rider', esc(riderText(run.rider)))}${cell('verdict', `<b class="${m.status}">${m.status}</b>`)}${cell('peak G', `${f(m.max_g, 2)} g (${f(m.max_g_at_m, 1)} m)`)}${cell('|G| misfit', misfit)}</tr>`;
  }).join('');
  for (const b of body.querySelectorAll('button')) {
    b.addEventListener('click', () => {
      const i = Number(b.closest('tr').dataset.run);
      for (const tr of body.querySelectorAll('tr')) tr.removeAttribute('aria-selected');
      b.closest('tr').setAttribute('aria-selected', 'true');
      showRun(r, i);
    });
  }
}

// Run `k` of `r`: its verdict, alignment, overlays and misfit table, under
// the verdict on all runs.
function showRun(r, k) {
  const run = r.runs[k];
  const m = run.measured;
  const status = r.verdict.status || (r.verdict.pass ? 'pass' : 'fail');
  const a = run.alignment;
  const lines = [`<p class="big">${esc(HEADLINE[status] || status)}</p>`];
  if (r.runs.length > 1) {
    lines.push(`<p>${r.verdict.runs_failed} of ${r.verdict.runs} runs fail, ${r.verdict.runs_inconclusive} inconclusive; the verdict is the worst run's. Shown: ${esc(run.name)} (${esc(m.status)}).</p>`);
  }
  // Why the recording cannot be of the design: each figure that misses its
  // threshold at the friction that explains it best.
  const because = m.status === 'inconclusive' ? (run.design_match?.reasons || []) : [];
  if (because.length) {
    lines.push(`<ul class="reasons">${because.map((x) => `<li>${esc(x)}</li>`).join('')}</ul>`);
  }
  for (const reason of m.verdict.reasons) lines.push(`<p class="fail">${esc(reason)}</p>`);
  lines.push(`<p>${esc(r.rule_set.standard)} (${esc(r.rule_set.id)}), judged after the ${esc(m.filter.kind)} filter at ${m.filter.cutoff_hz} Hz; peak G ${f(m.max_g, 2)} g at ${f(m.max_g_at_m, 1)} m. The design's simulated ride: ${run.simulated.pass ? 'pass' : 'fail'}.</p>`);
  lines.push(`<p class="muted">${esc(run.name)}: ridden by ${esc(riderText(run.rider))}; ${esc(run.measurement.layout)} layout, ${run.measurement.rate_hz} Hz, ${run.measurement.rows} rows. Aligned by ${esc(a.method)} (start at ${f(a.offset_s)} s, |G| correlation ${f(a.correlation)})${a.unplaced ? `, not placed: ${esc(a.unplaced)}` : ''}; sensor tilt ${f(run.tilt.angle_deg, 2)}° (${esc(run.tilt.method)}).</p>`);
  // The run's warnings, less those that only repeat a reason shown above
  // (an inconclusive run's warning is its reason, prefixed).
  for (const w of (m.verdict.warnings || []).filter((w) => !because.some((x) => w.endsWith(x)))) {
    lines.push(`<p class="warning">warning: ${esc(w)}</p>`);
  }
  for (const w of run.measurement.warnings) lines.push(`<p class="muted">warning: ${esc(w)}</p>`);
  $('measured-verdict').innerHTML = lines.join('');
  const rmsOf = (c) => (c.misfit.find((x) => x.signal === 'g') || { rms: 0 }).rms;
  drawOverlay($('overlay'), run.overlay, rmsOf(run), $('overlay-key'));
  $('overlay-calibrated-box').hidden = !run.calibrated;
  if (run.calibrated) drawOverlay($('overlay-calibrated'), run.calibrated.overlay, rmsOf(run.calibrated), $('overlay-calibrated-key'));
  // Each cell names its column for the phone's one card per signal.
  const cell = (label, v) => `<td data-label="${label}">${v}</td>`;
  $('misfit').querySelector('tbody').innerHTML = run.misfit.map((x) =>
    `<tr data-signal="${x.signal}"><td>${x.signal}</td>${cell('RMS misfit', f(x.rms))}${cell('largest difference', `${f(x.max_diff)} (${f(x.max_diff_at_m, 1)} m)`)}${cell('measured peak', `${f(x.measured_peak)} (${f(x.measured_peak_at_m, 1)} m)`)}${cell('simulated peak', `${f(x.simulated_peak)} (${f(x.simulated_peak_at_m, 1)} m)`)}</tr>`).join('');
}

// The calibration and the recheck of `r`, and its report's link.
function showCalibration(r) {
  const id = $('measured-result').dataset.comparison;
  const cal = r.calibration;
  const out = [];
  if (cal) {
    out.push('<h4>Calibration</h4><div class="table-wrap"><table id="calibration-table"><thead><tr><th scope="col">parameter</th><th scope="col">prior</th><th scope="col">fitted ± 1σ</th></tr></thead><tbody>');
    for (const p of cal.parameters) {
      out.push(`<tr data-param="${p.name}"><td>${p.name}</td><td>${f(p.prior, 4)}</td><td>${p.identifiable ? `${f(p.value, 4)} ± ${f(p.sigma, 4)}` : `not identified: ${esc(p.note || '')}`}</td></tr>`);
    }
    // Not the overlay's figure: the fit weighs the G components (gx, gy,
    // gz) of every run over the stretches it fits, from the start the
    // friction scan chose, not |G| of one run at the stated friction.
    const start = cal.scan && cal.scan.start != null ? ` (friction ${f(cal.scan.start, 4)}, the scan's best)` : '';
    out.push(`</tbody></table></div><p class="muted" id="fit-misfit">The fit's misfit, the RMS of the G components (gx, gy, gz) of every run over the stretches it fits: ${f(cal.rms_before_g, 4)} g at its start${start}, ${f(cal.rms_after_g, 4)} g calibrated. The overlay's misfit is another figure: one run's |G| at the design's stated friction.</p>`);
  }
  if (r.recheck) {
    const rc = r.recheck;
    out.push(`<p id="recheck">Population check: ${rc.before.pass ? 'pass' : 'fail'} (${rc.before.cases_failed} of ${rc.before.cases_run} fail) before, ${rc.after.pass ? 'pass' : 'fail'} (${rc.after.cases_failed} of ${rc.after.cases_run} fail) with the calibration. ${esc(rc.applied.join('; '))}.</p>`);
    out.push('<div class="table-wrap"><table id="margins"><thead><tr><th scope="col">rule</th><th scope="col">margin before</th><th scope="col">margin after</th></tr></thead><tbody>');
    for (const row of rc.rules.filter((x) => x.margin_before !== null)) {
      out.push(`<tr><td>${esc(row.rule)}</td><td>${f(row.margin_before)} ${esc(row.unit)}</td><td>${f(row.margin_after)} ${esc(row.unit)}</td></tr>`);
    }
    out.push('</tbody></table></div>');
  }
  out.push(`<p><a href="/api/v1/comparisons/${encodeURIComponent(id)}/report" target="_blank" rel="noopener">Printable report</a></p>`);
  $('calibration').innerHTML = out.join('');
}

// Who rode each chosen file: a preset, a mass, or (neither) the rider
// chosen for the ride above. Errors name `measured[i].rider` or
// `measured[i].mass_kg`, the row's i.
function showRunRiders() {
  const box = $('measured-runs');
  box.innerHTML = files.map((x, i) => `<div class="field row run-rider" data-run="${i}"><span class="run-name">${esc(x.name)}</span>
    <label>rider <select class="run-preset" aria-label="rider of ${esc(x.name)}"><option value="">as above</option>${RIDERS.map((r) => `<option value="${r}">${r}</option>`).join('')}</select></label>
    <label>or mass <input class="run-mass" type="number" min="20" max="150" step="1" inputmode="decimal" placeholder="kg" aria-label="rider's mass of ${esc(x.name)} (kg)"></label></div>`).join('');
  for (const row of box.querySelectorAll('.run-rider')) {
    const x = files[Number(row.dataset.run)];
    row.querySelector('.run-preset').addEventListener('change', (e) => { x.rider = e.target.value; });
    row.querySelector('.run-mass').addEventListener('input', (e) => { x.mass = e.target.value.trim(); });
  }
}

// A chosen file as the request's `measured` entry.
function runOf(x) {
  const run = { csv: x.text, name: x.name };
  if (x.mass !== '') run.mass_kg = Number(x.mass);
  if (x.rider) run.rider = x.rider;
  return run;
}

// `design()` gives the design on screen (or null), `options()` the ride's
// options, `showErrors(box, err)` shows an error with its fields.
export function initMeasured({ design, options, showErrors }) {
  $('measured-file').addEventListener('change', async (e) => {
    const picked = [...e.target.files];
    if (!picked.length) return;
    files = await Promise.all(picked.map(async (p) => ({ name: p.name, text: await p.text(), rider: '', mass: '' })));
    showRunRiders();
    $('measured-info').textContent = files.map((x) => `${x.name}: ${x.text.split('\n').length - 1} lines read.`).join(' ');
    showErrors($('measured-errors'), null);
  });
  $('run-compare').addEventListener('click', async () => {
    const errBox = $('measured-errors');
    showErrors(errBox, null);
    // A new comparison: the last one's result goes at once, not when this
    // one ends or fails.
    clearComparison();
    const mine = shown;
    const d = design();
    if (!d) return showErrors(errBox, new Error('Pick or paste a design first.'));
    if (!files.length) return showErrors(errBox, new Error('Choose a logger file (CSV) first.'));
    const picked = { name: files.map((x) => x.name).join(', ') };
    const body = { design: d, options: options(), measured: files.map(runOf) };
    if ($('calibrate').checked) body.comparison = { calibrate: ['friction'] };
    $('run-compare').disabled = true;
    try {
      let job = await api.submitComparison(body);
      while (job.status === 'queued' || job.status === 'running') {
        if (mine === shown) $('measured-info').textContent = `${picked.name}: ${job.status} ${Math.round((job.progress || 0) * 100)} %`;
        await new Promise((r) => setTimeout(r, 250));
        job = await api.comparison(job.id);
      }
      if (job.status !== 'done') {
        throw job.error ? new ApiError(job.error.status || 422, job.error) : new Error(`The comparison is ${job.status}`);
      }
      // Cleared meanwhile (the design changed): this result is not of the
      // design on screen.
      if (mine !== shown) return;
      $('measured-info').textContent = `${picked.name}: compared.`;
      showComparison(job.id, job.result);
    } catch (e) {
      if (mine !== shown) return;
      $('measured-info').textContent = `${picked.name}: not compared.`;
      clearComparison();
      showErrors(errBox, e);
    } finally {
      $('run-compare').disabled = false;
    }
  });
}
