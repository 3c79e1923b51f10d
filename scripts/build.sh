#!/usr/bin/env bash
# `npm run build`: installs what is missing (scripts/setup.sh), builds the WebAssembly package
# for the page into www/pkg (linkfish.js, linkfish_bg.wasm, linkfish.d.ts), then assembles the
# two shipped forms of the page (scripts/bundle.mjs):
#   dist/               a static site any host can serve (index.html, www/, www/pkg, www/vendor)
#   dist/linkfish.html  one self-contained file that also works opened from disk
#   dist/embed/         the <linkfish-view> element for course notes (docs/embedding.md)
#   dist/examples/      the sample notes (examples/notes.html) with the element
#   dist/npm/           the npm package (npm pack dist/npm)
# and copies uPlot from node_modules into www/vendor/ for the page served from the repository.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"

bash scripts/setup.sh "$@"
echo "build: scripts/wasm-build.sh" >&2
bash scripts/wasm-build.sh
echo "build: node scripts/bundle.mjs" >&2
node scripts/bundle.mjs
