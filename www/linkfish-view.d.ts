// Types of the <linkfish-view> element's module (linkfish-view.js, package export
// "linkfish/element"). The wasm API's own types are in linkfish.d.ts (wasm-bindgen's).
import type * as linkfish from './linkfish.js';

/** The state of an element, as the core's parseState / parseEmbed return it (its serde type's declaration). */
export type LinkfishState = linkfish.PageState;

/** Attributes that carry the state: the explorer URL's keys, the core's `embedKeys()` but `view`. */
export declare const STATE_ATTRIBUTES: readonly string[];

/**
 * `<linkfish-view view="map" n="2" b="0.2" k="0.4" linked="group">`: one view of linkfish.
 * Attributes: the state keys above, `view` (map, eigen, animation, energy, snapshots, verdict;
 * default map) and `linked` (a group name: a pick on one map sets b and k on the whole group).
 * Events (bubbling, composed): `linkfish-pick` ({b, k, linked}) and `linkfish-drawn` ({view}).
 * `data-status` on the element: loading, computing, ready or error.
 */
export declare class LinkfishView extends HTMLElement {
  static readonly observedAttributes: string[];
  /** The validated state now shown, or null before the first valid one. */
  readonly state: LinkfishState | null;
  /** A pick on its view: sets the keys `changesOf(state)` gives (mapPick, limitPick) here and on its group. */
  pick(changesOf: (state: LinkfishState) => { b: string; k?: string | null }): void;
}

/** Resolves to the wasm API, initialised once and shared by every element of the page. */
export declare function ready(): Promise<typeof linkfish>;

/** The view renderers by name (an extension point for views added later). */
export declare const RENDERERS: Record<string, unknown>;

declare global {
  interface HTMLElementTagNameMap {
    'linkfish-view': LinkfishView;
  }
  interface HTMLElementEventMap {
    'linkfish-pick': CustomEvent<{ b: number; k: number | null; linked: string | null }>;
    'linkfish-drawn': CustomEvent<{ view: string }>;
  }
}
