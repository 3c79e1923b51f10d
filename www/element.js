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
// The views are the explorer's own, set up by its renderers (renderers.js), in the element's
// shadow root.
// This module is only used bundled (scripts/bundle.mjs writes linkfish-view.js and
// linkfish-view.inline.js): './env.js' is then www/env-embed.js, and uPlot is inside the bundle.
import * as core from './pkg/linkfish.js';
import { BUILD, EMBED_KEYS, stylesheet, wasmModule } from './env.js';
import { themeOf, useFixedTheme, usePalette } from './colors.js';
import { errorItems } from './describe.js';
import { debounce, h, messageOf } from './format.js';
import { RENDERERS, StateResults } from './renderers.js';
import { SharedPool, workerCount } from './scheduler.js';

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

/** The renderers by view name (renderers.js, the page's too). */
export { RENDERERS };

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
      this.refuse([{ field: 'linkfish', message: `could not start: ${messageOf(err)}` }], 'load');
      this.showFallback();
      return;
    }
    if (!this.isConnected) return;
    this.loadingEl.hidden = true;
    if (!rt.theme) useFixedTheme((rt.theme = themeOf(this)));
    usePalette(rt.defaults, this.body);
    const { state, view, errors } = rt.core.parseEmbed(this.query());
    if (errors.length) {
      // The last good view (if any) stays; the errors say what was not applied.
      this.refuse(errors);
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
        this.refuse([{ field: 'view', message: `the view '${view}' is not available in this build of linkfish-view` }]);
        return;
      }
      // Its own computations: an element shows one view.
      this.renderer = make(this.body, { ...rt, results: new StateResults(rt.core, rt.pool), host: this, page: false });
    }
    if (!this.renderer) return;
    this.current = state;
    this.dataset.view = view;
    this.renderer.update(state);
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

  /** Shows `errors` and marks the element as refusing its attributes (`why`: or failing to load). */
  refuse(errors, why = 'attribute') {
    this.showErrors(errors);
    this.dataset.status = 'error';
    this.dataset.error = why;
  }

  showErrors(errors) {
    // The core names the whole query "query"; here that is the element's attributes.
    this.errorsEl.replaceChildren(...errorItems(errors, (field) => (field === 'query' ? 'attributes' : field)));
    this.errorsEl.hidden = errors.length === 0;
  }

  /** A computation for the view started (renderers.js: the host's busy, drawn and failed). */
  busy() {
    this.dataset.status = 'computing';
  }

  /** The view is drawn (for a map: its first full refinement). */
  drawn() {
    this.dataset.status = 'ready';
    if (!this.dataset.firstDrawMs) this.dataset.firstDrawMs = String(Math.round(performance.now()));
    this.dispatchEvent(new CustomEvent('linkfish-drawn', { detail: { view: this.viewName }, bubbles: true, composed: true }));
  }

  failed() {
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
    const canvases = () => this.renderer?.canvases() ?? [];
    return { build: BUILD, view: this.viewName, canvases, canvas: () => canvases()[0], ...(this.renderer?.probe ?? {}) };
  }
}

if (typeof customElements !== 'undefined' && !customElements.get('linkfish-view')) {
  customElements.define('linkfish-view', LinkfishView);
}
