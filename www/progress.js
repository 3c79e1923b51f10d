// A progress bar for work that may take a while: it appears only once the work has run for
// half a second, shows a fraction when one is known (indeterminate until then), and goes when
// the work ends.

/** The bar appears when the work runs longer than this. */
const DELAY_MS = 500;

export class Progress {
  /** A hidden bar put before `el`, named `label` for assistive technology. */
  constructor(el, label, className = 'progress') {
    this.el = document.createElement('progress');
    this.el.className = className;
    this.el.max = 1;
    this.el.hidden = true;
    this.el.setAttribute('aria-label', label);
    el.before(this.el);
    this.timer = 0;
  }

  /** Work started: the bar shows, indeterminate, if it is still running after DELAY_MS. */
  start() {
    clearTimeout(this.timer);
    this.el.hidden = true;
    this.el.removeAttribute('value');
    this.timer = setTimeout(() => {
      this.el.hidden = false;
    }, DELAY_MS);
  }

  /** The fraction done, in [0, 1]. */
  set(fraction) {
    this.el.value = Math.max(0, Math.min(1, fraction));
  }

  end() {
    clearTimeout(this.timer);
    this.el.hidden = true;
  }
}
