#!/usr/bin/env bash
# The one place that holds the command building the page's WebAssembly package into www/pkg/
# (linkfish.js, linkfish_bg.wasm, linkfish.d.ts): scripts/build.sh, scripts/test.sh and
# bench/run.sh call it. Needs the tools of scripts/setup.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"
exec wasm-pack build --release --target web --out-dir www/pkg --out-name linkfish
