"""``uwllf.distributed`` on a two-worker ``LocalCluster`` (issue 14, "when one machine is not
enough"): the distributed suite equals, byte for byte, the single-process run of the CLI
(``UWLLF_BIN``, as in test_uwllf.py) for the same seed; a rerun skips what is done, also a run
the CLI began; a broken scenario is recorded in errors.csv while the others run.

A tiny suite: two scenarios of ``scenarios/validation`` (and a broken one), two ranges,
3000 paths a run.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

import uwllf  # noqa: E402
from uwllf.distributed import validate_suite  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "scenarios" / "validation"
NAMES = ["hg-0.8", "two-sources"]
OPTIONS = dict(samples=3000, seed=7, ranges_al=[1.0, 3.0])


def uwllf_bin():
    path = os.environ.get("UWLLF_BIN")
    if not path:
        pytest.fail("UWLLF_BIN is not set: point it at the uwllf binary to compare with (e.g. target/debug/uwllf)")
    return path


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture
def suite(tmp_path):
    """A suite directory: NAMES from the shipped suite and, by its file's stem, `broken`."""
    d = tmp_path / "suite"
    d.mkdir()
    for n in NAMES:
        shutil.copy(SHIPPED / f"{n}.toml", d / f"{n}.toml")
    (d / "broken.toml").write_text("[water]\nc_per_m = -1\n")
    return d


def cli_suite(suite_dir, out, *only, extra=()):
    """``uwllf validate --suite`` on one machine with OPTIONS (and ``extra`` flags)."""
    args = [uwllf_bin(), "validate", "--suite", "--suite-dir", str(suite_dir), "-q", "--samples", "3000"]
    args += ["--seed", "7", "--ranges-al", "1,3,2", "-o", str(out), *extra]
    for n in only:
        args += ["--only", n]
    return subprocess.run(args, capture_output=True, text=True)


def rows_of(table):
    return table.to_dict("records") if hasattr(table, "to_dict") else table


