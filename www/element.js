// <linkfish-view>: one view of linkfish (map, eigen, animation, energy, snapshots, verdict)
// for course notes, with the state in its attributes:
//
//   <linkfish-view view="map" n="2" b="0.2" k="0.4" linked="fig3"></linkfish-view>
//
// The attributes are the core's (embedKeys(): `view`, then the explorer URL's keys but `embed`
// and `views`, carried by the bundle from its build), parsed and validated by the wasm core
// (parseEmbed, the URL's own parser), so a bad value shows the URL's one-line message inside
// the element, and the rest of the page goes on. Changing an attribute updates the view. Elements with the same `linked`
// value form a group: a click (or drag, or arrow key) on one map sets b and k on all of them.
// All elements of a page share one wasm instance and one pool of compute workers. Light-DOM
// children (an <img> made by `linkfish snapshot`, best inside <noscript>) are the fallback:
// shown by browsers without JavaScript and by the element if linkfish cannot start.
//
// The views are the explorer's own (MapView, EigenView, AnimationView, EnergyView,
// SnapshotView, LimitView) in the element's shadow root.
// This module is only used bundled (scripts/bundle.mjs writes linkfish-view.js and
// linkfish-view.inline.js): './env.js' is then www/env-embed.js, and uPlot is inside the bundle.
import * as core from './pkg/linkfish.js';
import { BUILD, EMBED_KEYS, stylesheet, wasmModule } from './env.js';
import { themeOf, useFixedTheme, usePalette } from './colors.js';
import { AnimationView } from './animview.js';
import { changed, runInto, runLabel, showVerdict, sweepInto } from './describe.js';
import { EigenView } from './eigenview.js';
import { EnergyView } from './energyview.js';
import { LimitView } from './limitview.js';
import { debounce, h, messageOf } from './format.js';
import { MapView } from './mapview.js';
import { SharedPool, workerCount } from './scheduler.js';
import { Progress } from './progress.js';
import { SnapshotView } from './snapview.js';
import { buildView } from './viewparts.js';

/** Attributes that carry the state: the explorer URL's keys (the core's, all but `view`). */
export const STATE_ATTRIBUTES = EMBED_KEYS.filter((name) => name !== 'view');

let globalNames = null;

/**
 * Whether `name` is an attribute any HTML element may carry (id, class, style, title, data-*,
 * aria-*, ...), not one of linkfish's. Any other attribute is passed to the core, which names
 * it as an unknown key: a misspelt `theta="0.1"` is an error, not silently the default.
 */
function isGlobalAttribute(name) {
  if (/^(data-|aria-|on)/.test(name)) return true;
  if (!globalNames) {
    globalNames = new Set(['class', 'is', 'xmlns', 'exportparts', 'itemid', 'itemprop', 'itemref', 'itemscope', 'itemtype']);
    for (let p = HTMLElement.prototype; p && p !== Object.prototype; p = Object.getPrototypeOf(p)) {
      for (const key of Object.getOwnPropertyNames(p)) globalNames.add(key.toLowerCase());
    }
  }
  return globalNames.has(name);
}

let runtime = null;

/** The page's one linkfish runtime: the wasm core (initialised once) and the shared pool. */
function startRuntime() {
  if (!runtime) {
    runtime = (async () => {
      const module = await wasmModule();
      core.initSync({ module });
      return { core, limits: core.limits(), defaults: core.defaults(), pool: new SharedPool(module, workerCount()) };
    })();
  }
  return runtime;
}

/** Resolves to the initialised wasm API (the same instance the elements use). */
export async function ready() {
  return (await startRuntime()).core;
}

// ---------------------------------------------------------------------------------------------
// One renderer per view: make(host, root, rt) -> { update(state, prev), resize(), destroy(), probe }.
// A view the core accepts but this table lacks (one added to the page later) is reported as not
// available in this build; adding it here is all an embeddable view needs.

