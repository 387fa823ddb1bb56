#!/usr/bin/env bash
# Wall-clock timings of whole commands (the speed targets that include files, plots and the
# report): the median of N runs of each, in a scratch directory. Results go in BENCHMARKS.md.
#
#   scripts/bench-cli.sh [N]     (default N = 5; builds the release binary first)
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-5}
cargo build --release -q -p uwllf
bin="$PWD/target/release/uwllf"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
time_it() {
  local label=$1; shift
  for _ in $(seq "$n"); do
    local t0 t1
    t0=$(date +%s.%N)
    "$@" > /dev/null 2>&1 || true
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'
  done | median | xargs printf "%-60s %8.3f s\n" "$label"
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); runs: $n (median)"
# The multiple-scattering model's tables of the waters used, built once into a scratch cache
# (its cost is timed apart), so the medians below are of cached runs, as a user's are.
export UWLLF_CACHE_DIR="$work/cache"
time_it_once() { local label=$1; shift; n_saved=$n; n=1; time_it "$label" "$@"; n=$n_saved; }
time_it_once "first multiple-scattering run in a new water (table built)" "$bin" model
"$bin" model "$OLDPWD/scenarios/multi-level.toml" > /dev/null
for m in multiple duntley; do
  time_it "[$m] uwllf design (default: 256 x 256 sweep, report, plots)" "$bin" design -q --scattering $m -o d-$m
  time_it "[$m] uwllf design --no-field" "$bin" design -q --no-field --scattering $m -o d2-$m
  time_it "[$m] uwllf field multi-level.toml (512 x 512, CSV, maps)" "$bin" field -q --scattering $m "$OLDPWD/scenarios/multi-level.toml" -o f-$m
  time_it "[$m] uwllf field (default, 512 x 512)" "$bin" field -q --scattering $m -o f0-$m
  time_it "[$m] uwllf detect (default)" "$bin" detect --scattering $m
done
