#!/usr/bin/env python3
"""A Python call against the same work through the CLI (issue 14, "Speed": at most 5 % more for
`curve` over 1000 ranges and for one 640 x 480 `render`).

Each side is timed whole, as a user meets it, median of --runs:
- CLI: the `uwllf` process, from start to exit (scenario, the water's table from the disk
  cache, the model, the work, and writing its output: the curve's JSON, the frame's PNG).
- Python: the call alone in a warm interpreter (`uwllf.curve(...)`, `uwllf.render(...)`), which
  reads the scenario object, builds the model (the water's table read from the same cache the
  first time, then kept in memory) and returns numpy arrays.

    python scripts/bench-python.py [--uwllf target/release/uwllf] [--runs 5]

Needs the module (the wheel) and the binary; both use the cache in a temporary directory,
filled once before either is timed.
"""

import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import uwllf

ROOT = Path(__file__).resolve().parents[1]


def median_time(f, runs):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--uwllf", default=str(ROOT / "target" / "release" / "uwllf"))
    p.add_argument("--runs", type=int, default=5)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        os.environ["UWLLF_CACHE_DIR"] = str(work / "cache")
        s = uwllf.Scenario.default()
        # 1000 ranges, 0.2 m to 10.19 m in 1 cm steps, as the CLI's --from-m/--to-m/--step-m.
        ranges = 0.2 + 0.01 * np.arange(1000)
        cli_curve = [a.uwllf, "model", "--from-m", "0.2", "--to-m", "10.19", "--step-m", "0.01",
                     "--format", "json", "-o", str(work / "curve.json"), "--force"]
        cli_render = [a.uwllf, "render", "--resolution", "640x480", "--seed", "1",
                      "-o", str(work / "frame.png"), "--force"]
        subprocess.run(cli_curve, check=True, capture_output=True)  # fills the cache
        uwllf.curve(s, ranges_m=ranges)
        n = len(uwllf.curve(s, ranges_m=ranges)["range_m"])
        assert n == 1000, n
        rows = [
            ("curve of 1000 ranges", lambda: subprocess.run(cli_curve, check=True, capture_output=True),
             lambda: uwllf.curve(s, ranges_m=ranges)),
            ("render 640 x 480", lambda: subprocess.run(cli_render, check=True, capture_output=True),
             lambda: uwllf.render(s, resolution_px=(640, 480), seed=1)),
        ]
        print(f"machine: {os.cpu_count()} cores; median of {a.runs} runs")
        for name, cli, py in rows:
            t_cli, t_py = median_time(cli, a.runs), median_time(py, a.runs)
            print(f"{name:24s} CLI {t_cli:8.4f} s   Python {t_py:8.4f} s   Python / CLI {t_py / t_cli:6.3f}")


if __name__ == "__main__":
    main()
