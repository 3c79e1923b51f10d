//! The adapters' contract: what the CLI, the wasm binding and the page hand to the core.
//!
//! Requests are validated by the core's constructors; this layer only names the fields and
//! converts. The page's URL state is parsed here too, so that a link, a typed value and the CLI
//! accept exactly the same values.
//!
//! * [`request`]: requests from the CLI, JavaScript or a URL, validated into core types;
//! * [`state`]: the explorer page's state in a URL query, parsed and validated;
//! * [`output`]: the results handed out, one serde type each, printed by the CLI as JSON and
//!   handed to JavaScript as objects with typed arrays;
//! * [`embed`]: one embedded view (`<linkfish-view>`, `linkfish snapshot`): a page state and a
//!   view;
//! * `wasm` (only on `wasm32`): the JavaScript binding, one-line delegations to the above.

pub mod embed;
pub mod output;
pub mod request;
pub mod state;

#[cfg(target_arch = "wasm32")]
pub mod wasm;
