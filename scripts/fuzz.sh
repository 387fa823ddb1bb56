#!/usr/bin/env bash
# Fuzzing: builds the cargo-fuzz targets of fuzz/ and runs each for ${FUZZ_SECONDS:-60} seconds
# (README.md, "Fuzzing"). Exits non-zero as soon as a target crashes, hangs (-timeout) or runs
# out of memory (-rss_limit_mb); libFuzzer leaves the input under fuzz/artifacts/<target>/.
#
# cargo-fuzz is a nightly tool: RUSTC_BOOTSTRAP=1 lets the stable toolchain (the only one on a
# fresh machine) accept any nightly-only flag it or libfuzzer-sys passes.
# --sanitizer none because AddressSanitizer needs a nightly standard library (the workspace
# forbids unsafe code, so the sanitizer has little to find anyway).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${FUZZ_SECONDS:-60}"
targets=(scenario image manifest phase_table)
if [ "$#" -gt 0 ]; then targets=("$@"); fi

if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi
cargo fuzz --version

export RUSTC_BOOTSTRAP=1
# The fuzz workspace keeps its own target directory (fuzz/target): its builds carry other flags.
unset CARGO_TARGET_DIR
flags=(--fuzz-dir fuzz --sanitizer none -O --debug-assertions)
cargo fuzz build "${flags[@]}"

# Resolving a scenario builds the multiple-scattering table of each new water and caches it on
# disk: keep the fuzzer's tables out of the user's cache.
UWLLF_CACHE_DIR="$(mktemp -d)"
export UWLLF_CACHE_DIR
trap 'rm -rf "${UWLLF_CACHE_DIR}"' EXIT

for t in "${targets[@]}"; do
    # Seconds an input may take: a scenario whose water is new builds its multiple-scattering
    # table (tens of seconds in this instrumented build), every other input takes milliseconds.
    timeout=10
    if [ "${t}" = scenario ]; then timeout=120; fi
    echo "fuzz: ${t} for ${seconds} s"
    # The corpus directory grows as libFuzzer finds new inputs (only the seed-* files are kept
    # in git); -timeout is per input, -rss_limit_mb (and malloc_limit_mb with it) per process.
    cargo fuzz run "${flags[@]}" "${t}" -- \
        -max_total_time="${seconds}" -timeout="${timeout}" -rss_limit_mb=2048 -print_final_stats=1
done
echo "fuzz: every target ran ${seconds} s without a crash"
