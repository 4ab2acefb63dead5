// The danger-zone kinds as the service publishes them (GET /api/v1/defaults,
// `zone_kinds`): the name a person reads, whether each is a G level (the
// axis colour shows those, markers the others) and what its figures mean, so
// that the page shows a zone as the printed report does. Until the defaults
// are read (or when they could not be), a zone shows its kind as its name,
// both figures, and a marker.

let kinds = new Map();

// Takes the published list.
export function setZoneKinds(list) {
  kinds = new Map((list || []).map((k) => [k.kind, k]));
}

// What is known of `kind`: { kind, label, family, g_level, measure }.
export function zoneKind(kind) {
  return kinds.get(kind) || { kind, label: kind, family: null, g_level: false, measure: 'peak_g' };
}

// The zone's figures as the table shows them: [peak G, duration (s)], each
// a dash where the kind has none (an exit speed is judged at one place on
// speed; a flight, a stall or a rollover has a duration but no G of its
// own; the end of a ride that ran out of time or diverged has neither).
export function zoneFigures(z) {
  const m = zoneKind(z.kind).measure;
  const g = m === 'peak_g' ? z.peak_g.toFixed(2) : '—';
  const d = m === 'exit_speed' || m === 'nothing' ? '—' : z.duration_s.toFixed(3);
  return [g, d];
}
