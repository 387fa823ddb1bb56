#!/usr/bin/env python3
"""uwllf.distributed on a 1-worker and a 2-worker LocalCluster (issue 14, "Speed": a
16-configuration Monte Carlo batch in at most 0.6x the single-worker time).

The batch: the scenarios of scenarios/validation, repeated under other names until there are
16 configurations, in a temporary suite directory; each at --samples paths a run on two ranges.
Workers have one thread each and every task runs on one thread (threads_per_task=1). The time
is that of validate_suite alone, the cluster already up and the model's tables already in the
disk cache (built once before either timing); each cluster writes a new directory.

    python scripts/bench-distributed.py [--samples 20000] [--configurations 16]

Needs uwllf (the wheel) and dask[distributed] installed.
"""

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path
from typing import List

from distributed import Client, LocalCluster

from uwllf.distributed import validate_suite

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "scenarios" / "validation"


def batch(dir: Path, n: int) -> None:
    """A suite of `n` configurations in `dir`: the shipped scenario files, in turn."""
    files = sorted(p for p in SHIPPED.glob("*.toml") if p.name != "suite.toml")
    for f in files:
        shutil.copy(f, dir / f.name)
    entries = [f'[[scenario]]\nfile = "{files[i % len(files)].name}"\nname = "c{i:02d}-{files[i % len(files)].stem}"\n' for i in range(n)]
    (dir / "suite.toml").write_text("ranges_al = [1.0, 3.0]\n\n" + "\n".join(entries))


def warm(suite: Path, out: Path) -> None:
    """Builds the model's multiple-scattering tables of every water of the batch once, here,
    into the disk cache (UWLLF_CACHE_DIR, else ~/.cache/uwllf) the workers read: the timings
    are of the Monte Carlo batch, not of a one-off table build (about 10 s a water on one
    thread)."""
    import uwllf

    options = uwllf.SuiteOptions(suite, samples=2, ranges_al=[1.0])
    for name in uwllf.suite_open(options, out):
        uwllf.suite_run_configuration(options, out, name, threads=2)


def tasks(out: Path) -> List[float]:
    """The tasks' own seconds (each configuration's check, from suite.json)."""
    return [d["wall_s"] for d in json.loads((out / "suite.json").read_text())["scenarios"]]


def two_worker_bound(walls: List[float]) -> float:
    """The least time two workers can take for tasks of these lengths, scheduled longest
    first (a lower bound up to LPT's 7/6)."""
    loads = [0.0, 0.0]
    for w in sorted(walls, reverse=True):
        loads[loads.index(min(loads))] += w
    return max(loads)


def timed(workers: int, suite: Path, out: Path, samples: int) -> float:
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            start = time.perf_counter()
            rows = validate_suite(client, suite, out, samples=samples, threads_per_task=1)
            wall = time.perf_counter() - start
    errors = (out / "errors.csv").read_text().splitlines()[1:]
    assert not errors, errors
    assert len(rows) > 0
    return wall


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--samples", type=int, default=20000, help="paths per range and run (default 20000)")
    p.add_argument("--configurations", type=int, default=16, help="configurations in the batch (default 16)")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        suite = Path(tmp) / "suite"
        suite.mkdir()
        batch(suite, a.configurations)
        warm(suite, Path(tmp) / "warm")
        one = timed(1, suite, Path(tmp) / "one", a.samples)
        two = timed(2, suite, Path(tmp) / "two", a.samples)
        same = (Path(tmp) / "one" / "suite.csv").read_bytes() == (Path(tmp) / "two" / "suite.csv").read_bytes()
        walls = tasks(Path(tmp) / "one")
    print(f"{a.configurations} configurations, {a.samples} paths a run, 2 ranges each")
    print(f"1 worker:  {one:.2f} s")
    print(f"2 workers: {two:.2f} s")
    print(f"ratio:     {two / one:.2f} (target <= 0.6)")
    print(f"suite.csv identical: {same}")
    print(f"tasks (1 worker): {sum(walls):.2f} s summed, longest {max(walls):.2f} s; "
          f"two workers, longest first, at best {two_worker_bound(walls):.2f} s "
          f"({two_worker_bound(walls) / one:.2f} of 1 worker)")


if __name__ == "__main__":
    main()
