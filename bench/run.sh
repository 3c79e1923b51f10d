#!/usr/bin/env bash
# `npm run bench`: builds what the benchmarks need, runs every case side by side and writes
# BENCHMARKS.md (median figures, the machine, the versions, the targets met or not).
#
#   npm run bench              the full suite (about 10 minutes on 2 cores); writes BENCHMARKS.md
#   npm run bench -- --quick   a smoke test of the suite (tiny grids, one repetition); writes
#                              target/bench-results-quick/ and leaves BENCHMARKS.md and
#                              target/bench-results/ (the full run's raw results) alone
#
# Steps, each announced on stderr:
#   1. scripts/setup.sh: installs what is missing (wasm target, wasm-bindgen-cli, wasm-pack, npm)
#   2. cargo build --release                            the library and the linkfish CLI
#      (all cargo builds of the suite go to target/bench-build, its own CARGO_TARGET_DIR)
#   3. cargo bench --bench native --no-run              bench/native.rs, release settings
#   4. wasm-pack build --release --target nodejs --out-dir target/bench-pkg
#   5. scripts/wasm-build.sh (the page's wasm package), and uPlot copied into www/vendor
#      (node scripts/bundle.mjs --vendor; without it the page of a fresh clone has no plots and
#      the page case measures nothing)
#   6. the Python environment target/bench-venv: created with python3 -m venv if missing, then
#      pip install -r bench/requirements.txt whenever the pins differ from the installed ones
#   7. the cases (the coupled hydrodynamics among them): native (bench/native.rs), wasm in
#      Node (bench/wasm.mjs), numpy and scipy
#      (bench/baseline.py; OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE unset for it, so that
#      OpenBLAS picks its kernel itself), the page in headless Chromium (bench/page.mjs)
#   8. node bench/report.mjs writes the report from target/bench-results/*.json
# Nothing here asserts a time; a case that cannot run is reported as not measured.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"
# The suite's own build directory: builds started by others in target/ can neither block nor
# race with it (cargo misses a source edited while another build of it runs).
export CARGO_TARGET_DIR="$PWD/target/bench-build"

quick=()
for arg in "$@"; do
  case "$arg" in
    --quick) quick=(--quick) ;;
    -h|--help) sed -n '2,22p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench: unknown option $arg" >&2; exit 2 ;;
  esac
done

