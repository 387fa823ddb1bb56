"""``uwllf.design`` against ``uwllf design``: the same summary key by key (the library's one
record), the sweep's arrays with their documented shapes and dtypes, the report directory, and
bad arguments raising ``ValueError``. The field maps are skipped (``field=False``,
``--no-field``): they do not change the summary and are the slowest part of a design.

The binary's path is in ``UWLLF_BIN``, as in ``test_uwllf.py``.
"""

import json
import os
import subprocess

import numpy as np
import pytest

import uwllf

# Where the two runs may differ: the report directory and what it holds.
PATHS = {"output_dir", "files"}


def cli_design(tmp_path, *args):
    """The summary ``uwllf design ARGS --format json`` prints (exit 0 feasible, 1 infeasible)."""
    path = os.environ.get("UWLLF_BIN")
    if not path:
        pytest.fail("UWLLF_BIN is not set: point it at the uwllf binary to compare with (e.g. target/release/uwllf)")
    out = subprocess.run(
        [path, "design", "--no-field", "-o", str(tmp_path / "cli"), *args, "--format", "json"],
        capture_output=True,
        text=True,
    )
    assert out.returncode in (0, 1), out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def default_design():
    return uwllf.design(uwllf.Scenario.default(), field=False)


def test_the_default_design_is_the_cli_json_key_by_key(default_design, tmp_path):
    cli = cli_design(tmp_path)
    ours = {k: v for k, v in default_design.items() if k != "sweep"}
    assert set(ours) == set(cli)
    for key in sorted(set(cli) - PATHS):
        assert ours[key] == cli[key], key


def test_margins_and_a_given_point_are_the_cli_json(tmp_path):
    ours = uwllf.design(
        uwllf.Scenario.default(), energy_margin=2.0, phi_rad=0.14, intensity_cd=2.24e5, field=False
    )
    cli = cli_design(tmp_path, "--energy-margin", "2", "--phi-rad", "0.14", "--intensity-cd", "2.24e5")
    assert ours["mode"] == "verified"
    for key in sorted(set(cli) - PATHS):
        assert ours[key] == cli[key], key


def test_the_sweep_has_its_documented_shapes_and_dtypes(default_design):
    sweep = default_design["sweep"]
    n_phi, n_i = sweep["phi_rad"].shape[0], sweep["intensity_cd"].shape[0]
    assert sweep["phi_rad"].shape == (n_phi,) and sweep["intensity_cd"].shape == (n_i,)
    assert n_phi * n_i == default_design["sweep_points"]
    for key in ("e_rsum_lx", "contrast", "detection_distance_m"):
        assert sweep[key].shape == (n_phi, n_i) and sweep[key].dtype == np.float64, key
    assert sweep["feasible"].shape == (n_phi, n_i) and sweep["feasible"].dtype == np.bool_
    assert int(sweep["feasible"].sum()) == default_design["feasible_points"]
    assert np.all(np.diff(sweep["phi_rad"]) > 0) and np.all(np.diff(sweep["intensity_cd"]) > 0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"energy_margin": 0.0}, "energy_margin"),
        ({"contrast_margin": float("nan")}, "contrast_margin"),
        ({"policy": "cheapest"}, "policy"),
        ({"budget_cd": 1e5}, "budget_cd"),
        ({"coverage_width_m": -1.0}, "coverage_width_m"),
        ({"phi_rad": 0.14}, "phi_rad and intensity_cd"),
        ({"phi_rad": 4.0, "intensity_cd": 1e5}, "phi_rad"),
        ({"phi_rad": 0.14, "intensity_cd": -1.0}, "intensity_cd"),
        ({"samples": 1000}, "verify=True"),
        ({"verify": True, "samples": 1}, "samples must be at least 2 paths"),
        ({"target_error": 0.1}, "verify=True"),
        ({"verify": True, "target_error": 0.0}, "target-error must be a fraction between 0 and 1"),
        ({"verify": True, "max_samples": 1000}, "max_samples applies with target_error only"),
    ],
)
def test_a_bad_argument_raises_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        uwllf.design(uwllf.Scenario.default(), field=False, **kwargs)


def test_report_dir_writes_the_report_and_refuses_a_foreign_directory(tmp_path):
    out = tmp_path / "design"
    d = uwllf.design(uwllf.Scenario.default(), field=False, report_dir=out)
    assert (out / "report.html").is_file() and (out / "sweep.csv").is_file()
    assert json.loads((out / "summary.json").read_text()) == {k: v for k, v in d.items() if k != "sweep"}
    assert "report.html" in d["files"] and d["output_dir"] == str(out)
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("precious")
    with pytest.raises(ValueError):
        uwllf.design(uwllf.Scenario.default(), field=False, report_dir=foreign)
    assert (foreign / "notes.txt").read_text() == "precious"


@pytest.mark.parametrize(
    "flags, kwargs",
    [([], {}), (["--target-error", "0.3", "--max-samples", "40000"], {"target_error": 0.3, "max_samples": 40000})],
)
def test_verify_is_the_cli_check_to_the_last_digit(tmp_path, flags, kwargs):
    # The same streams (seed 1) at a small effort: the Monte Carlo's values and verdicts of
    # `uwllf design --verify --samples 4000` (wall times aside), fixed or to a target error.
    ours = uwllf.design(uwllf.Scenario.default(), field=False, verify=True, samples=4000, **kwargs)
    cli = cli_design(tmp_path, "--verify", "--samples", "4000", *flags)
    assert ours["verify"]["samples_per_run"] == 4000
    assert ours["verify"]["target_error"] == kwargs.get("target_error")

    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k != "wall_s"}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v

    assert strip(ours["verify"]) == strip(cli["verify"])
    for key in sorted(set(cli) - PATHS - {"verify"}):
        assert ours[key] == cli[key], key
