//! Integration tests of the model layer (`src/model/`): the articulated-body dynamics against
//! the dense oracle, the coupled added mass against independent solutions, and the model's
//! invariants on random inputs.
#![cfg(not(target_arch = "wasm32"))]

mod articulated_oracle;
mod hydro;
mod invariants;
