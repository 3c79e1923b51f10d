//! # linkfish
//!
//! Stability of a passive, flexible swimmer: N identical rigid ellipses (semi-axes `a = 1` and
//! `b`) joined by hinges with torsional springs `k_j`, in ideal fluid with decoupled added mass,
//! after F. Jing and E. Kanso, "Stability of a submerged deformable body", ASME DETC2009-86911.
//!
//! Three layers, dependencies one way (each uses only the layers above it in this list):
//!
//! * [`model`]: the chain and its motion ([`params`], [`kinematics`], [`dynamics`],
//!   [`articulated`], [`hydro`], [`contact`]);
//! * [`analysis`]: what is computed from the model ([`linearize`], [`stability`],
//!   [`boundary`], [`map`], [`tracks`], [`simulate`], [`limit`], [`continuum`], [`paper`]);
//! * [`api`]: the adapters' contract ([`request`], [`output`], [`state`], [`embed`], and the `wasm`
//!   binding on `wasm32`), which the `linkfish` binary (a thin command-line front end) and the
//!   page use.
//!
//! [`error`] holds the one error type of every layer.
//!
//! Every module is also re-exported at the crate root (`linkfish::params`,
//! `linkfish::boundary`, ...): those short paths are the stable public paths, used by the tests,
//! the benchmarks and the binary; the layered paths (`linkfish::model::params`, ...) name the
//! same modules.

#![warn(missing_docs)]

pub mod analysis;
pub mod api;
pub mod error;
pub mod model;

pub use analysis::{
    boundary, continuum, free_chain, krein, limit, linearize, map, paper, pencil, simulate,
    stability, tracks,
};
pub use api::{embed, output, request, state};
pub use model::{articulated, contact, dynamics, hydro, kinematics, params};

#[cfg(target_arch = "wasm32")]
pub use api::wasm;

pub use error::{Error, Result};
pub use params::{Hydro, Model, Stiffness};
