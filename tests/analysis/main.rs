//! Integration tests of the analysis layer (`src/analysis/`): the linearisation against the
//! paper's corrected two-link matrices, interval searches and their continuation in b against
//! independent searches, long-chain ends, the continuum limit, the paper's statements and the
//! nonlinear runs.
#![cfg(not(target_arch = "wasm32"))]

mod continuation;
mod continuum;
mod intervals_scan;
mod long_chain_ends;
mod paper;
mod simulation;
mod two_link_oracle;