out=target/bench-results
[ ${#quick[@]} -gt 0 ] && out=target/bench-results-quick
venv=target/bench-venv
started=$(date +%s)
say() { printf 'bench: %s\n' "$*" >&2; }
# Each step's start and the load average then, into $out/steps.jsonl: the load before and
# after the run miss another program that ran during part of it.
step() {
  local now load
  now=$(date +%s)
  load=$(cut -d' ' -f1 /proc/loadavg)
  say "[$((now - started))s] $* (load $load)"
  printf '{"at": %s, "load": %s, "step": "%s"}\n' "$((now - started))" "$load" "${*//\"/\'}" >>"$out/steps.jsonl"
}

mkdir -p "$out"
rm -f "$out"/*.json "$out"/steps.jsonl
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
# A fingerprint of the sources, to tell whether they changed while the suite ran (the builds
# and the runs must see the same code for the figures to be side by side).
src_hash() { find src Cargo.toml Cargo.lock -type f -print0 | sort -z | xargs -0 sha1sum | sha1sum | cut -c1-12; }
hash_before=$(src_hash)

step "installing whatever is missing (scripts/setup.sh)"
bash scripts/setup.sh

step "building the library and the CLI (cargo build --release)"
cargo build --release

step "building the native benchmark (cargo bench --bench native --no-run)"
cargo bench --bench native --no-run

step "building the wasm package for Node (wasm-pack build --release --target nodejs --out-dir target/bench-pkg)"
wasm-pack build --release --target nodejs --out-dir target/bench-pkg

step "building the page's wasm package (scripts/wasm-build.sh)"
bash scripts/wasm-build.sh
step "copying uPlot into www/vendor for the page (node scripts/bundle.mjs --vendor)"
node scripts/bundle.mjs --vendor

if [ ! -x "$venv/bin/python" ]; then
  step "creating the Python environment $venv (python3 -m venv $venv)"
  python3 -m venv "$venv"
fi
if ! cmp -s bench/requirements.txt "$venv/.bench-requirements" \
  || ! "$venv/bin/python" -c 'import numpy, scipy, threadpoolctl' >/dev/null 2>&1; then
  step "installing numpy, scipy and threadpoolctl at the versions pinned in bench/requirements.txt into $venv (pip install -r bench/requirements.txt)"
  "$venv/bin/python" -m pip install --disable-pip-version-check -q -r bench/requirements.txt
  cp bench/requirements.txt "$venv/.bench-requirements"
fi

native() { cargo bench -q --bench native -- "$1" --dir "$out" --out "$out/native_$1.json" "${quick[@]}"; }
# The CLI as a user runs it: `linkfish simulate` at N = 64 to t = 50 (wall and CPU seconds).
timed_cli() {
  local theta0 t0 t1
  theta0=$(printf '0.001%.0s,' $(seq 63)); theta0=${theta0%,}
  local TIMEFORMAT='%R %U'
  { time "$CARGO_TARGET_DIR/release/linkfish" simulate --links 64 --b 0.2 --k 330 \
      --theta0 "$theta0" --t-end 50 --samples 2001 >"$out/cli_run.json" 2>/dev/null; } \
    2>"$out/cli_time.txt" || say "the CLI run failed"
  read -r t0 t1 <"$out/cli_time.txt" || true
  printf '{"command": "linkfish simulate --links 64 --b 0.2 --k 330 --theta0 0.001,... --t-end 50 --samples 2001", "wall_s": %s, "user_s": %s}\n' \
    "${t0:-null}" "${t1:-null}" >"$out/native_cli.json"
}
python_() {
  env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE PYTHONDONTWRITEBYTECODE=1 "$venv/bin/python" bench/baseline.py "$1" \
    --dir "$out" --out "$out/py_$1.json" "${quick[@]}"
}
# Every wasm case in 3 fresh processes (bench/wasm.mjs), the coupled maps in one (informational).
wasm() { node bench/wasm.mjs "$1" --pkg target/bench-pkg --out "$out/wasm_$1.json" "${quick[@]}" "${@:2}"; }

step "case 1, maps: native linkfish"
native maps
step "case 1, maps: wasm linkfish in Node"
wasm maps
step "case 1, maps: exporting A0(b), A1(b) and linkfish's verdicts for the numpy grids"
native export
step "case 1, maps: numpy baselines (batched numpy.linalg.eigvals)"
python_ env
python_ maps
step "case 2, boundaries: native"
native boundaries
step "case 2, boundaries: wasm in Node"
wasm boundaries
step "case 3, simulation: native"
native sim
step "case 3, simulation: wasm in Node"
wasm sim
step "case 3, simulation: scipy.integrate.solve_ivp on the numpy model (bench/chain_model.py)"
python_ sim
step "case 4, page: headless Chromium"
if [ -x /usr/bin/chromium ]; then
  node bench/page.mjs --out "$out/page.json" "${quick[@]}" || say "the page case failed; reported as not measured"
else
  say "not measured: /usr/bin/chromium is missing (scripts/setup.sh --browser installs it)"
fi
step "case 5, scaling against N: native"
native scaling
step "case 6, the equations of motion against N and the N = 64 run: native"
native rhs
native long
timed_cli
step "case 7, coupled hydrodynamics: native and wasm in Node"
native coupled
wasm coupled --procs 1

ended=$(date +%s)
cat >"$out/run.json" <<EOF
{"started": $started, "ended": $ended, "quick": $([ ${#quick[@]} -gt 0 ] && echo true || echo false),
 "load_before": "$load_before", "load_after": "$(cut -d' ' -f1-3 /proc/loadavg)",
 "src_before": "$hash_before", "src_after": "$(src_hash)"}
EOF
if [ ${#quick[@]} -gt 0 ]; then
  report=$out/BENCHMARKS.quick.md
else
  report=BENCHMARKS.md
fi
step "writing $report (node bench/report.mjs)"
node bench/report.mjs --dir "$out" --out "$report"
say "done in $(( $(date +%s) - started ))s; raw results in $out/"
