#!/usr/bin/env bash
# `npm run build`: installs what is missing (scripts/setup.sh), then builds the WebAssembly
# package for the page into www/pkg (linkfish.js, linkfish_bg.wasm, linkfish.d.ts).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"

bash scripts/setup.sh "$@"
echo "build: wasm-pack build --release --target web --out-dir www/pkg --out-name linkfish" >&2
wasm-pack build --release --target web --out-dir www/pkg --out-name linkfish
