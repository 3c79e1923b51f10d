// What the page asks the core for the current state besides the map: the verdict (on this
// thread: one small eigen-solve), the eigenvalue sweep along k and the nonlinear run (in the
// workers, debounced, the latest request winning), and the other runs of a Fig. 4 or 6 preset.
import { describeParams, describeRun, runLabel, showVerdict, simulationArgs, sweepInto } from './describe.js';
import { $, fmt, messageOf, uniform } from './format.js';
import { compareKey } from './pagestate.js';
import { Cancelled } from './pool.js';
import { say } from './share.js';

/** The verdict line and the spectrum of the current state. */
export function updateVerdict(page) {
  page.spectrum = showVerdict(page.core, $('verdict'), page.state);
  if (page.spectrum) page.views.eigen.setSpectrum(page.spectrum);
}

export function scheduleSweep(page) {
  clearTimeout(page.timers.sweep);
  if (page.state.links < 2) {
    page.runners.sweeper.cancel();
    page.progress.sweep.end();
    page.views.eigen.clearSweep('One rigid ellipse has no joint and no k: only its spectrum is shown.');
    return;
  }
  page.timers.sweep = setTimeout(() => runSweep(page), 60);
}

function runSweep(page) {
  const statusEl = $('eigen-status');
  const { core, views, progress, runners } = page;
  const fail = (message) => {
    statusEl.textContent = message;
  };
  return sweepInto({ core, client: runners.sweeper, view: views.eigen, bar: progress.sweep, statusEl, isCurrent: (s) => s === page.state, onFail: fail }, page.state);
}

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

export function scheduleSimulation(page) {
  clearTimeout(page.timers.simulation);
  page.timers.simulation = setTimeout(() => runSimulation(page), 200);
}

async function runSimulation(page) {
  const s = page.state;
  const { animation, energy, snapshots } = page.views;
  const args = simulationArgs(s, page.core);
  const bar = page.progress.simulation;
  $('sim-status').textContent = `Simulating ${describeParams(s)} up to t = ${fmt(s.tEnd, 6)}…`;
  bar.start();
  try {
    const run = await page.runners.simulator.run('simulate', args);
    if (s !== page.state) return;
    bar.end();
    animation.setRun(run, s.b);
    energy.setRun(run, runLabel(s, page.spectrum?.verdict));
    snapshots.setRun(run, s.b);
    runComparisons(page, s, args);
    $('sim-status').textContent = describeRun(s);
    document.body.dataset.simReady = '1';
  } catch (err) {
    if (err instanceof Cancelled) return;
    bar.end();
    $('sim-status').textContent = '';
    animation.clear(`The simulation failed: ${messageOf(err)}`, true);
  }
}
