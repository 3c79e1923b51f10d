//! # linkfish
//!
//! Stability of a passive, flexible swimmer: N identical rigid ellipses (semi-axes `a = 1` and
//! `b`) joined by hinges with torsional springs `k_j`, in ideal fluid with decoupled added mass,
//! after F. Jing and E. Kanso, "Stability of a submerged deformable body", ASME DETC2009-86911.
//!
//! The numerical core knows nothing of the web. One concept per module:
//!
//! * [`params`]: the model's parameters, paper units and the table of accepted ranges;
//! * [`kinematics`]: chain kinematics, link velocities and inertial poses;
//! * [`dynamics`]: locked mass matrix, equations of motion, energy and momentum;
//! * [`articulated`]: the same equations of motion in O(N) by the articulated-body algorithm;
//! * [`linearize`]: the exact Jacobian at the relative equilibrium of steady swimming;
//! * [`stability`]: eigenvalues with an iteration cap, verdict and growth rate;
//! * [`boundary`]: stable `k`-intervals located by root-finding;
//! * [`map`]: stability maps over a `(b, k)` grid and boundary curves;
//! * [`simulate`]: nonlinear simulation with an adaptive 8th-order integrator;
//! * [`hydro`]: the coupled added mass of N ellipses in potential flow (boundary integrals);
//! * [`contact`]: overlap of two links (the model has no contact; runs report it).
//! * [`limit`]: the stable region as `N -> infinity`: `k_ref(N)`, the ladder of chains and its
//!   extrapolation;
//! * [`continuum`]: the continuum limit as a free Euler-Bernoulli beam (Legendre Galerkin).
//! * [`request`]: requests from the CLI, JavaScript or a URL, validated into core types.
//! * [`state`]: the explorer page's state in a URL query, parsed and validated.
//! * [`embed`]: one embedded view (`<linkfish-view>`, `linkfish snapshot`): a page state and a view.
//!
//! The `wasm` module (only on `wasm32`) exposes the same capabilities to JavaScript, and the
//! `linkfish` binary is a thin command-line front end.

#![warn(missing_docs)]

pub mod articulated;
pub mod boundary;
pub mod contact;
pub mod continuum;
pub mod dynamics;
pub mod embed;
pub mod error;
pub mod hydro;
pub mod kinematics;
pub mod limit;
pub mod linearize;
pub mod map;
pub mod params;
pub mod request;
pub mod simulate;
pub mod stability;
pub mod state;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};
pub use params::{Hydro, Model, Stiffness};
