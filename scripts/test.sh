#!/usr/bin/env bash
# `npm test`: installs what is missing (scripts/setup.sh --browser), then runs every check in
# order and stops at the first failure:
#   1. cargo fmt --check
#   2. cargo clippy --all-targets -- -D warnings                         (native)
#   3. cargo clippy --lib --test wasm_node --target wasm32-unknown-unknown -- -D warnings
#      (wasm: the library and its Node test)
#   4. cargo test                                    (fails if no test at all was executed)
#   5. wasm-pack test --node -- --test wasm_node     (fails unless at least one test passed:
#      wasm-pack silently skips run_in_browser files and still exits 0)
#   6. scripts/wasm-build.sh                          (the page's wasm package, www/pkg)
#   7. node --test tests/browser/                    (headless Chromium against the built page and
#      the sample notes; one file at a time: each rebuilds dist/ in its before())
# Each step's output is also kept in target/test-logs/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"

logs=target/test-logs
total_steps=8
step_no=0
current=""
started=$(date +%s)

header() {
  step_no=$((step_no + 1))
  current=$1
  printf '\n==== [%d/%d] %s ====\n' "$step_no" "$total_steps" "$current"
}

fail() {
  printf '\n==== FAILED at step %d/%d: %s ====\n' "$step_no" "$total_steps" "$current"
  [ -n "${1:-}" ] && printf '%s\n' "$1"
  printf 'test.sh: FAILED (%s); see %s\n' "$current" "$logs"
  exit 1
}

# run LOGNAME CMD...: runs CMD, shows its output and keeps a copy in $logs/LOGNAME.log.
run() {
  local log="$logs/$1.log"
  shift
  local status=0
  "$@" 2>&1 | tee "$log" || status=$?
  [ "$status" = 0 ] || fail "command exited with status $status: $*"
}

strip_ansi() { sed 's/\x1b\[[0-9;]*[A-Za-z]//g' "$1"; }

# Sums the "N passed" / "N failed" counts of every libtest-style "test result:" line
# (cargo test and wasm-bindgen-test-runner both print them). Prints "PASSED FAILED".
libtest_counts() {
  strip_ansi "$1" | awk '
    /test result: [A-Za-z]+\. [0-9]+ passed; [0-9]+ failed/ {
      for (i = 1; i <= NF; i++) {
        if ($(i) ~ /^passed;?$/) p += $(i - 1)
        if ($(i) ~ /^failed;?$/) f += $(i - 1)
      }
    }
    END { printf "%d %d\n", p, f }'
}

# Reads the closing "pass N" / "fail N" lines of node's test runner (spec or TAP reporter).
node_counts() {
  strip_ansi "$1" | awk '
    /^(# |ℹ )pass [0-9]+$/ { p = $NF }
    /^(# |ℹ )fail [0-9]+$/ { f = $NF }
    END { printf "%d %d\n", p, f }'
}

header "setup: install what is missing (scripts/setup.sh --browser)"
bash scripts/setup.sh --browser || fail "scripts/setup.sh --browser failed"
mkdir -p "$logs"
rm -f "$logs"/*.log

header "cargo fmt --check"
run 01-fmt cargo fmt --check

header "cargo clippy --all-targets -- -D warnings"
run 02-clippy-native cargo clippy --all-targets -- -D warnings

header "cargo clippy --lib --test wasm_node --target wasm32-unknown-unknown -- -D warnings"
run 03-clippy-wasm cargo clippy --lib --test wasm_node --target wasm32-unknown-unknown -- -D warnings

header "cargo test"
run 04-cargo-test cargo test
read -r native_passed native_failed < <(libtest_counts "$logs/04-cargo-test.log")
echo "test.sh: cargo test: $native_passed passed, $native_failed failed"
[ $((native_passed + native_failed)) -ge 1 ] || fail "cargo test executed no test at all"

header "wasm-pack test --node -- --test wasm_node"
run 05-wasm-node wasm-pack test --node -- --test wasm_node
read -r wasm_passed wasm_failed < <(libtest_counts "$logs/05-wasm-node.log")
echo "test.sh: wasm tests under Node: $wasm_passed passed, $wasm_failed failed"
[ "$wasm_passed" -ge 1 ] || fail "wasm-pack test --node ran no test (a file marked run_in_browser is skipped silently under --node; tests/wasm_node.rs must not call wasm_bindgen_test_configure!(run_in_browser))"
[ "$wasm_failed" = 0 ] || fail "wasm tests under Node: $wasm_failed failed"

header "scripts/wasm-build.sh (wasm-pack build into www/pkg)"
run 06-wasm-build bash scripts/wasm-build.sh
for f in www/pkg/linkfish.js www/pkg/linkfish_bg.wasm; do
  [ -s "$f" ] || fail "wasm-pack build did not produce $f"
done

header "node --test tests/browser/  (headless Chromium)"
run 07-browser node --test --test-concurrency=1 --test-reporter=spec tests/browser/
read -r browser_passed browser_failed < <(node_counts "$logs/07-browser.log")
echo "test.sh: browser tests: $browser_passed passed, $browser_failed failed"
[ "$browser_passed" -ge 1 ] || fail "the browser tests ran no test"
[ "$browser_failed" = 0 ] || fail "browser tests: $browser_failed failed"

elapsed=$(( $(date +%s) - started ))
all_passed=$((native_passed + wasm_passed + browser_passed))
all_failed=$((native_failed + wasm_failed + browser_failed))
printf '\n==== all %d steps passed in %dm%02ds: cargo test %d, wasm under Node %d, browser %d ====\n' \
  "$total_steps" $((elapsed / 60)) $((elapsed % 60)) "$native_passed" "$wasm_passed" "$browser_passed"
printf 'summary: %d passed, %d failed\n' "$all_passed" "$all_failed"