function mapRenderer(host, root, rt) {
  const view = new MapView({
    ...buildView('map', root),
    pool: rt.pool.client(),
    core: rt.core,
    onPick: (b, k, bStep, kStep) => host.pick((s) => rt.core.mapPick(s, b, k, bStep, kStep)),
    onStart: () => host.busy(),
    onReady: () => host.drawn(),
  });
  return {
    update: (s) => view.setState(s),
    resize: () => view.resize(),
    destroy: () => view.cancel(),
    probe: { canvas: () => view.render.canvas(), pixelOf: (b, k) => view.render.pixelOf(b, k) },
  };
}

function eigenRenderer(host, root, rt) {
  const parts = buildView('eigen', root);
  const { statusEl } = parts;
  const view = new EigenView(parts);
  const bar = new Progress(statusEl, 'Progress of the eigenvalue sweep');
  const sweeper = rt.pool.client();
  let current = null;
  return {
    update(s, prev) {
      current = s;
      host.busy();
      try {
        view.setSpectrum(rt.core.eigen(rt.core.stateRequests(s).eigen));
      } catch (err) {
        statusEl.textContent = `No spectrum: ${messageOf(err)}`;
      }
      view.setK(rt.core.kMark(s) ?? NaN);
      if (!changed(rt.core, prev, s, 'sweep')) {
        host.drawn();
        return;
      }
      sweepInto({ core: rt.core, client: sweeper, view, bar, statusEl, isCurrent: (x) => x === current, onDrawn: () => host.drawn(), onFail: (m) => host.failed(statusEl, m) }, s);
    },
    resize: () => view.resize(),
    destroy: () => sweeper.cancel(),
    probe: { canvases: () => view.canvases() },
  };
}

const RUN_VIEWS = { animation: AnimationView, energy: EnergyView, snapshots: SnapshotView };

/** The three views of a run: `kind` is 'animation', 'energy' or 'snapshots'. */
function runRenderer(kind) {
  return (host, root, rt) => {
    const parts = buildView(kind, root, { times: rt.defaults.snapshotLabels });
    const view = new RUN_VIEWS[kind](parts);
    // Every run view shows the run's progress (on the page, only the animation does).
    const statusEl = parts.statusEl ?? root.appendChild(h('p', { class: 'status-line' }));
    const bar = new Progress(statusEl, 'Progress of the simulation');
    const simulator = rt.pool.client();
    let current = null;
    return {
      update(s, prev) {
        current = s;
        if (!changed(rt.core, prev, s, 'simulation')) return;
        host.busy();
        statusEl.classList.remove('error-text');
        let verdict = null;
        try {
          verdict = rt.core.eigen(rt.core.stateRequests(s).eigen).verdict;
        } catch {
          // The run's own error, if any, is reported by runInto.
        }
        const onRun = (run) => {
          view.setRun(run, kind === 'energy' ? runLabel(s, verdict) : s.b);
          host.drawn();
        };
        const onFail = (message) => {
          view.clear?.(message, true);
          host.failed(statusEl, message);
        };
        runInto({ core: rt.core, client: simulator, bar, statusEl, isCurrent: (x) => x === current, onRun, onFail }, s);
      },
      resize: () => view.resize(),
      destroy() {
        view.pause?.();
        simulator.cancel();
      },
      probe: { animation: () => ({ time: view.time, index: view.index, playing: view.playing, centre: view.centre?.() }), canvas: () => parts.canvas ?? view.canvas() },
    };
  };
}

function verdictRenderer(host, root, rt) {
  const el = h('p', { class: 'verdict', role: 'status', 'aria-live': 'polite', 'aria-atomic': 'true' });
  root.append(el);
  return {
    update(s) {
      showVerdict(rt.core, el, s);
      host.drawn();
    },
    resize() {},
    destroy() {},
    probe: { verdict: () => el.dataset.verdict },
  };
}

