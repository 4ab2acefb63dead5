// The continuous G-load colour scale (seed Fig. 7), with the rule lines marked.
const STOPS = [
  [0.0, [43, 108, 176]],
  [1.0, [56, 161, 105]],
  [2.6, [236, 201, 75]],
  [4.0, [229, 62, 62]],
  [6.0, [85, 60, 154]],
];
export const G_MAX = 6.0;

export function gColour(g) {
  if (!Number.isFinite(g)) return '#a0aec0';
  const x = Math.max(0, Math.min(G_MAX, g));
  for (let i = 1; i < STOPS.length; i++) {
    const [g1, c1] = STOPS[i];
    const [g0, c0] = STOPS[i - 1];
    if (x <= g1) {
      const f = (x - g0) / (g1 - g0);
      const c = c0.map((v, k) => Math.round(v + (c1[k] - v) * f));
      return `rgb(${c[0]},${c[1]},${c[2]})`;
    }
  }
  const c = STOPS[STOPS.length - 1][1];
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

// An SVG legend: the gradient with ticks at 1, 2.6 and 4.0 g.
export function legendSvg(width = 360) {
  const stops = STOPS.map(([g, c]) => `<stop offset="${(g / G_MAX) * 100}%" stop-color="rgb(${c.join(',')})"/>`).join('');
  const tick = (g, label) => {
    const x = 10 + (g / G_MAX) * (width - 20);
    return `<line x1="${x}" x2="${x}" y1="6" y2="26" stroke="#1a202c" stroke-width="1.5"/><text x="${x}" y="38" text-anchor="middle">${label}</text>`;
  };
  return `<svg width="${width}" height="42" role="img" aria-label="G colour scale from 0 to 6 g; 2.6 g and 4.0 g marked">
    <defs><linearGradient id="gscale">${stops}</linearGradient></defs>
    <rect x="10" y="8" width="${width - 20}" height="16" fill="url(#gscale)" rx="3"/>
    ${tick(0, '0 g')}${tick(1, '1 g')}${tick(2.6, '2.6 g')}${tick(4, '4.0 g')}${tick(6, '≥ 6 g')}
  </svg>`;
}
