// What the page asks the core for the current state besides the map: the verdict (on this
// thread: one small eigen-solve), the eigenvalue sweep along k and the nonlinear run (in the
// workers, debounced, the latest request winning), and the other runs of a Fig. 4 or 6 preset.
import { runInto, runLabel, showVerdict, sweepInto } from './describe.js';
import { $, debounce, fmt, messageOf, uniform } from './format.js';
import { compareKey } from './pagestate.js';
import { Cancelled } from './pool.js';
import { say } from './share.js';

/** The verdict line and the spectrum of the current state. */
export function updateVerdict(page) {
  page.spectrum = showVerdict(page.core, $('verdict'), page.state);
  if (page.spectrum) page.views.eigen.setSpectrum(page.spectrum);
}

/** The eigenvalue sweep of the page's state, once it has not changed for 60 ms. */
export const scheduleSweep = debounce((page) => {
  const statusEl = $('eigen-status');
  const { core, views, progress, runners } = page;
  const onFail = (message) => {
    statusEl.textContent = message;
  };
  sweepInto({ core, client: runners.sweeper, view: views.eigen, bar: progress.sweep, statusEl, isCurrent: (s) => s === page.state, onFail }, page.state);
}, 60);

/** The other runs of the active Fig. 4 or 6 preset, for the energy plot. */
async function runComparisons(page, s, args) {
  const { comparer } = page.runners;
  if (!page.compare || page.compare.key !== compareKey(s) || !uniform(s.k)) {
    page.compare = null;
    comparer.cancel();
    return;
  }
  const list = [];
  try {
    for (const k of page.compare.ks.filter((k) => k !== s.k[0])) {
      const other = await comparer.run('simulate', { ...args, k });
      if (s !== page.state) return;
      const verdict = page.core.eigen({ links: s.links, b: s.b, k }).verdict;
      list.push({ label: `k = ${fmt(k, 4)} (${verdict})`, k, t: other.t, kineticEnergy: other.kineticEnergy });
    }
  } catch (err) {
    if (!(err instanceof Cancelled)) say(`The comparison runs failed: ${messageOf(err)}`);
    return;
  }
  list.sort((a, b) => a.k - b.k);
  page.views.energy.setComparisons(list);
}

/** The run of the page's state, once it has not changed for 200 ms. */
export const scheduleSimulation = debounce((page) => runSimulation(page), 200);

function runSimulation(page) {
  const s = page.state;
  const { animation, energy, snapshots } = page.views;
  const statusEl = $('sim-status');
  const onRun = (run, args) => {
    animation.setRun(run, s.b);
    energy.setRun(run, runLabel(s, page.spectrum?.verdict));
    snapshots.setRun(run, s.b);
    runComparisons(page, s, args);
    document.body.dataset.simReady = '1';
  };
  const onFail = (message) => {
    statusEl.textContent = '';
    animation.clear(message, true);
  };
  runInto({ core: page.core, client: page.runners.simulator, bar: page.progress.simulation, statusEl, isCurrent: (x) => x === page.state, onRun, onFail }, s);
}
