// The HTTP API (openapi.yaml) as the page uses it. Errors come back as
// application/problem+json; `ApiError` keeps its title, detail and field errors.

export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.title = problem.title || `HTTP ${status}`;
    this.detail = problem.detail || '';
    this.errors = Array.isArray(problem.errors) ? problem.errors : [];
  }
}

// The API token, when the service asks for one (kept for this tab only).
let token = sessionStorage.getItem('slidecheck-token') || '';

export function setToken(t) {
  token = (t || '').trim();
  if (token) sessionStorage.setItem('slidecheck-token', token);
  else sessionStorage.removeItem('slidecheck-token');
}

export function hasToken() {
  return token !== '';
}

// `body` is sent as JSON unless `contentType` names another type (then as
// the text given).
async function call(method, path, body, contentType = 'application/json') {
  const init = { method, headers: { Accept: 'application/json' } };
  if (token) init.headers.Authorization = `Bearer ${token}`;
  if (body !== undefined) {
    init.headers['Content-Type'] = contentType;
    init.body = typeof body === 'string' ? body : JSON.stringify(body);
  }
  const res = await fetch(path, init);
  const text = await res.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = { detail: text }; }
  if (!res.ok) throw new ApiError(res.status, data || {});
  return data;
}

// Query parameters from an object, leaving out undefined and empty values.
function query(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params || {})) if (v !== undefined && v !== null && v !== '') q.set(k, v);
  const s = q.toString();
  return s ? `?${s}` : '';
}

export const api = {
  // The design and option defaults, rider presets and built-in rule sets.
  defaults: () => call('GET', '/api/v1/defaults'),
  examples: () => call('GET', '/api/v1/examples'),
  example: (name) => call('GET', `/api/v1/examples/${encodeURIComponent(name)}`),
  geometry: (design) => call('POST', '/api/v1/geometry', { design }),
  // A CAD centreline (CSV text) read by the service; the answer's `design`
  // is its reading. `params`: name, tube_radius_m, open_angle_deg, friction.
  geometryCsv: (text, params) => call('POST', `/api/v1/geometry${query(params)}`, text, 'text/csv'),
  submit: (design, options) => call('POST', '/api/v1/simulations', { design, options }),
  job: (id) => call('GET', `/api/v1/simulations/${encodeURIComponent(id)}`),
  series: (id) => call('GET', `/api/v1/simulations/${encodeURIComponent(id)}/series`),
  design: (id) => call('GET', `/api/v1/simulations/${encodeURIComponent(id)}/design`),
  submitCheck: (design, options) => call('POST', '/api/v1/checks', options ? { design, options } : { design }),
  check: (id) => call('GET', `/api/v1/checks/${encodeURIComponent(id)}`),
  checkDesign: (id) => call('GET', `/api/v1/checks/${encodeURIComponent(id)}/design`),
  // Measured runs against a design (docs/measured.md).
  submitComparison: (body) => call('POST', '/api/v1/comparisons', body),
  comparison: (id) => call('GET', `/api/v1/comparisons/${encodeURIComponent(id)}`),
  // Two revisions of a design compared (docs/contract.md, "Diffs").
  submitDiff: (body) => call('POST', '/api/v1/diffs', body),
  diff: (id) => call('GET', `/api/v1/diffs/${encodeURIComponent(id)}`),
};

// The geometry preview's samples as columns: s, x, y, z, tube radius, open angle.
export function axisColumns(geometry) {
  const samples = geometry.samples || geometry.axis || [];
  const col = (f) => samples.map(f);
  return {
    s: col((p) => p.s_m),
    x: col((p) => p.point_m[0]),
    y: col((p) => p.point_m[1]),
    z: col((p) => p.point_m[2]),
    t: col((p) => p.tangent),
    r: col((p) => p.tube_radius_m),
    open: col((p) => p.open_angle_deg),
    length: geometry.length_m ?? (samples.length ? samples[samples.length - 1].s_m : 0),
    drop: geometry.drop_m,
    audit: geometry.audit || [],
  };
}
