//! Rewrites `tests/golden/golden.json` from this build: `cargo run --example bless` (or
//! `npm run bless`), only after a deliberate change of the numbers (review the diff before
//! committing it). The cases are those `tests/api/golden.rs` and `tests/wasm_node.rs` check.

#[path = "../tests/golden/cases.rs"]
mod cases;

fn main() -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(&cases::compute())?;
    std::fs::write(cases::PATH, text)?;
    println!("wrote {}", cases::PATH);
    Ok(())
}
