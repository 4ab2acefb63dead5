// Thinning for drawing: a long ride has tens of thousands of samples; the page
// draws at most a few thousand, keeping each bucket's extremes so no peak is lost.

// Indices of `n` samples reduced to about `target`, keeping for each bucket the
// first index and the indices of the minimum and maximum of `key`.
export function thinIndices(n, target, key) {
  if (n <= target) return Array.from({ length: n }, (_, i) => i);
  const bucket = Math.ceil(n / (target / 3));
  const out = [];
  for (let start = 0; start < n; start += bucket) {
    const end = Math.min(n, start + bucket);
    let lo = start, hi = start;
    if (key) {
      for (let i = start; i < end; i++) {
        if (key[i] < key[lo]) lo = i;
        if (key[i] > key[hi]) hi = i;
      }
    }
    const set = [...new Set([start, lo, hi])].sort((a, b) => a - b);
    out.push(...set);
  }
  if (out[out.length - 1] !== n - 1) out.push(n - 1);
  return out;
}

// For each axis sample s, the worst (highest) filtered G of the series samples
// nearest it in chute length: the colour of that stretch of the axis.
export function gAlongAxis(axisS, seriesS, seriesG) {
  const order = seriesS.map((s, i) => i).sort((a, b) => seriesS[a] - seriesS[b]);
  const sortedS = order.map((i) => seriesS[i]);
  const out = new Array(axisS.length).fill(NaN);
  for (let k = 0; k < axisS.length; k++) {
    const lo = k > 0 ? (axisS[k - 1] + axisS[k]) / 2 : axisS[k] - 0.25;
    const hi = k + 1 < axisS.length ? (axisS[k] + axisS[k + 1]) / 2 : axisS[k] + 0.25;
    let i = lowerBound(sortedS, lo);
    let worst = NaN;
    for (; i < sortedS.length && sortedS[i] <= hi; i++) {
      const g = seriesG[order[i]];
      if (!(g <= worst)) worst = g;
    }
    out[k] = worst;
  }
  // Stretches the rider never sampled (fast riders pass 0.1 m per sample)
  // take their neighbours' value.
  for (let k = 0; k < out.length; k++) {
    if (Number.isNaN(out[k])) {
      const i = nearestIndex(sortedS, axisS[k]);
      out[k] = i >= 0 ? seriesG[order[i]] : NaN;
    }
  }
  return out;
}

export function lowerBound(arr, x) {
  let lo = 0, hi = arr.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (arr[mid] < x) lo = mid + 1; else hi = mid;
  }
  return lo;
}

export function nearestIndex(sorted, x) {
  if (!sorted.length) return -1;
  const i = lowerBound(sorted, x);
  if (i <= 0) return 0;
  if (i >= sorted.length) return sorted.length - 1;
  return x - sorted[i - 1] <= sorted[i] - x ? i - 1 : i;
}