function limitRenderer(host, root, rt) {
  const view = new LimitView({
    ...buildView('limit', root),
    runner: rt.pool.client(),
    core: rt.core,
    // A click sets b and the uniform k = kappa k_ref(N) of the current N (b alone for N = 1).
    onPick: (b, kappa) => host.pick((s) => rt.core.limitPick(s, b, kappa)),
    onStart: () => host.busy(),
    onReady: () => host.drawn(),
  });
  view.setActive(true);
  return {
    update(s) {
      view.setState(s);
    },
    resize: () => view.resize(),
    destroy: () => view.setActive(false),
    probe: { limit: () => view.summary() },
  };
}

/** The renderers by view name (every view of the page's list, embed::views, and verdict). */
export const RENDERERS = {
  map: mapRenderer,
  eigen: eigenRenderer,
  animation: runRenderer('animation'),
  energy: runRenderer('energy'),
  snapshots: runRenderer('snapshots'),
  limit: limitRenderer,
  verdict: verdictRenderer,
};

// ---------------------------------------------------------------------------------------------
// The element

let sheet = null;

function adoptStyles(shadow) {
  const text = stylesheet();
  if ('adoptedStyleSheets' in shadow && typeof CSSStyleSheet === 'function' && 'replaceSync' in CSSStyleSheet.prototype) {
    if (!sheet) {
      sheet = new CSSStyleSheet();
      sheet.replaceSync(text);
    }
    shadow.adoptedStyleSheets = [sheet];
  } else {
    shadow.append(h('style', {}, text));
  }
}

export class LinkfishView extends HTMLElement {
  static get observedAttributes() {
    return EMBED_KEYS;
  }

  constructor() {
    super();
    const shadow = this.attachShadow({ mode: 'open' });
    adoptStyles(shadow);
    this.errorsEl = h('ul', { class: 'errors', role: 'alert', hidden: true, part: 'errors' });
    this.loadingEl = h('p', { class: 'loading' }, 'Loading linkfish…');
    this.body = h('div', { class: 'body' });
    // The light DOM: fallback pictures (img, picture, figure, noscript) stay hidden while the
    // element draws; anything else (text swallowed by a self-closed <linkfish-view/>) shows.
    this.fallback = h('div', { class: 'light' }, h('slot'));
    shadow.append(h('div', { class: 'frame', part: 'frame' }, this.errorsEl, this.loadingEl, this.body, this.fallback));
    this.renderer = null;
    this.viewName = null;
    this.current = null;
    this.queued = false;
    this.observer = new ResizeObserver(debounce(() => this.renderer?.resize(), 120));
  }

  connectedCallback() {
    this.dataset.status ??= 'loading';
    this.observer.observe(this);
    this.schedule();
  }

  disconnectedCallback() {
    this.observer.disconnect();
    this.renderer?.destroy();
    this.renderer = null;
    this.viewName = null;
    this.current = null;
    this.body.replaceChildren();
  }

  attributeChangedCallback() {
    if (this.isConnected) this.schedule();
  }

  /** Several attributes set one after the other are applied together. */
  schedule() {
    if (this.queued) return;
    this.queued = true;
    queueMicrotask(() => {
      this.queued = false;
      this.refresh();
    });
  }

  /** The current state (as parseState returns it), or null before the first valid one. */
  get state() {
    return this.current ? JSON.parse(JSON.stringify(this.current)) : null;
  }

  /** The attributes as a query for the core (URLSearchParams encodes every value). */
  query() {
    const params = new URLSearchParams();
    for (const name of EMBED_KEYS) {
      if (this.hasAttribute(name)) params.set(name, this.getAttribute(name));
    }
    // Any other attribute but the link group's is the core's to name as unknown.
    for (const { name, value } of this.attributes) {
      if (!EMBED_KEYS.includes(name) && name !== 'linked' && !isGlobalAttribute(name)) params.append(name, value);
    }
    return params.toString();
  }

