#!/usr/bin/env bash
# Installs, once and idempotently, everything `npm start` and `npm test` need beyond the stock
# Rust toolchain, Node and npm:
#   - the rustfmt and clippy components, if the toolchain lacks them (rustup)
#   - the wasm32-unknown-unknown target (rustup)
#   - wasm-bindgen-cli at exactly the version pinned in Cargo.toml (cargo install)
#   - wasm-pack (cargo install; the npm package downloads a binary and cannot be used offline)
#   - the npm packages of package-lock.json (npm ci)
#   - with --browser: Debian's chromium and chromium-driver (apt-get, as root)
# Each install is announced; steps already satisfied are skipped silently.
# Scripts that call this one must themselves put "$HOME/.cargo/bin" on PATH (an export here
# does not reach the caller); scripts/build.sh and scripts/test.sh do.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

want_browser=0
for arg in "$@"; do
  case "$arg" in
    --browser) want_browser=1 ;;
    -h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup: unknown option $arg" >&2; exit 2 ;;
  esac
done

export PATH="$HOME/.cargo/bin:$PATH"
say() { printf 'setup: %s\n' "$*" >&2; }
first_time_warned=0
first_time() {
  if [ "$first_time_warned" = 0 ]; then
    say "installing what is missing; the first run on a fresh machine takes several minutes (10 or more)."
    first_time_warned=1
  fi
}

need() {
  command -v "$1" >/dev/null 2>&1 || { say "error: '$1' is not on PATH; install it first ($2)."; exit 1; }
}
need cargo "the stock Rust toolchain via rustup"
need rustup "the stock Rust installer, rustup"
need node "Node.js 20 or newer"
need npm "npm, which ships with Node.js"

node_major=$(node -p 'process.versions.node.split(".")[0]')
if [ "$node_major" -lt 20 ]; then
  say "error: Node.js 20 or newer is needed, found $(node --version)."
  exit 1
fi

# 1. rustfmt and clippy (part of rustup's default profile, but a minimal profile lacks them).
missing_components=()
cargo fmt --version >/dev/null 2>&1 || missing_components+=(rustfmt)
cargo clippy --version >/dev/null 2>&1 || missing_components+=(clippy)
if [ "${#missing_components[@]}" -gt 0 ]; then
  first_time
  say "adding the Rust components ${missing_components[*]} (rustup component add ${missing_components[*]})"
  rustup component add "${missing_components[@]}"
fi

# 2. The wasm target.
if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  first_time
  say "adding the Rust target wasm32-unknown-unknown (rustup target add wasm32-unknown-unknown)"
  rustup target add wasm32-unknown-unknown
fi

# 3. wasm-bindgen-cli, exactly the version Cargo.toml pins for wasm-bindgen (with `=`, in any
#    dependency table), as `cargo metadata` reads it (no resolution, no network).
bindgen_version=$(cargo metadata --format-version 1 --no-deps | node -e '
  const pkg = JSON.parse(require("fs").readFileSync(0, "utf8")).packages.find((p) => p.name === "linkfish");
  const dep = pkg.dependencies.find((d) => d.name === "wasm-bindgen");
  const pin = dep && /^=\s*(\d+\.\d+\.\d+)$/.exec(dep.req);
  console.log(pin ? pin[1] : "");')
if [ -z "$bindgen_version" ]; then
  say "error: Cargo.toml must pin wasm-bindgen with '=' (for example wasm-bindgen = \"=0.2.130\"),"
  say "       so that the wasm-bindgen-cli installed here matches Cargo.lock exactly."
  exit 1
fi
have_bindgen=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
have_runner=$(wasm-bindgen-test-runner --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have_bindgen" != "$bindgen_version" ] || [ "$have_runner" != "$bindgen_version" ]; then
  first_time
  if [ -n "$have_bindgen" ]; then
    say "replacing wasm-bindgen-cli $have_bindgen with $bindgen_version, the version Cargo.toml pins"
  fi
  say "building wasm-bindgen-cli $bindgen_version from crates.io (cargo install wasm-bindgen-cli --version $bindgen_version; about 3 minutes)"
  # No --locked: the CLI's own lockfile names a crate version the registry here lacks.
  cargo install wasm-bindgen-cli --version "$bindgen_version" --force
fi

# 4. wasm-pack, built from crates.io.
wasm_pack_version=0.15.1
if ! wasm-pack --version >/dev/null 2>&1; then
  first_time
  say "building wasm-pack $wasm_pack_version from crates.io (cargo install wasm-pack --version $wasm_pack_version; about 5 minutes)"
  cargo install wasm-pack --version "$wasm_pack_version"
fi

# 5. npm packages, whenever node_modules is missing or older than package-lock.json.
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  first_time
  say "installing the npm packages of package-lock.json (npm ci)"
  npm ci --no-audit --no-fund
fi

# 6. Chromium and its driver for the browser tests.
if [ "$want_browser" = 1 ]; then
  if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
      first_time
      say "installing Debian's chromium and chromium-driver (apt-get update && apt-get install -y chromium chromium-driver; a few minutes)"
      export DEBIAN_FRONTEND=noninteractive
      apt-get update -q
      apt-get install -y -q chromium chromium-driver
    else
      say "error: the browser tests need Debian's headless Chromium (/usr/bin/chromium) and its"
      say "       driver (/usr/bin/chromedriver), and only root can install them. Run:"
      printf '\n    sudo apt-get update && sudo apt-get install -y chromium chromium-driver\n\n' >&2
      say "then run this command again."
      exit 1
    fi
  fi
fi
