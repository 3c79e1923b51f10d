//! Integration tests of the adapters (`src/api/` and the `linkfish` command line): the CLI's
//! contract, `linkfish figures`, the fuzz harnesses of the three input parsers, and the golden
//! cases shared with the wasm tests (`tests/wasm_node.rs`).
#![cfg(not(target_arch = "wasm32"))]

mod cli;
mod figures;
mod fuzz;
mod golden;
