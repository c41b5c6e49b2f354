#!/usr/bin/env bash
# SPDX-License-Identifier: MIT OR Apache-2.0
# Reliability checks of issue 8 (docs/reliability.md): Miri on the C ABI's unit tests, the C,
# C++ and Fortran programs under valgrind, the fuzz targets for a bounded time each (built with
# the flags cargo-fuzz passes, without needing cargo-fuzz itself), and the saved fuzz inputs
# replayed on stable. Run from anywhere: `bash .ci/reliability.sh`. Exits non-zero on the first
# failure. Each step prints its wall time.
#
# GB_FUZZ_SECONDS (default 12) is the time per fuzz target (five targets: about a minute in all).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never RUST_BACKTRACE=0
T0=$(date +%s)
LAST=$T0
step() {
  local now; now=$(date +%s)
  if [ "$LAST" != "$T0" ] || [ "$now" != "$T0" ]; then printf '[rel] (%ss)\n' "$((now - LAST))"; fi
  LAST=$now
  printf '\n[rel] ==== %s\n' "$*"
}

step "setup (shared with .ci/run: rust targets, compilers, Miri) and valgrind"
source .ci/setup.sh
if ! command -v valgrind >/dev/null 2>&1; then
  echo "[rel] apt-get install valgrind"
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends valgrind >/dev/null
fi
rustup toolchain list | grep -q '^nightly' || { echo "[rel] FAILED: no nightly toolchain (Miri and the fuzz build need it)"; exit 1; }

step "Miri: the C ABI's unit tests (every entry point through raw pointers, snapshots included)"
if [ "${GB_HAVE_MIRI:-0}" = 1 ]; then
  # (libm/force-soft-floats: Miri rejects the inline asm of libm's hardware sqrt; .ci/run.)
  cargo +nightly miri test -q -p granbed-ffi --features libm/force-soft-floats
else
  echo "[rel] FAILED: Miri could not be set up (see the setup warnings)"; exit 1
fi

step "valgrind: C, C++ and Fortran programs (drivers, bad input, snapshots), zero reports"
cargo test -q --release -p granbed-tests --test c_abi -- --ignored valgrind_reports_nothing

step "fuzz targets: build with cargo-fuzz's flags (nightly, libFuzzer, ASan, debug assertions)"
TRIPLE=$(rustc -vV | sed -n 's/^host: //p')
FUZZ_FLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing \
-Cllvm-args=-simplifycfg-branch-fold-threshold=0 -Zsanitizer=address \
-Cllvm-args=-sanitizer-coverage-stack-depth -Cdebug-assertions -Ccodegen-units=1"
# The flags cargo-fuzz 0.13.2 passes for `cargo fuzz build` (its src/project.rs, in its order;
# without -O, so with debug assertions and overflow checks), and its ASAN_OPTIONS at run time;
# --target keeps the flags off build scripts, as cargo-fuzz does. Saves installing cargo-fuzz
# (3.5 min) on every CI machine.
RUSTFLAGS="$FUZZ_FLAGS" cargo +nightly build -q --manifest-path fuzz/Cargo.toml --target "$TRIPLE" \
  --release --config 'profile.release.debug="line-tables-only"' --bins
BIN="fuzz/target/$TRIPLE/release"

step "fuzz targets: ${GB_FUZZ_SECONDS:-12} s each from the committed corpus"
# A fixed libFuzzer seed (GB_FUZZ_SEED, default 1): the bounded run explores the same inputs on
# every CI machine (a faster one goes further along the same sequence), so a CI verdict can be
# reproduced; new ground is covered by the long runs by hand (docs/reliability.md), with
# random seeds. Random seeds here found F14 and F15 on two consecutive CI runs.
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
for t in defs sequence snapshot cd cd_abi; do
  mkdir -p "$WORK/corpus/$t" "$WORK/artifacts/$t"
  cp fuzz/corpus/$t/* "$WORK/corpus/$t/"
  if ! ASAN_OPTIONS=detect_odr_violation=0 "$BIN/$t" -seed="${GB_FUZZ_SEED:-1}" -max_total_time="${GB_FUZZ_SECONDS:-12}" -timeout=20 -rss_limit_mb=2048 \
      -artifact_prefix="$WORK/artifacts/$t/" -print_final_stats=1 "$WORK/corpus/$t" \
      > "$WORK/$t.log" 2>&1; then
    tail -n 60 "$WORK/$t.log"
    echo "[rel] FAILED: fuzz target $t found a crash or a timeout; the input is above (base64)."
    echo "[rel] Reproduce: save it under fuzz/regressions/$t/ and run the replay test (docs/reliability.md)."
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$WORK/$t.log")
  cov=$(grep -o 'cov: [0-9]*' "$WORK/$t.log" | tail -1)
  echo "[rel] $t: ${runs:-?} executions, $cov, no crash"
done

step "fuzz inputs replayed on stable (corpus and regressions, no libFuzzer); fuzz crate fmt and clippy"
cargo test -q --release --manifest-path fuzz/Cargo.toml
cargo fmt --manifest-path fuzz/Cargo.toml -- --check
cargo clippy -q --manifest-path fuzz/Cargo.toml --all-targets -- -D warnings

step "done"
echo "[rel] reliability checks passed in $(( $(date +%s) - T0 )) s"
