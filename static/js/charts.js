// Charts against chute length (the seed's Fig. 6): G raw and filtered with the
// G limits of the result's rule set (rules.js), speed (and the water's), the
// energy budget (full model), roll and pitch. One shared cursor and highlight.
const NS = 'http://www.w3.org/2000/svg';
// Margins: the top one holds the legend, or the values at the cursor.
const M = { l: 46, r: 10, t: 28, b: 22 };
const LABEL_H = 12;
const CHAR_W = 6.4;

function el(name, attrs = {}, parent) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function niceTicks(lo, hi, n = 5) {
  const span = hi - lo || 1;
  const step0 = span / n;
  const mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((s) => s >= step0) || step0;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) out.push(+v.toFixed(10));
  return out;
}

const fmtValue = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 10 ? v.toFixed(1) : v.toFixed(2));

// The value range drawn: every line and limit, from 0 where `zero`, padded.
// A chart with `clip` draws no higher than that: a raw spike far above the
// limits would squash the band they are judged in. A flat chart gets a range
// of one unit (from 0 where `zero`), not one either side of its value.
export function valueRange(spec) {
  const refs = (spec.refs || []).map((r) => r.value);
  const all = spec.lines.flatMap((l) => l.values).concat(refs).filter(Number.isFinite);
  let lo = all.length ? Math.min(...all) : 0, hi = all.length ? Math.max(...all) : 1;
  if (spec.zero) lo = Math.min(lo, 0);
  if (spec.clip != null && hi > spec.clip) hi = spec.clip;
  if (spec.span) { lo = Math.max(lo, spec.span[0]); hi = Math.min(hi, spec.span[1]); }
  if (hi - lo < 1e-6) {
    if (spec.zero && lo >= 0) { lo = 0; hi = Math.max(hi, 1); } else { lo -= 0.5; hi += 0.5; }
  }
  const pad = (hi - lo) * 0.05;
  lo = spec.zero && lo >= 0 ? lo : lo - pad;
  hi += pad;
  return spec.span ? [Math.max(lo, spec.span[0]), Math.min(hi, spec.span[1])] : [lo, hi];
}

// Places each limit's label at the right end, above its line, else below it,
// else further left, never past `left`: no two labels overlap and no series
// runs through one. A ref's `short` label is tried where its full one finds
// no room (a phone's chart is narrow). Returns [{x, y, text}] (text anchors
// at the end), in the order of `refs`.
export function placeLabels(refs, Y, right, top, bottom, points = [], left = 0, legendRight = left) {
  // The legend's row above the plot is taken as far as `legendRight`.
  const boxes = [{ x0: left, x1: legendRight, y0: top - LABEL_H - 2, y1: top }];
  // A label neither covers another nor sits on a series' line (`points`,
  // the lines' vertices in chart units): a curve through a label hides both.
  // The box is the text's from its cap height to its descenders, and a
  // pixel or two beyond: a vertex on its edge still crosses the glyphs.
  const onLine = (b) => points.some(([x, y]) => x >= b.x0 - 2 && x <= b.x1 + 2 && y >= b.y0 - 2 && y <= b.y1 + 2);
  const hits = (b) => boxes.some((o) => b.x0 < o.x1 + 4 && o.x0 < b.x1 + 4 && b.y0 < o.y1 && o.y0 < b.y1) || onLine(b);
  const out = new Array(refs.length);
  // The highest first: it has the least room above it.
  const order = refs.map((_, i) => i).sort((a, b) => refs[b].value - refs[a].value);
  for (const k of order) out[k] = place(refs[k]);
  return out;
  function place(r) {
    const yLine = Y(r.value);
    const texts = r.short && r.short !== r.label ? [r.label, r.short] : [r.label];
    // Nearest the line first (just above or below it), then a label's
    // height further off at a time.
    for (let k = 0; k < 4; k++) {
      for (const text of texts) {
        const w = text.length * CHAR_W;
        // Leftwards a third of the label at a time: a narrow chart has few
        // label widths to try, and a gap between two peaks may be narrow.
        for (let x = right; x - w >= left; x -= Math.max(16, w / 3)) {
          for (const y of [yLine - 3 - k * LABEL_H, yLine + LABEL_H - 1 + k * LABEL_H]) {
            const b = { x0: x - w, x1: x, y0: y - LABEL_H + 2, y1: y + 2 };
            if (y - LABEL_H + 2 >= top - 2 && y + 2 <= bottom + 2 && !hits(b)) {
              boxes.push(b);
              return { x, y, text };
            }
          }
        }
      }
    }
    // No clean place in the plot: in the legend's row above it, at the
    // right, where no series runs; else the shortest text at the right end
    // above its line (its halo keeps it legible over a curve).
    const text = texts[texts.length - 1];
    const w = text.length * CHAR_W;
    const row = { x0: right - w, x1: right, y0: top - LABEL_H - 2, y1: top };
    if (right - w >= left && !hits(row)) {
      boxes.push(row);
      return { x: right, y: top - 4, text };
    }
    const y = yLine - 3;
    boxes.push({ x0: right - w, x1: right, y0: y - LABEL_H + 2, y1: y + 2 });
    return { x: right, y, text };
  }
}

