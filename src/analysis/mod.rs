//! The analyses of the model: linearisation, stability, maps, boundaries, simulation and the
//! limit of long chains. They depend on [`crate::model`] only, never on the adapters.
//!
//! * [`linearize`]: the exact Jacobian at the relative equilibrium of steady swimming;
//! * [`stability`]: eigenvalues with an iteration cap, verdict and growth rate;
//! * [`boundary`]: stable `k`-intervals located by root-finding;
//! * [`free_chain`]: the spectrum of the free chain (`k = 0`) in closed form;
//! * [`krein`]: the Hamiltonian form of the linearisation and the Krein-collision test of
//!   flutter ends;
//! * [`pencil`]: shifted solves and determinants of the Jacobian through its second-order
//!   structure (one factorisation of size N + 1 instead of 2N);
//! * [`banded`]: the same solves and determinants in link coordinates, where the system is
//!   banded (`O(N)` per shift);
//! * [`map`]: stability maps over a `(b, k)` grid and boundary curves;
//! * [`closed_form`]: the closed-form stability test of the maps of N = 2 and 3 links;
//! * [`tracks`]: the boundary curves' intervals joined into the region's edges;
//! * [`simulate`]: nonlinear simulation with an adaptive 8th-order integrator;
//! * [`limit`]: the stable region as `N -> infinity`: `k_ref(N)`, the ladder of chains and its
//!   extrapolation;
//! * [`continuum`]: the continuum limit as a free Euler-Bernoulli beam (Legendre Galerkin);
//! * [`paper`]: the paper's parameter sets and stated verdicts, the page's presets and default
//!   state.

pub mod banded;
pub mod boundary;
pub mod closed_form;
pub mod continuum;
pub(crate) mod dop853;
pub mod free_chain;
// Van Loan's square-reduced eigen-solve: measured against the dense solve and kept as the
// tests' independent cross-check of its verdicts (see its module docs for why the maps do not
// use it).
#[cfg(test)]
pub(crate) mod hamiltonian;
pub mod krein;
pub mod limit;
pub mod linearize;
pub mod map;
pub mod paper;
pub mod pencil;
pub(crate) mod schur;
pub mod simulate;
pub mod stability;
pub mod tracks;
