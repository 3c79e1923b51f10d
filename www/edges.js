// Decoding of the core's boundary columns for the views that draw them (the map, the long-chains
// view).

/** Decodes stabilityBoundaries' result into [{b, intervals: [[lo, hi], ...]}, ...]. */
export function boundaryColumns(res) {
  const columns = [];
  let at = 0;
  for (let i = 0; i < res.counts.length; i++) {
    const intervals = [];
    for (let j = 0; j < res.counts[i]; j++, at += 2) intervals.push([res.intervals[at], res.intervals[at + 1]]);
    columns.push({ b: res.b[i], intervals });
  }
  return columns;
}