// The index of the sample nearest chute length `v`.
function nearest(s, v) {
  let best = 0, bd = Infinity;
  for (let i = 0; i < s.length; i++) {
    const d = Math.abs(s[i] - v);
    if (d < bd) { bd = d; best = i; }
  }
  return best;
}

// spec: { id, title, unit, zero, clip, span,
//         lines: [{ name, values, colour, width, dash, wrap }],
//         refs: [{ value, label, colour, kind, from_s }], note }
// A line with `wrap` is an angle in (-180, 180]: its path breaks where it
// wraps instead of drawing a jump across the chart. A ref with `from_s` is
// drawn from that chute length on (the run-out limit holds at the exit).
export function chart(container, spec, s, bus) {
  const fig = document.createElement('figure');
  fig.className = 'chart view';
  const cap = document.createElement('figcaption');
  cap.textContent = `${spec.title} against chute length`;
  if (spec.note) {
    const note = document.createElement('span');
    note.className = 'chart-note';
    note.textContent = spec.note;
    cap.append(' — ', note);
  }
  fig.appendChild(cap);
  const svg = el('svg', { role: 'img', 'aria-label': `${spec.title} against chute length`, 'data-chart': spec.id });
  fig.appendChild(svg);
  container.appendChild(fig);

  const w = svg.clientWidth || 800, h = svg.clientHeight || 170;
  svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
  const [lo, hi] = valueRange(spec);
  svg.dataset.yMin = lo;
  svg.dataset.yMax = hi;
  const s0 = Math.min(...s), s1 = Math.max(...s);
  const X = (v) => M.l + ((v - s0) / (s1 - s0 || 1)) * (w - M.l - M.r);
  const Y = (v) => h - M.b - ((Math.min(hi, Math.max(lo, v)) - lo) / (hi - lo)) * (h - M.t - M.b);

  const band = el('g', {}, svg);
  for (const t of niceTicks(lo, hi, 4)) {
    el('line', { x1: M.l, x2: w - M.r, y1: Y(t), y2: Y(t), stroke: '#edf0f4', class: 'grid', 'data-tick': t }, svg);
    el('text', { x: M.l - 4, y: Y(t) + 4, 'text-anchor': 'end' }, svg).textContent = t;
  }
  // As many chute-length ticks as fit the width (a phone's chart is a
  // third of a desktop's), none over the unit at the right end.
  const unitLeft = w - M.r - CHAR_W - 4;
  for (const t of niceTicks(s0, s1, Math.max(3, Math.min(8, Math.floor((w - M.l - M.r) / 55))))) {
    const half = (String(t).length * CHAR_W) / 2;
    if (X(t) + half > unitLeft) continue;
    el('text', { x: X(t), y: h - 6, 'text-anchor': 'middle', class: 'x-tick' }, svg).textContent = t;
  }
  el('text', { x: w - M.r, y: h - 6, 'text-anchor': 'end', class: 'x-unit' }, svg).textContent = 'm';
  el('text', { x: 4, y: M.t - 2 }, svg).textContent = spec.unit;
  const refs = (spec.refs || []).filter((r) => Number.isFinite(r.value)).sort((a, b) => a.value - b.value);
  for (const r of refs) {
    const x1 = r.from_s != null ? X(Math.max(s0, r.from_s)) : M.l;
    el('line', { x1, x2: w - M.r, y1: Y(r.value), y2: Y(r.value), stroke: r.colour, 'stroke-dasharray': '5 4', 'stroke-width': 1.5, 'data-ref': r.value, 'data-ref-kind': r.kind || '' }, svg);
  }
  for (const line of spec.lines) {
    let d = '';
    let prev = null;
    line.values.forEach((v, i) => {
      if (!Number.isFinite(v)) { prev = null; return; }
      const jump = line.wrap && prev != null && Math.abs(v - prev) > 180;
      d += `${prev == null || jump ? 'M' : 'L'}${X(s[i]).toFixed(1)},${Y(v).toFixed(1)}`;
      prev = v;
    });
    el('path', { d, fill: 'none', stroke: line.colour, 'stroke-width': line.width || 1.5, 'stroke-dasharray': line.dash || '', class: 'series-line', 'data-series': line.name }, svg);
  }
  // Values above the clip: a marker at the top of each run, naming its peak.
  if (spec.clip != null) {
    for (const line of spec.lines) {
      let i = 0;
      while (i < line.values.length) {
        if (!(line.values[i] > hi)) { i++; continue; }
        let k = i;
        for (let j = i; j < line.values.length && line.values[j] > hi; j++) if (line.values[j] > line.values[k]) k = j;
        const x = X(s[k]), y = M.t;
        const m = el('g', { class: 'clip-marker', 'data-series': line.name, 'data-peak': line.values[k] }, svg);
        el('path', { d: `M${x - 4},${y + 7}L${x + 4},${y + 7}L${x},${y}Z`, fill: line.colour === '#a0aec0' ? '#4a5568' : line.colour }, m);
        el('text', { x: x + 6, y: y + 8, class: 'clip-label' }, m).textContent = `${line.name} ${fmtValue(line.values[k])} ${spec.unit}`;
        el('title', {}, m).textContent = `${line.name} reached ${fmtValue(line.values[k])} ${spec.unit} at ${s[k].toFixed(1)} m, above the top of this chart (${fmtValue(hi)} ${spec.unit})`;
        while (i < line.values.length && line.values[i] > hi) i++;
      }
    }
  }
  // The limits' labels, over the series, none over another.
  const points = spec.lines.flatMap((line) => line.values.flatMap((v, i) => (Number.isFinite(v) ? [[X(s[i]), Y(v)]] : [])));
  const legendRight = spec.lines.reduce((x, line) => x + 30 + line.name.length * CHAR_W, M.l + 6);
  placeLabels(refs, Y, w - M.r - 4, M.t, h - M.b, points, M.l + 2, legendRight).forEach((p, i) => {
    const r = refs[i];
    // The whole label on hover where the short one is shown.
    const holder = p.text === r.label ? svg : el('g', { class: 'ref-label-short' }, svg);
    if (holder !== svg) el('title', {}, holder).textContent = r.label;
    el('text', { x: p.x, y: p.y, 'text-anchor': 'end', style: `fill: ${r.colour}`, class: 'ref-label', 'data-ref-label': r.kind || '' }, holder).textContent = p.text;
  });
  // Legend (hidden while the cursor's values show in its place).
  const legend = el('g', { class: 'chart-legend' }, svg);
  let lx = M.l + 6;
  for (const line of spec.lines) {
    el('line', { x1: lx, x2: lx + 16, y1: M.t - 6, y2: M.t - 6, stroke: line.colour, 'stroke-width': 2, 'stroke-dasharray': line.dash || '' }, legend);
    const t = el('text', { x: lx + 20, y: M.t - 2 }, legend);
    t.textContent = line.name;
    lx += 30 + line.name.length * CHAR_W;
  }
  const cursor = el('line', { y1: M.t, y2: h - M.b, stroke: '#2457c5', 'stroke-width': 1.5, visibility: 'hidden', class: 'cursor' }, svg);
  const dots = spec.lines.map((line) => el('circle', { r: 3, fill: line.colour, visibility: 'hidden', class: 'cursor-dot' }, svg));
  // The values at the cursor, in the legend's place.
  const readout = el('text', { x: M.l + 6, y: M.t - 2, class: 'cursor-readout' }, svg);

  svg.addEventListener('pointermove', (ev) => {
    const r = svg.getBoundingClientRect();
    const px = ((ev.clientX - r.left) / r.width) * w;
    if (px < M.l || px > w - M.r) return;
    bus.emit('cursor', s0 + ((px - M.l) / (w - M.l - M.r)) * (s1 - s0));
  });
  svg.addEventListener('pointerleave', () => bus.emit('cursor', null));
  bus.on('cursor', (v) => {
    if (v == null) {
      cursor.setAttribute('visibility', 'hidden');
      for (const d of dots) d.setAttribute('visibility', 'hidden');
      readout.textContent = '';
      legend.setAttribute('visibility', 'visible');
      return;
    }
    const i = nearest(s, v);
    cursor.setAttribute('x1', X(s[i])); cursor.setAttribute('x2', X(s[i]));
    cursor.setAttribute('visibility', 'visible');
    const parts = [];
    spec.lines.forEach((line, k) => {
      const y = line.values[i];
      if (!Number.isFinite(y)) { dots[k].setAttribute('visibility', 'hidden'); return; }
      dots[k].setAttribute('cx', X(s[i])); dots[k].setAttribute('cy', Y(y));
      dots[k].setAttribute('visibility', 'visible');
      parts.push(`${line.name} ${fmtValue(y)}`);
    });
    readout.textContent = `${s[i].toFixed(1)} m: ${parts.join(', ')} ${spec.unit}`;
    legend.setAttribute('visibility', 'hidden');
  });
  bus.on('highlight', (z) => {
    band.innerHTML = '';
    if (!z) return;
    const x0 = X(Math.max(s0, z.from_m)), x1 = X(Math.min(s1, z.to_m));
    el('rect', { x: Math.min(x0, x1) - 1, width: Math.abs(x1 - x0) + 2, y: M.t, height: h - M.t - M.b, fill: '#f6ad55', 'fill-opacity': 0.35, class: 'zone-highlight' }, band);
  });
}

