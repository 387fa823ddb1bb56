#!/usr/bin/env bash
# Fuzzing: builds the cargo-fuzz targets of fuzz/ and runs each for ${FUZZ_SECONDS:-60} seconds
# (README.md, "Fuzzing"). Exits non-zero as soon as a target crashes, hangs (-timeout) or runs
# out of memory (-rss_limit_mb); libFuzzer leaves the input under fuzz/artifacts/<target>/.
#
# libfuzzer-sys builds with nightly-only rustc flags (-Z sanitizer coverage options);
# RUSTC_BOOTSTRAP=1 lets the stable toolchain, the only one on a fresh machine, accept them.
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

for t in "${targets[@]}"; do
    echo "fuzz: ${t} for ${seconds} s"
    # The corpus directory grows as libFuzzer finds new inputs (only the seed-* files are kept
    # in git); -timeout is per input, -rss_limit_mb (and malloc_limit_mb with it) per process.
    cargo fuzz run "${flags[@]}" "${t}" -- \
        -max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
done
echo "fuzz: every target ran ${seconds} s without a crash"
