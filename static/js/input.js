// Reading the design: an example, pasted or uploaded JSON, or a CAD centreline
// as CSV (x,y,z per line, an optional header line).

// A design from CSV text; throws an Error naming the line on bad input.
export function designFromCsv(text, name) {
  const points = [];
  const lines = text.split(/\r?\n/);
  lines.forEach((line, i) => {
    const t = line.trim();
    if (!t || t.startsWith('#')) return;
    const parts = t.split(/[,;\t ]+/).filter(Boolean);
    const nums = parts.map(Number);
    if (parts.length !== 3 || nums.some((v) => !Number.isFinite(v))) {
      if (points.length === 0 && nums.some((v) => !Number.isFinite(v))) return; // a header line
      throw new Error(`line ${i + 1}: expected three numbers x,y,z, got "${t.slice(0, 60)}"`);
    }
    points.push(nums);
  });
  if (points.length < 4) throw new Error(`the CSV holds ${points.length} points; a centreline needs at least 4`);
  return { name: name || 'CAD centreline', tube_radius_m: 0.5, friction: 0.08, points };
}

export function readFile(file) {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onload = () => resolve(String(r.result));
    r.onerror = () => reject(r.error);
    r.readAsText(file);
  });
}
