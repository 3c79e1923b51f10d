// Sharing and exporting: the page's link and embed code, the state as JSON, the map and the run
// as CSV, and PNGs of the views. Files are made in the page; nothing is sent anywhere.
import { downloadPng, downloadText } from './export.js';
import { $ } from './format.js';
import { queryOf, urlFor } from './pagestate.js';

/** A line in the page's notice area. */
export function say(text) {
  $('notice').textContent = text;
}

function embedCode(page) {
  const src = urlFor(page, { embed: true });
  return `<iframe src="${src.replace(/&/g, '&amp;').replace(/"/g, '&quot;')}" title="linkfish: stability of a passive swimmer" width="820" height="640" style="border:0" loading="lazy"></iframe>`;
}

/** Refreshes the share field with the current state's link (or embed code). */
export function updateShare(page) {
  const out = $('share-text');
  if (!out.dataset.kind || out.dataset.kind === 'link') out.value = urlFor(page, { embed: false });
  else out.value = embedCode(page);
}

async function copy(text, what) {
  const out = $('share-text');
  out.value = text;
  out.dataset.kind = what === 'Link' ? 'link' : 'embed';
  try {
    await navigator.clipboard.writeText(text);
    say(`${what} copied to the clipboard.`);
  } catch {
    out.focus();
    out.select();
    say(`${what} selected in the field below: press Ctrl+C (⌘C) to copy it.`);
  }
}

function exportJson(page) {
  const { core, state } = page;
  const spectrum = page.results.spectrum(state).result;
  const data = {
    generator: `linkfish ${core.version()}`,
    query: queryOf(page),
    state,
    verdict: spectrum ? { verdict: spectrum.verdict, growthRate: spectrum.growthRate, eigenvalues: Array.from(spectrum.eigenvalues) } : null,
  };
  downloadText(`linkfish-state-n${state.links}.json`, JSON.stringify(data, null, 2) + '\n', 'application/json');
}

function exportPng(page, view) {
  const canvases = page.views[view]?.canvases();
  const title = `linkfish — ${page.core.describeState(page.state)}`;
  if (!canvases || !downloadPng(`linkfish-${view}-n${page.state.links}.png`, canvases, title)) say('Nothing to export yet.');
}

/** Wires the share and export buttons. */
export function bindShare(page) {
  $('copy-link').addEventListener('click', () => copy(urlFor(page, { embed: false }), 'Link'));
  $('copy-embed').addEventListener('click', () => copy(embedCode(page), 'Embed code'));
  $('export-json').addEventListener('click', () => exportJson(page));
  $('export-map-csv').addEventListener('click', () => {
    const cells = page.views.map.view.render.level;
    const csv = cells && page.core.mapCsv(cells.b, cells.k, cells.verdict, cells.growth);
    if (csv) downloadText(`linkfish-map-n${page.state.links}.csv`, csv, 'text/csv');
    else say('No map to export yet.');
  });
  $('export-run-csv').addEventListener('click', () => {
    const run = page.views.animation.view.run;
    // The core's CSV of the run: t, kinetic energy, energy, joint angles.
    const csv = run && page.core.runCsv(run.links, run.t, run.kineticEnergy, run.energy, run.theta);
    if (csv) downloadText(`linkfish-run-n${page.state.links}.csv`, csv, 'text/csv');
    else say('No simulation to export yet.');
  });
  for (const button of document.querySelectorAll('[data-png]')) {
    button.addEventListener('click', () => exportPng(page, button.dataset.png));
  }
}
