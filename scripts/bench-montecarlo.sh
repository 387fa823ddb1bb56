#!/usr/bin/env bash
# The Monte Carlo engine's speed figures (issue: Monte Carlo, "Speed"): on the axis of the
# default scenario at 5.1 m, the background's standard error and wall time for growing path
# counts, the largest single path's share (a heavy tail keeps it large), path vertices per
# second per core, and the 320 x 240 image's region errors at 3.5 m and 5.1 m. Results go in
# BENCHMARKS.md.
#
#   scripts/bench-montecarlo.sh          (builds the release binary first)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p uwllf
bin="$PWD/target/release/uwllf"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "axis, default scenario, 5.1 m, max 64 events, backward tracing (the default; both runs: with the target and without)"
printf "%10s %9s %22s %22s %10s %14s %12s\n" paths wall_s background_cd_m2 target_cd_m2 C largest_bg_share vert/s/core
for n in 100000 1000000 4000000; do
  "$bin" montecarlo --axis --range-m 5.1 --samples "$n" --format json -q > "$work/axis.json"
  python3 - "$work/axis.json" "$n" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))
rel = lambda k: 100 * v[k + "_stderr"] / abs(v[k]) if v[k] else 0
print(f"{int(sys.argv[2]):10d} {v['wall_s']:9.2f} {v['background_luminance_cd_m2']:10.4g} ± {rel('background_luminance_cd_m2'):5.1f} % "
      f"{v['target_luminance_cd_m2']:10.4g} ± {rel('target_luminance_cd_m2'):5.1f} % {v['contrast']:10.3g} "
      f"{100 * v['largest_path_share_background']:13.2f} % {v['vertices_per_s_per_core']:12.3g}")
PY
done
echo "the 10 s target: 5 seeds of 2e6 paths (background run and target run), the spread between seeds"
for k in 1 2 3 4 5; do
  "$bin" montecarlo --axis --range-m 5.1 --samples 2000000 --seed "$k" --format json -q > "$work/seed$k.json"
done
python3 - "$work" <<'PY'
import json, statistics, sys
runs = [json.load(open(f"{sys.argv[1]}/seed{k}.json")) for k in range(1, 6)]
bg = [r["background_luminance_cd_m2"] for r in runs]
m = statistics.mean(bg)
print("background by seed: " + " / ".join(f"{b:.4g} ± {100 * r['background_luminance_cd_m2_stderr'] / b:.1f} %" for b, r in zip(bg, runs)))
print(f"mean {m:.4g}, spread between seeds {100 * statistics.stdev(bg) / m:.1f} %, "
      f"wall {statistics.mean(r['wall_s'] for r in runs):.1f} s a run (both runs; the background alone is half)")
PY
echo "image 320 x 240, 64 paths a pixel"
for r in 3.5 5.1; do
  "$bin" montecarlo --resolution 320x240 --samples 64 --range-m "$r" -q -o "$work/img$r" --format json > "$work/img.json"
  python3 - "$work/img.json" "$r" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))
g = v["regions"]
f = lambda x: f"{x['mean']:.4g} ± {100 * x['stderr'] / x['mean']:.1f} %" if x and x["mean"] else "–"
print(f"range {sys.argv[2]} m: {v['wall_s']:.1f} s, target {f(g['target'])}, background ring {f(g['background_ring'])}, "
      f"{v['vertices_per_s_per_core']:.3g} vertices/s/core")
PY
done
