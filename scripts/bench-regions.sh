#!/usr/bin/env bash
# `--regions-only` speed (issue 13, "Images by transport"): the target and background-ring
# means to 5 % standard error each, on two cores, for the default scenario at 5.1 m and for
# Henyey-Greenstein g = 0.8 (scenarios/validation/hg-0.8.toml) at 3.5 m; the goal is at most
# 5 s each. Then, for scale, the same two cases as a whole 80 x 60 image at 64 paths a pixel
# (what --regions-only replaces). Results go in BENCHMARKS.md.
#
#   scripts/bench-regions.sh          (builds the release binary first; run on an idle machine)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p uwllf
bin="$PWD/target/release/uwllf"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export RAYON_NUM_THREADS=2

echo "machine: $(nproc) cores (using 2), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
printf "%-28s %8s %10s %22s %22s %18s\n" case wall_s paths target_cd_m2 ring_cd_m2 C
for case in "default@5.1:" "hg-0.8@3.5:scenarios/validation/hg-0.8.toml"; do
  name=${case%%:*}
  scenario=${case#*:}
  range=${name#*@}
  for seed in 1 2 3; do
    "$bin" montecarlo $scenario --regions-only --range-m "$range" --resolution 320x240 \
      --target-error 0.05 --seed "$seed" --format json -q > "$work/r.json"
    python3 - "$work/r.json" "$name seed $seed" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))
t, b = v["target"], v["background"]
c = "-" if v["contrast"] is None else f"{v['contrast']:.3g} ± {v['contrast_stderr']:.2g}"
print(f"{sys.argv[2]:28s} {v['wall_s']:8.2f} {v['paths']:10d} "
      f"{t['mean_cd_m2']:10.4g} ± {100 * t['relative_error']:4.1f} % {b['mean_cd_m2']:10.4g} ± {100 * b['relative_error']:4.1f} % {c:>18s}")
PY
  done
done
echo "for scale: the whole 80 x 60 image, 64 paths a pixel"
for case in "default@5.1:" "hg-0.8@3.5:scenarios/validation/hg-0.8.toml"; do
  name=${case%%:*}
  scenario=${case#*:}
  range=${name#*@}
  "$bin" montecarlo $scenario --range-m "$range" --resolution 80x60 --samples 64 \
    -o "$work/img" --force --format json -q > "$work/i.json"
  python3 - "$work/i.json" "$name image" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))
r = v["regions"]
err = lambda k: "-" if r[k] is None else f"{r[k]['mean']:.4g} ± {100 * r[k]['stderr'] / r[k]['mean']:.1f} %"
print(f"{sys.argv[2]:28s} {v['wall_s']:8.2f} target {err('target')}, ring {err('background_ring')}")
PY
done