// The G chart's limits as reference lines, and the top it is clipped at: a
// raw spike far above the never-exceed limit would squash the band the
// limits are judged in. A body-axis set has no G lines and says so.
function gSpec(limits, lines) {
  const refs = limits ? limits.refs : [];
  const never = refs.reduce((m, r) => Math.max(m, r.value), 0);
  const filtered = lines.filter((l) => l.name !== 'raw').flatMap((l) => l.values).filter(Number.isFinite);
  const clip = Math.max(6, 1.5 * never, 1.15 * Math.max(0, ...filtered));
  return { refs, note: limits ? limits.note : null, clip };
}

// The run-out limit, drawn over the last tenth of the chute: it holds at the exit.
function runOutRefs(limits, s) {
  if (!limits || !Number.isFinite(limits.exitSpeed)) return [];
  const s1 = Math.max(...s), s0 = Math.min(...s);
  return [{ value: limits.exitSpeed, label: `${+limits.exitSpeed.toFixed(2)} m/s run-out limit (at the exit)`, short: `${+limits.exitSpeed.toFixed(2)} m/s run-out`, colour: '#9b2c2c', kind: 'run_out', from_s: s1 - 0.1 * (s1 - s0) }];
}

// Draws the charts from a (thinned) series; `limits` from rules.js.
export function drawCharts(container, series, bus, limits) {
  container.innerHTML = '';
  const s = series.s_m;
  const gLines = [
    { name: 'raw', values: series.g, colour: '#a0aec0', width: 1 },
    { name: 'filtered', values: series.g_filtered, colour: '#c53030', width: 2 },
  ];
  chart(container, { id: 'g', title: 'G-load', unit: 'g', zero: true, lines: gLines, ...gSpec(limits, gLines) }, s, bus);
  const speedLines = [{ name: 'speed', values: series.speed_mps, colour: '#2457c5', width: 2 }];
  if (series.water_speed_mps) speedLines.push({ name: 'water', values: series.water_speed_mps, colour: '#00897b', width: 1.6, dash: '5 3' });
  chart(container, { id: 'speed', title: series.water_speed_mps ? 'Speed of the rider and of the water' : 'Speed', unit: 'm/s', zero: true, lines: speedLines, refs: runOutRefs(limits, s) }, s, bus);
  if (series.energy_kinetic_j) {
    const kj = (v) => v.map((x) => x / 1000);
    drawBudget(container, s, {
      released: series.energy_potential_j.map((x) => -x / 1000),
      kinetic: kj(series.energy_kinetic_j),
      friction: kj(series.loss_friction_j),
      air: kj(series.loss_air_j),
      water: kj(series.loss_water_j),
    }, bus);
  }
  // Angles as reported, in (-180, 180]: a rider turning over reads as a
  // turn to ±180°, not as a climb to 330°.
  const rotLines = [
    { name: 'roll', values: series.roll_deg, colour: '#2f855a', width: 1.6, wrap: true },
    { name: 'pitch', values: series.pitch_deg, colour: '#805ad5', width: 1.6, dash: '4 3', wrap: true },
    { name: 'wall angle', values: series.wall_angle_deg, colour: '#718096', width: 1, dash: '1 3', wrap: true },
  ];
  const tiltRefs = [];
  if (series.body_tilt_deg) {
    rotLines.push({ name: 'body tilt', values: series.body_tilt_deg, colour: '#dd6b20', width: 1.4 });
    if (limits && Number.isFinite(limits.tilt)) tiltRefs.push({ value: limits.tilt, label: `${+limits.tilt.toFixed(1)}° body tilt: turned over`, short: `${+limits.tilt.toFixed(1)}° turned over`, colour: '#9b2c2c', kind: 'rollover' });
  }
  chart(container, { id: 'rotation', title: 'Roll, pitch and body tilt', unit: '°', span: [-180, 180], lines: rotLines, refs: tiltRefs }, s, bus);
}

