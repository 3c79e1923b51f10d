// One-click presets reproducing the paper's Figs. 2 to 6 with its parameters and initial
// conditions (Jing & Kanso, DETC2009-86911). `expect` is the verdict the paper states;
// `compare` lists the stiffnesses whose runs the paper's Figs. 4a and 6a draw together, which
// the energy plot then shows beside the current one.

const TWO = 'n=2&b=0.2&theta0=0.001&speed=1&t=50&bmin=0.01&bmax=1.5&kmin=0';
const FIG4_K = [0.2, 0.4, 0.6];
const FIG6_K = [0.4, 0.8, 1.2];
const THREE = 'n=3&b=0.2&theta0=0.01,-0.02&speed=1&t=100&bmin=0.01&bmax=1.5&kmin=0&kmax=3';

export const PRESETS = [
  {
    id: 'fig2',
    figure: 'Fig. 2',
    label: 'eigenvalues against k, N = 2, b = 0.2',
    query: `${TWO}&k=0.4&kmax=1`,
    expect: 'stable',
  },
  { id: 'fig3', figure: 'Fig. 3', label: '(b, k) map, two links', query: `${TWO}&k=0.4&kmax=2`, expect: 'stable' },
  { id: 'fig4-k0.2', figure: 'Fig. 4', label: 'N = 2, k = 0.2 (unstable)', query: `${TWO}&k=0.2&kmax=2`, expect: 'flutter', compare: FIG4_K },
  { id: 'fig4-k0.4', figure: 'Fig. 4', label: 'N = 2, k = 0.4 (stable)', query: `${TWO}&k=0.4&kmax=2`, expect: 'stable', compare: FIG4_K },
  { id: 'fig4-k0.6', figure: 'Fig. 4', label: 'N = 2, k = 0.6 (unstable)', query: `${TWO}&k=0.6&kmax=2`, expect: 'divergence', compare: FIG4_K },
  { id: 'fig5', figure: 'Fig. 5', label: '(b, k) map, three links', query: `${THREE}&k=0.8`, expect: 'stable' },
  { id: 'fig6-k0.4', figure: 'Fig. 6', label: 'N = 3, k = 0.4 (unstable)', query: `${THREE}&k=0.4`, expect: 'flutter', compare: FIG6_K },
  { id: 'fig6-k0.8', figure: 'Fig. 6', label: 'N = 3, k = 0.8 (stable)', query: `${THREE}&k=0.8`, expect: 'stable', compare: FIG6_K },
  { id: 'fig6-k1.2', figure: 'Fig. 6', label: 'N = 3, k = 1.2 (unstable)', query: `${THREE}&k=1.2`, expect: 'divergence', compare: FIG6_K },
];
