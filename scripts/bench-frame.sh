#!/usr/bin/env bash
# A full 320 x 240 frame by transport with its regions to 5 % (issue 13, "Images by
# transport": at most 60 s on two cores), for the default scenario at 5.1 m and for
# Henyey-Greenstein g = 0.8 (scenarios/validation/hg-0.8.toml) at 3.5 m, seeds 1-3:
#   - the frame alone at 160 paths a pixel (the regions' error is what the pixels give);
#   - the frame at the default 64 paths a pixel with --target-error 0.05: the target's and the
#     ring's means then taken on from the frame's own paths through them by paths through
#     their pixels only.
# Results go in BENCHMARKS.md.
#
#   scripts/bench-frame.sh          (builds the release binary first; run on an idle machine)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p uwllf
bin="$PWD/target/release/uwllf"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export RAYON_NUM_THREADS=2

echo "machine: $(nproc) cores (using 2), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
printf "%-16s %-22s %4s %8s %8s %24s %24s\n" case run seed wall_s frame_s target_cd_m2 ring_cd_m2
for case in "default@5.1:" "hg-0.8@3.5:scenarios/validation/hg-0.8.toml"; do
  name=${case%%:*}
  scenario=${case#*:}
  range=${name#*@}
  for run in "160 a pixel:--samples 160" "64 a pixel, taken on:--samples 64 --target-error 0.05"; do
    label=${run%%:*}
    flags=${run#*:}
    for seed in 1 2 3; do
      # shellcheck disable=SC2086 # the flags are words
      "$bin" montecarlo $scenario --range-m "$range" --resolution 320x240 $flags --seed "$seed" \
        --format json -q -o "$work/f$seed" --force > "$work/r.json"
      python3 - "$work/r.json" "$name" "$label" "$seed" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))
def region(r):
    return f"{r['mean']:.4g} ± {100 * r['stderr'] / r['mean']:4.1f} %"
t, b = v["regions"]["target"], v["regions"]["background_ring"]
print(f"{sys.argv[2]:16s} {sys.argv[3]:22s} {sys.argv[4]:>4s} {v['wall_s']:8.2f} "
      f"{v.get('frame_wall_s', v['wall_s']):8.2f} {region(t):>24s} {region(b):>24s}")
PY
    done
  done
done
