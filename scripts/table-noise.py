#!/usr/bin/env python3
"""How much the multiple-scattering model moves when its pencil table is traced again.

The table of each water is a photon-transport solution of its own (docs/multiple-scattering.md
§2), so its values carry Monte Carlo noise. This script evaluates `uwllf model` at the suite's
ranges (scenarios/validation/suite.toml) with two or more builds of uwllf, each with its own
table cache (a build with another seed or more photons in `green.rs`), and prints per
scenario how far the background and L_T of each build lie from the first one's.

    python3 scripts/table-noise.py BUILD_A:CACHE_A BUILD_B:CACHE_B [...] [--csv OUT]

Standard library only. Each cache folder should be empty or hold that build's own tables.
"""

import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SUITE = ROOT / "scenarios" / "validation" / "suite.toml"


def model(build, cache, scenario, range_m):
    env = dict(os.environ, UWLLF_CACHE_DIR=cache)
    out = subprocess.run(
        [build, "model", str(scenario), "--range-m", repr(range_m), "--format", "json", "-q"],
        env=env, check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("builds", nargs="+", help="BUILD:CACHE_DIR, the first is the reference")
    ap.add_argument("--csv", help="write every value here")
    args = ap.parse_args()
    builds = [b.split(":", 1) for b in args.builds]
    suite = tomllib.loads(SUITE.read_text())
    default_ranges = suite["ranges_al"]
    rows = []
    seen = set()
    for entry in suite["scenario"]:
        path = SUITE.parent / entry["file"]
        # The model knows no walls: the pool runs give the open-water values again.
        if path in seen:
            continue
        seen.add(path)
        name = path.stem
        first = model(builds[0][0], builds[0][1], path, 1.0)
        c_ref = first["scenario"]["water"]["c_ref_per_m"]
        for al in entry.get("ranges_al", default_ranges):
            r = al / c_ref
            values = [model(b, c, path, r) for b, c in builds]
            rows.append({
                "scenario": name,
                "range_al": al,
                **{f"background_{i}": v["background_luminance_cd_m2"] for i, v in enumerate(values)},
                **{f"l_t_{i}": v["target_luminance_cd_m2"] for i, v in enumerate(values)},
            })
        print(f"{name}: done", file=sys.stderr)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    print("| scenario | build | background / first: median, range | L_T / first: median, range |")
    print("|---|---|---|---|")
    for name in dict.fromkeys(r["scenario"] for r in rows):
        mine = [r for r in rows if r["scenario"] == name]
        for i in range(1, len(builds)):
            cells = []
            for q in ("background", "l_t"):
                ratios = [r[f"{q}_{i}"] / r[f"{q}_0"] for r in mine if r[f"{q}_0"] > 0]
                cells.append(f"{statistics.median(ratios):.3f}, {min(ratios):.3f}–{max(ratios):.3f}")
            print(f"| {name} | {i} | {cells[0]} | {cells[1]} |")
    # One background a scenario: the spread between two builds over the scenarios, as the RMS
    # of the log ratio (two independent tables: √2 times one table's own noise).
    for i in range(1, len(builds)):
        logs = [math.log(r[f"background_{i}"] / r["background_0"])
                for r in {r["scenario"]: r for r in rows}.values() if r["background_0"] > 0]
        rms = math.sqrt(sum(x * x for x in logs) / len(logs))
        print(f"build {i}: background RMS of ln(ratio) over {len(logs)} scenarios: {100 * rms:.1f} %")


if __name__ == "__main__":
    main()
