// The page's one state object and its URL. The state itself (N, b, k or per-joint k, theta0,
// speed, t_end, the map's ranges, the fluid, the views shown) is parsed, validated and written
// as a URL query by the wasm core (parseState / stateToQuery): a value typed in an input is
// checked the same way, by proposing a query to the core, so inputs, links and the CLI share
// one table of accepted ranges and one set of messages.

/**
 * The page: the wasm API and what it says once (`limits`, `defaults`, `presets`), the current
 * `state` (null before the first commit), and what the views have computed for it. Every
 * module of the page reads and writes this one object; nothing else holds page state.
 */
export function newPage(core) {
  const defaults = core.defaults();
  return {
    core,
    limits: core.limits(),
    /** The core's defaults (`defaults()`: {state, views, defaultViews}). */
    defaults,
    /** The paper's presets (`presets()`). */
    presets: core.presets(),
    state: null,
    /** The last uniform k, kept while N = 1 has none. */
    lastK: defaults.state.k[0],
    /** The runs of a Fig. 4 or 6 preset, drawn together while only k differs: {ks, key}. */
    compare: null,
    /** The views' renderers (renderers.js), what they compute (StateResults) and the runs
     * of a preset's comparison (a pool client), set up by main.js. */
    views: {},
    results: null,
    comparer: null,
    /** The run whose comparisons were started (a StateResults promise). */
    compared: null,
  };
}

/** The URL query (without `?`) of state `s` (stateToQuery's output is already safe in a URL). */
export function queryOf(page, s = page.state) {
  return page.core.stateToQuery(s);
}

/**
 * Proposes changes (URL keys to raw text; null deletes a key) on top of the current state.
 * Returns {state, errors} as parseState does; the current state is never modified.
 */
export function propose(page, changes) {
  const params = new URLSearchParams(queryOf(page));
  for (const [key, value] of Object.entries(changes)) {
    if (value === null) params.delete(key);
    else params.set(key, value);
  }
  return page.core.parseState(params.toString());
}

/** The map's default k range for `links` links (the core's default_k_range, as parseState gives it). */
export function defaultKRange(page, links) {
  return page.core.parseState(`n=${links}`).state.kRange;
}

/** The page's address for the current state with `extra` fields changed. */
export function urlFor(page, extra = {}) {
  const base = location.href.split(/[?#]/)[0];
  return `${base}?${queryOf(page, { ...page.state, ...extra })}`;
}

/** Replaces the address bar's query with the current state's. */
export function writeUrl(page) {
  try {
    history.replaceState(null, '', `?${queryOf(page)}`);
  } catch {
    // Some file:// contexts refuse history changes; the "Copy link" field still has the link.
  }
}

/** The key of a run's comparisons: the run's parameters but k. */
export const compareKey = (s) => JSON.stringify([s.links, s.b, s.theta0, s.speed, s.tEnd]);