// The full model's energy budget since the start (kJ): what the drop
// released, the kinetic energy, and what friction, the air and the water took.
function drawBudget(container, s, e, bus, label) {
  chart(container, {
    id: 'energy', title: label ? `Energy budget (${label})` : 'Energy budget since the start', unit: 'kJ', zero: true,
    note: 'released = kinetic + friction + air + water (the start\'s kinetic energy aside); water below 0: it carried the rider',
    lines: [
      { name: 'released', values: e.released, colour: '#6d4c41', width: 1.6 },
      { name: 'kinetic', values: e.kinetic, colour: '#2457c5', width: 2 },
      { name: 'friction', values: e.friction, colour: '#c53030', width: 1.6 },
      { name: 'air', values: e.air, colour: '#805ad5', width: 1.6, dash: '4 3' },
      { name: 'water', values: e.water, colour: '#00897b', width: 1.6, dash: '5 3' },
    ],
  }, s, bus);
}

// The acceptance check's envelope: the worst case per chute bin.
export function drawEnvelopeCharts(container, env, bus, limits) {
  container.innerHTML = '';
  const s = env.from_m.map((a, i) => (a + env.to_m[i]) / 2);
  const col = (c) => c.value.map((v) => (v == null ? NaN : v));
  const gLines = [{ name: 'worst G', values: col(env.g_filtered), colour: '#c53030', width: 2 }];
  chart(container, { id: 'g', title: 'Worst filtered G over the population', unit: 'g', zero: true, lines: gLines, ...gSpec(limits, gLines) }, s, bus);
  chart(container, { id: 'speed', title: 'Highest speed over the population', unit: 'm/s', zero: true, lines: [{ name: 'max speed', values: col(env.speed_mps), colour: '#2457c5', width: 2 }], refs: runOutRefs(limits, s) }, s, bus);
  chart(container, { id: 'wall', title: 'Highest climb up the wall', unit: '°', zero: true, lines: [{ name: 'wall angle', values: col(env.wall_angle_deg), colour: '#2f855a', width: 2 }] }, s, bus);
  const airRefs = limits && Number.isFinite(limits.airborne)
    ? [{ value: limits.airborne, label: `${+limits.airborne.toFixed(3)} s: longer flights fail`, short: `${+limits.airborne.toFixed(3)} s flights`, colour: '#9b2c2c', kind: 'airborne' }]
    : [];
  chart(container, { id: 'airborne', title: 'Longest time without contact', unit: 's', zero: true, lines: [{ name: 'airborne', values: col(env.airborne_s), colour: '#805ad5', width: 2 }], refs: airRefs }, s, bus);
}

// The full model's water and energy budget of a check's representative case.
export function drawCheckBudget(container, b, bus) {
  if (!b) return;
  const kj = (v) => v.map((x) => x / 1000);
  chart(container, { id: 'water', title: `Water speed (${b.label})`, unit: 'm/s', zero: true, lines: [{ name: 'water', values: b.water_speed_mps, colour: '#00897b', width: 2 }] }, b.s_m, bus);
  drawBudget(container, b.s_m, {
    released: kj(b.released_potential_j),
    kinetic: kj(b.energy_kinetic_j),
    friction: kj(b.loss_friction_j),
    air: kj(b.loss_air_j),
    water: kj(b.loss_water_j),
  }, bus, b.label);
}
