// The page's glue: loads the wasm core, asks it for a few results and shows them.
// Every number comes from the wasm; this file only formats and places them.
import init, { eigen, version } from './pkg/linkfish.js';

const byId = (id) => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`the page has no element #${id}`);
  return el;
};

// Six significant digits, without trailing zeros.
const fmt = (x) => (Number.isFinite(x) ? String(Number(x.toPrecision(6))) : String(x));

function formatEigenvalues(pairs) {
  const parts = [];
  for (let i = 0; i + 1 < pairs.length; i += 2) {
    const re = pairs[i];
    const im = pairs[i + 1];
    const sign = im < 0 ? '−' : '+';
    if (im === 0) parts.push(fmt(re));
    else if (re === 0) parts.push(`${im < 0 ? '−' : ''}${fmt(Math.abs(im))}i`);
    else parts.push(`${fmt(re)} ${sign} ${fmt(Math.abs(im))}i`);
  }
  return parts.join(',  ');
}

function showVerdict(el, verdict) {
  el.textContent = verdict;
  el.className = `verdict-${verdict}`;
}

function showError(err) {
  console.error(err);
  const box = byId('error');
  const message = err instanceof Error ? err.message : String(err);
  box.textContent = `Error: ${message}`;
  box.hidden = false;
  byId('status').textContent = 'Failed to compute the results.';
  document.body.dataset.ready = 'error';
}

async function main() {
  await init({ module_or_path: new URL('./pkg/linkfish_bg.wasm', import.meta.url) });
  byId('version').textContent = version();

  const one = eigen({ links: 1, b: 0.2 });
  byId('growth-rate').textContent = fmt(one.growthRate);
  showVerdict(byId('verdict-1'), one.verdict);

  const two = eigen({ links: 2, b: 0.2, k: 0.4 });
  showVerdict(byId('verdict'), two.verdict);
  byId('growth-rate-2').textContent = fmt(two.growthRate);
  byId('eigenvalues-2').textContent = formatEigenvalues(two.eigenvalues);

  byId('status').textContent = 'Ready.';
  document.body.dataset.ready = '1';
}

main().catch(showError);
