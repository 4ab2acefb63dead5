// What the views mark besides G: the failures and warnings that are not a
// G level (exit speed, stall, flight, ejection, turning over, a ride that
// ran out of time or diverged), each at its place along the chute, and the
// stretches where the rider flew (no contact), which the G colour would show
// as calm.

// Which kinds are G levels (the axis colour shows them) and their names
// come from the service (kinds.js).
import { zoneKind } from './kinds.js';

// Where along the zone its marker sits: the exit speed at the exit, the
// others where they begin.
function markerAt(z) {
  return zoneKind(z.kind).measure === 'exit_speed' ? z.to_m : z.from_m;
}

// One marker per zone that is not a G level: { kind, severity, s, label, reason }.
export function failureMarkers(zones) {
  return (zones || [])
    .filter((z) => !zoneKind(z.kind).g_level)
    .map((z) => ({
      kind: z.kind,
      severity: z.severity,
      s: markerAt(z),
      label: zoneKind(z.kind).label,
      reason: z.reason || '',
    }));
}

// The stretches flown without contact: [{ from_m, to_m }].
export function airborneStretches(zones) {
  return (zones || []).filter((z) => z.kind === 'airborne').map((z) => ({ from_m: z.from_m, to_m: z.to_m }));
}

// Whether chute length `s` lies in one of `stretches`.
export function inStretch(stretches, s) {
  return stretches.some((z) => s >= z.from_m && s <= z.to_m);
}

// The marker's colours by severity.
export function markerColour(severity) {
  return severity === 'fail' ? '#b42318' : '#9a6700';
}