  async refresh() {
    let rt;
    try {
      rt = await startRuntime();
    } catch (err) {
      this.loadingEl.hidden = true;
      this.showErrors([{ field: 'linkfish', message: `could not start: ${messageOf(err)}` }]);
      this.showFallback();
      this.dataset.status = 'error';
      this.dataset.error = 'load';
      return;
    }
    if (!this.isConnected) return;
    this.loadingEl.hidden = true;
    if (!rt.theme) useFixedTheme((rt.theme = themeOf(this)));
    usePalette(rt.defaults, this.body);
    const { state, view, errors } = rt.core.parseEmbed(this.query());
    if (errors.length) {
      // The last good view (if any) stays; the errors say what was not applied.
      this.showErrors(errors);
      this.dataset.status = 'error';
      this.dataset.error = 'attribute';
      return;
    }
    this.showErrors([]);
    delete this.dataset.error;
    if (view !== this.viewName) {
      this.renderer?.destroy();
      this.body.replaceChildren();
      this.viewName = view;
      this.current = null;
      const make = RENDERERS[view];
      if (!make) {
        this.renderer = null;
        this.showErrors([{ field: 'view', message: `the view '${view}' is not available in this build of linkfish-view` }]);
        this.dataset.status = 'error';
        this.dataset.error = 'attribute';
        return;
      }
      this.renderer = make(this, this.body, rt);
    }
    if (!this.renderer) return;
    const prev = this.current;
    this.current = state;
    this.dataset.view = view;
    this.renderer.update(state, prev);
  }

  /**
   * Shows the light-DOM fallback. An image inside <noscript> (the way to keep it from being
   * downloaded when the element draws) is the author's markup as text here: it is parsed
   * (scripts in it never run) and put in place of the <noscript>.
   */
  showFallback() {
    for (const ns of [...this.querySelectorAll(':scope > noscript')]) {
      const doc = new DOMParser().parseFromString(ns.textContent, 'text/html');
      ns.replaceWith(...[...doc.body.childNodes].map((node) => document.importNode(node, true)));
    }
    this.fallback.classList.add('fallback-shown');
  }

  showErrors(errors) {
    // The core names the whole query "query"; here that is the element's attributes.
    this.errorsEl.replaceChildren(...errors.map((e) => h('li', {}, h('code', {}, e.field === 'query' ? 'attributes' : e.field), ': ', e.message)));
    this.errorsEl.hidden = errors.length === 0;
  }

  /** A computation for the view started. */
  busy() {
    this.dataset.status = 'computing';
  }

  /** The view is drawn (for a map: its first full refinement). */
  drawn() {
    this.dataset.status = 'ready';
    if (!this.dataset.firstDrawMs) this.dataset.firstDrawMs = String(Math.round(performance.now()));
    this.dispatchEvent(new CustomEvent('linkfish-drawn', { detail: { view: this.viewName }, bubbles: true, composed: true }));
  }

  failed(statusEl, message) {
    statusEl.textContent = message;
    statusEl.classList.add('error-text');
    this.dataset.status = 'error';
  }

  /**
   * The user picked a point on this element's view: `changesOf(state)` gives its URL keys for
   * this element's state (the core's mapPick or limitPick: b, and k for chains with joints,
   * rounded), set on this element and every element of its `linked` group.
   */
  pick(changesOf) {
    if (!this.current) return;
    const { b: bText, k: kText = null } = changesOf(this.current);
    const group = this.getAttribute('linked');
    const targets = group ? [...document.querySelectorAll('linkfish-view')].filter((el) => el.getAttribute('linked') === group) : [this];
    if (!targets.includes(this)) targets.push(this);
    for (const el of targets) {
      el.setAttribute('b', bText);
      if (kText !== null && (!el.current || el.current.links >= 2)) el.setAttribute('k', kText);
    }
    this.dispatchEvent(new CustomEvent('linkfish-pick', { detail: { b: Number(bText), k: kText !== null ? Number(kText) : null, linked: group }, bubbles: true, composed: true }));
  }

  /** For tests and benchmarks: the view's drawing surfaces and read-outs. */
  get probe() {
    return { build: BUILD, view: this.viewName, ...(this.renderer?.probe ?? {}) };
  }
}

if (typeof customElements !== 'undefined' && !customElements.get('linkfish-view')) {
  customElements.define('linkfish-view', LinkfishView);
}