def test_the_distributed_suite_equals_the_single_process_run(client, suite, tmp_path):
    single = cli_suite(suite, tmp_path / "cli", *NAMES)
    assert single.returncode == 0, single.stderr
    table = validate_suite(client, suite, tmp_path / "dask", only=NAMES, **OPTIONS)
    for f in ["suite.csv", "detection.csv", "errors.csv"]:
        assert (tmp_path / "dask" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    rows = rows_of(table)
    # scenario × range × quantity × reading
    assert len(rows) == len(NAMES) * 2 * 5 * 3
    assert {r["scenario"] for r in rows} == set(NAMES)


def test_a_suite_taken_to_a_target_error_equals_the_cli_run(client, suite, tmp_path):
    # --target-error and --max-samples reach the tasks: the same rounds, the same bytes.
    extra = ("--target-error", "0.2", "--max-samples", "9000")
    single = cli_suite(suite, tmp_path / "cli", NAMES[0], extra=extra)
    assert single.returncode == 0, single.stderr
    validate_suite(client, suite, tmp_path / "dask", only=NAMES[:1], target_error=0.2, max_samples=9000, **OPTIONS)
    for f in ["suite.csv", "detection.csv"]:
        assert (tmp_path / "dask" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f


def test_suite_options_pickle_and_name_their_keywords(suite):
    import pickle

    o = uwllf.SuiteOptions(suite, only=NAMES, target_error=0.1, **OPTIONS)
    copy = pickle.loads(pickle.dumps(o))
    assert copy.keywords() == o.keywords() and copy.suite_dir == o.suite_dir
    assert o.keywords()["max_samples"] is None and o.keywords()["target_error"] == 0.1
    assert repr(o).startswith("SuiteOptions(") and "target_error=0.1" in repr(o)
    assert [c["name"] for c in uwllf.suite_configurations(o)] == NAMES


def test_a_rerun_skips_done_configurations(client, suite, tmp_path):
    out = tmp_path / "out"
    # The CLI runs one configuration; Dask finishes the run.
    assert cli_suite(suite, out, NAMES[0]).returncode == 0
    first = out / "runs" / f"{NAMES[0]}.json"
    stamp = first.stat().st_mtime_ns
    assert uwllf.suite_open(uwllf.SuiteOptions(suite, only=NAMES, **OPTIONS), out) == [NAMES[1]]
    validate_suite(client, suite, out, only=NAMES, **OPTIONS)
    assert first.stat().st_mtime_ns == stamp, "the CLI's configuration was not run again"
    table = (out / "suite.csv").read_bytes()
    second = out / "runs" / f"{NAMES[1]}.json"
    stamps = first.stat().st_mtime_ns, second.stat().st_mtime_ns
    # Nothing pending: no task, the same tables.
    assert uwllf.suite_open(uwllf.SuiteOptions(suite, only=NAMES, **OPTIONS), out) == []
    validate_suite(client, suite, out, only=NAMES, **OPTIONS)
    assert (first.stat().st_mtime_ns, second.stat().st_mtime_ns) == stamps
    assert (out / "suite.csv").read_bytes() == table
    # And the CLI resumes what Dask did: nothing left to run, the same table.
    again = cli_suite(suite, out, *NAMES)
    assert again.returncode == 0 and "2 of 2 configurations were already done" in again.stdout, again.stdout
    assert (out / "suite.csv").read_bytes() == table
    # Other options are refused.
    with pytest.raises(ValueError, match="--samples was 3000"):
        validate_suite(client, suite, out, only=NAMES, **{**OPTIONS, "samples": 4000})


def test_a_broken_scenario_is_recorded_and_the_others_run(client, suite, tmp_path):
    out = tmp_path / "out"
    table = rows_of(validate_suite(client, suite, out, **OPTIONS))
    assert {r["scenario"] for r in table} == set(NAMES)
    errors = (out / "errors.csv").read_text().splitlines()
    assert errors[0] == "scenario,file,error"
    assert len(errors) == 2 and errors[1].startswith("broken,") and "albedo" in errors[1], errors
    # The broken one stays pending; the others are done.
    assert uwllf.suite_open(uwllf.SuiteOptions(suite, **OPTIONS), out) == ["broken"]


def test_bad_arguments_raise_value_error(client, suite, tmp_path):
    with pytest.raises(ValueError, match="samples"):
        validate_suite(client, suite, tmp_path / "x", samples=1)
    with pytest.raises(ValueError, match="--only nowhere"):
        validate_suite(client, suite, tmp_path / "x", only=["nowhere"], **OPTIONS)
    with pytest.raises(ValueError, match="estimator"):
        uwllf.SuiteOptions(suite, estimator="forward")
    with pytest.raises(ValueError, match="target_error"):
        uwllf.SuiteOptions(suite, max_samples=10_000)
    with pytest.raises(ValueError, match="--target-error"):
        uwllf.SuiteOptions(suite, target_error=1.5)
    with pytest.raises(ValueError, match="threads"):
        uwllf.suite_run_configuration(uwllf.SuiteOptions(suite), tmp_path / "x", "hg-0.8", threads=0)
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("x")
    with pytest.raises(ValueError, match="did not write"):
        validate_suite(client, suite, precious, **OPTIONS)


def test_a_task_reports_a_broken_scenario_and_refuses_an_unclaimed_directory(suite, tmp_path):
    with pytest.raises(ValueError, match="not a suite run directory"):
        uwllf.suite_run_configuration(uwllf.SuiteOptions(suite, **OPTIONS), tmp_path / "out", "hg-0.8")
    options = uwllf.SuiteOptions(suite, **OPTIONS)
    uwllf.suite_open(options, tmp_path / "out")
    ran = uwllf.suite_run_configuration(options, tmp_path / "out", "broken")
    assert ran["done"] is False and "albedo" in ran["error"]
    assert (tmp_path / "out" / "failed" / "broken.json").is_file()
