#!/usr/bin/env python3
"""Re-evaluate one model reading of a finished `uwllf validate --suite` run, keeping its Monte
Carlo: a model change is checked against the same reference in a minute instead of a suite run.

Usage: scripts/suite-recheck.py RUN_DIR OUT_DIR [--uwllf PATH] [--suite-dir DIR] [--only NAME]...

Reads RUN_DIR/suite.csv and detection.csv, recomputes the `multiple` reading's values with
`uwllf model --range-m` at every (scenario, range) and its detection distance with
`uwllf detect` (both with `--pool` for a suite entry in the pool), and writes OUT_DIR/suite.csv and detection.csv in the same form (relative
errors recomputed), ready for scripts/suite-summary.py OUT_DIR. The Monte Carlo columns and
the other readings are copied as they were. The detection distance of `detect` searches the
model's curve finely, as `validate` does.
"""
import argparse
import csv
import os
import subprocess
import tomllib
from pathlib import Path

QUANTITIES = {
    "e_rsum_lx": "e_rsum_lx",
    "target_luminance_cd_m2": "target_luminance_cd_m2",
    "path_luminance_cd_m2": "path_luminance_cd_m2",
    "background_luminance_cd_m2": "background_luminance_cd_m2",
    "contrast": "contrast",
}
READING = "multiple"


def scenario_files(suite_dir):
    """Each suite entry's name: its scenario file and the flags that put it in the pool."""
    suite = tomllib.loads((suite_dir / "suite.toml").read_text())
    return {
        e.get("name", Path(e["file"]).stem): (suite_dir / e["file"], ["--pool"] if e.get("pool") else [])
        for e in suite["scenario"]
    }


def run(uwllf, *args):
    out = subprocess.run([uwllf, *args, "--format", "csv", "-q", "--scattering", READING],
                         check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(out.splitlines()))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("run_dir", type=Path)
    p.add_argument("out_dir", type=Path)
    p.add_argument("--uwllf", default="target/release/uwllf")
    p.add_argument("--suite-dir", type=Path, default=Path("scenarios/validation"))
    p.add_argument("--only", action="append")
    a = p.parse_args()
    files = scenario_files(a.suite_dir)
    rows = list(csv.DictReader(open(a.run_dir / "suite.csv")))
    if a.only:
        rows = [r for r in rows if r["scenario"] in a.only]
    cache = {}
    for r in rows:
        if r["reading"] != READING:
            continue
        key = (r["scenario"], r["range_m"])
        if key not in cache:
            path, pool = files[r["scenario"]]
            cache[key] = run(a.uwllf, "model", str(path), "--range-m", r["range_m"], *pool)[0]
        model = float(cache[key][QUANTITIES[r["quantity"]]])
        mc = float(r["mc"]) if r["mc"] else None
        r["model"] = repr(model)
        if mc is None:
            r["relative_error"] = ""
        elif mc == 0.0:
            r["relative_error"] = "" if model == 0.0 else "inf"
        else:
            r["relative_error"] = repr(model / mc - 1.0)
        r["verdict"] = ""
    det = list(csv.DictReader(open(a.run_dir / "detection.csv")))
    if a.only:
        det = [d for d in det if d["scenario"] in a.only]
    for d in det:
        path, pool = files[d["scenario"]]
        dd = run(a.uwllf, "detect", str(path), *pool)[0]["detection_distance_m"]
        d[f"{READING}_dd_m"] = dd
    os.makedirs(a.out_dir, exist_ok=True)
    for name, table in (("suite.csv", rows), ("detection.csv", det)):
        with open(a.out_dir / name, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
            w.writeheader()
            w.writerows(table)


if __name__ == "__main__":
    main()
