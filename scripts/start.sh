#!/usr/bin/env bash
# `npm start`: installs what is missing, builds the WebAssembly package into www/pkg, then
# serves the repository root on http://127.0.0.1:${PORT:-8080}/ (loopback only).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"

bash scripts/build.sh
exec node scripts/serve.mjs
