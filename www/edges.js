// The end of a stable region in b: between a value of b where the point (b, k) is stable and
// one where it is not, bisection on the core's verdict (`eigen`), run in the compute worker.

/**
 * `eigen`: the core's eigen({links, b, k, hydro, gap}); args {links, k, bStable, bUnstable,
 * steps} and the fluid's {hydro, gap}. Returns {b}, the middle of the final bracket.
 */
export function edgeInB(eigen, { links, k, bStable, bUnstable, steps, ...fluid }) {
  let [s, u] = [bStable, bUnstable];
  for (let i = 0; i < steps; i++) {
    const mid = 0.5 * (s + u);
    if (mid === s || mid === u) break;
    if (eigen({ links, b: mid, k, ...fluid }).verdict === 'stable') s = mid;
    else u = mid;
  }
  return { b: 0.5 * (s + u) };
}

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
