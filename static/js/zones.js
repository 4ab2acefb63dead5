// The danger-zone table: one row per zone, with data-zone-kind and
// data-zone-severity for scripts; clicking (or Enter on) a row highlights its
// stretch in every view and brings the views into sight.
import { zoneFigures, zoneKind } from './kinds.js';

export function drawZones(tbody, zones, bus) {
  tbody.innerHTML = '';
  if (!zones.length) {
    const tr = document.createElement('tr');
    tr.innerHTML = '<td colspan="6" class="muted">No danger zones.</td>';
    tbody.appendChild(tr);
    return;
  }
  let selected = null;
  for (const z of zones) {
    const tr = document.createElement('tr');
    tr.dataset.zoneKind = z.kind;
    tr.dataset.zoneSeverity = z.severity;
    tr.dataset.fromM = z.from_m;
    tr.dataset.toM = z.to_m;
    tr.tabIndex = 0;
    // Peak G and duration as the printed report shows them (kinds.js).
    const [peak, duration] = zoneFigures(z);
    const cells = [
      ['kind', zoneKind(z.kind).label],
      ['severity', z.severity],
      ['from-to (m)', `${z.from_m.toFixed(1)}–${z.to_m.toFixed(1)}`],
      ['peak G', peak],
      ['duration (s)', duration],
      ['reason', z.reason || ''],
    ];
    for (const [label, c] of cells) {
      const td = document.createElement('td');
      // The column's name, shown beside the value where the table is a list
      // of cards (a phone).
      td.dataset.label = label;
      td.textContent = c;
      tr.appendChild(td);
    }
    const pick = () => {
      if (selected) selected.classList.remove('selected');
      if (selected === tr) { selected = null; bus.emit('highlight', null); return; }
      selected = tr;
      tr.classList.add('selected');
      bus.emit('highlight', z);
      bus.emit('cursor', (z.from_m + z.to_m) / 2);
      // The views show where it is: bring them into sight.
      const views = document.querySelector('.views');
      if (views) {
        const r = views.getBoundingClientRect();
        if (r.bottom < 60 || r.top > window.innerHeight - 60) views.scrollIntoView({ block: 'start' });
      }
    };
    tr.addEventListener('click', pick);
    tr.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); pick(); } });
    tbody.appendChild(tr);
  }
}
