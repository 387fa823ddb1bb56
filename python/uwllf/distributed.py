"""The validation suite (``uwllf validate --suite``) as Dask tasks, one a configuration.

Each scenario of the suite is one task: it runs on any worker of a ``dask.distributed.Client``
(a ``LocalCluster``, an SSH cluster, Kubernetes) and writes its result as a file in the output
directory, which must lie on a filesystem every worker and this process share. The files are
those of the CLI's single-machine run (``runs/NAME.json``), so a run the CLI began can be
finished here and the other way round, and a rerun skips the configurations already done. A
task that fails is retried (``retries``); one that still fails is recorded in ``errors.csv``,
never dropped. When every task has ended, the tables (``suite.csv``, ``suite.json``,
``detection.csv``, ``errors.csv``, ``maps/``, ``report.html``) are assembled here.

``dask[distributed]`` is an optional dependency (``pip install "./python[distributed]"``);
``import uwllf`` does not need it, only ``validate_suite`` does (it takes the client you made).

>>> from dask.distributed import Client                        # doctest: +SKIP
>>> from uwllf.distributed import validate_suite               # doctest: +SKIP
>>> rows = validate_suite(Client("tcp://scheduler:8786"), "scenarios/validation",
...                       "/shared/suite-out", samples=500_000)  # doctest: +SKIP
"""

import os
from typing import Any, Dict, List, Optional, Sequence

from . import _uwllf

__all__ = ["validate_suite"]


def _run(options: Dict[str, Any], output_dir: str, name: str, threads: int) -> Dict[str, Any]:
    """One task: the configuration ``name`` into ``output_dir`` (on a worker)."""
    return _uwllf.suite_run_configuration(_uwllf.SuiteOptions(**options), output_dir, name, threads=threads)


def validate_suite(
    client: Any,
    suite_dir: "os.PathLike[str] | str",
    output_dir: "os.PathLike[str] | str",
    *,
    samples: int = 500_000,
    seed: int = 1,
    max_scatter: int = 64,
    estimator: str = "backward",
    only: Optional[Sequence[str]] = None,
    ranges_al: Optional[Sequence[float]] = None,
    pool: bool = False,
    target_error: Optional[float] = None,
    max_samples: Optional[int] = None,
    retries: int = 1,
    threads_per_task: int = 1,
    force: bool = False,
) -> Any:
    """Runs the suite in ``suite_dir`` on the Dask cluster of ``client``, one task a
    configuration not yet done in ``output_dir``, and returns the rows of ``suite.csv``.

    The options are those of ``uwllf validate --suite`` (``uwllf.SuiteOptions``): ``samples``
    paths per range and run, taken on towards the relative standard error ``target_error``
    (``--target-error``) up to ``max_samples`` paths (default 8 × ``samples``), the random
    streams of ``seed``, ``max_scatter`` events a path, the line-of-sight ``estimator``
    (``"backward"`` or ``"combined"``), ``only`` these configurations (by name), ``ranges_al``
    [AL of each scenario's ``c_ref``] in place of the suite file's, ``pool`` puts every
    scenario in the paper's pool. ``output_dir`` is claimed as the CLI claims it: a new or
    empty directory, or a suite run with the same options (resumed); other options, or a
    directory uwllf did not write, raise ``ValueError`` unless ``force``. Both paths must be the
    same on every worker (a shared filesystem).

    Each task is submitted with ``retries`` (Dask reruns a task whose worker died or raised)
    and runs on ``threads_per_task`` threads of its worker (give a worker with ``n`` threads
    ``threads_per_task = cores / n``); the result does not depend on the count. A scenario that
    cannot be read or run is recorded by its task; a task that still fails after its retries is
    recorded here. Nothing is dropped: each shows in ``errors.csv`` and the result's
    ``attrs["errors"]``.

    Returns a ``pandas.DataFrame`` of the rows of ``suite.csv`` when pandas is importable
    (``df.attrs["errors"]``: the failures as dicts ``scenario``, ``file``, ``error``), else a
    list of dicts with the same keys (``scenario``, ``pool``, ``range_m``, ``range_al``,
    ``quantity``, ``reading``, ``model``, ``mc``, ``mc_stderr``, ``relative_error``,
    ``verdict``, ``mc_largest_path_share``, ``mc_paths``).
    """
    if retries < 0:
        raise ValueError(f"retries must be at least 0, got {retries}")
    if threads_per_task < 1:
        raise ValueError(f"threads_per_task must be at least 1, got {threads_per_task}")
    options = _uwllf.SuiteOptions(
        os.path.abspath(os.fspath(suite_dir)),
        samples=samples,
        seed=seed,
        max_scatter=max_scatter,
        estimator=estimator,
        ranges_al=None if ranges_al is None else [float(x) for x in ranges_al],
        pool=pool,
        only=None if only is None else list(only),
        target_error=target_error,
        max_samples=max_samples,
    )
    output_dir = os.path.abspath(os.fspath(output_dir))
    pending = _uwllf.suite_open(options, output_dir, force=force)
    # Each task gets the keywords (plain data, for any serializer) and makes the options again.
    task_options = dict(options.keywords(), suite_dir=str(options.suite_dir))
    futures = {
        name: client.submit(
            _run,
            task_options,
            output_dir,
            name,
            threads_per_task,
            key=f"uwllf-suite-{name}-{os.urandom(4).hex()}",
            retries=retries,
            pure=False,
        )
        for name in pending
    }
    for name, future in futures.items():
        try:
            future.result()
        except Exception as e:  # a task that failed for good: recorded, never dropped
            _uwllf.suite_record_failure(options, output_dir, name, f"task failed: {type(e).__name__}: {e}")
    assembled = _uwllf.suite_assemble(options, output_dir)
    return _table(assembled["rows"], assembled["errors"])


def _table(rows: List[Dict[str, Any]], errors: List[Dict[str, Any]]) -> Any:
    """``rows`` as a pandas DataFrame with ``attrs["errors"]`` when pandas is there, else the
    list itself."""
    try:
        import pandas
    except ImportError:
        return rows
    df = pandas.DataFrame(rows)
    df.attrs["errors"] = errors
    return df
