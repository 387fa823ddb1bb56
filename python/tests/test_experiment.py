"""``uwllf.experiment_curves`` against ``uwllf experiment curves``: the same summary and
configurations key by key for the model and for the Monte Carlo at a fixed seed (the library's
one run, ``uwllf_workflow::experiment::curves``), the points beside them, a rerun resuming the
transport's solutions, and bad arguments raising ``ValueError`` naming the keyword.

The binary's path is in ``UWLLF_BIN``, as in ``test_uwllf.py``.
"""

import json
import os
import subprocess

import pytest

import uwllf

# Where the two runs may differ: the run directory, the wall time, and the points (the CLI
# prints their count, the module returns them).
DIFFERS = {"curves_csv", "wall_s", "points"}

PLAN = {"distances_m": [0.3, 5.1], "intensity_fractions": [0.25, 1.0], "divergences_deg": [11.4]}


@pytest.fixture
def plan_file(tmp_path):
    path = tmp_path / "plan.toml"
    path.write_text(
        "distances_m = [0.3, 5.1]\nintensity_fractions = [0.25, 1.0]\ndivergences_deg = [11.4]\n"
    )
    return path


def cli_curves(tmp_path, plan, *args):
    """The summary ``uwllf experiment curves --plan PLAN ARGS --format json`` prints."""
    path = os.environ.get("UWLLF_BIN")
    if not path:
        pytest.fail("UWLLF_BIN is not set: point it at the uwllf binary to compare with (e.g. target/release/uwllf)")
    out = subprocess.run(
        [path, "experiment", "curves", "--plan", str(plan), "-o", str(tmp_path / "cli"), *args, "--format", "json", "-q"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.mark.parametrize(
    "cli_args, keywords",
    [
        (["--engine", "model"], {"engine": "model"}),
        (["--engine", "montecarlo", "--samples", "4000", "--seed", "5"], {"engine": "montecarlo", "samples": 4000, "seed": 5}),
    ],
)
def test_the_curves_are_the_cli_json_key_by_key(tmp_path, plan_file, cli_args, keywords):
    cli = cli_curves(tmp_path, plan_file, *cli_args)
    ours = uwllf.experiment_curves(uwllf.Scenario.default(), tmp_path / "py", plan=str(plan_file), **keywords)
    assert set(ours) == set(cli)
    for key in sorted(set(cli) - DIFFERS):
        assert ours[key] == cli[key], key
    assert cli["points"] == len(ours["points"]) == 4
    assert {p["engine"] for p in ours["points"]} == {keywords["engine"]}
    assert (tmp_path / "py" / "curves.csv").is_file() and (tmp_path / "py" / "curves.json").is_file()


def test_a_plan_dict_and_a_rerun_that_resumes(tmp_path, plan_file):
    s = uwllf.Scenario.default()
    first = uwllf.experiment_curves(s, tmp_path / "run", plan=PLAN, engine="montecarlo", samples=2000)
    assert first["resumed_solutions"] == 0 and first["plan"] == "dict"
    again = uwllf.experiment_curves(s, tmp_path / "run", plan=PLAN, engine="montecarlo", samples=2000)
    assert again["resumed_solutions"] == 1, "the two fractions share one solution, taken from curves.json"
    assert again["configurations"] == first["configurations"]
    # The same plan from a file is the same run: only its name in the records differs.
    from_file = uwllf.experiment_curves(s, tmp_path / "file", plan=str(plan_file), engine="montecarlo", samples=2000)
    assert from_file["configurations"] == first["configurations"]


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"engine": "mitsuba"}, "engine must be"),
        ({"engine": "montecarlo", "samples": 1}, "samples must be at least 2 paths a run"),
        ({"engine": "montecarlo", "target_se": 0.0}, "target_se must be a positive fraction"),
        ({"engine": "montecarlo", "max_paths": 10}, "max_paths must lie in"),
        ({"plan": "table9"}, "unknown plan `table9`"),
        ({"plan": {"distances_m": [1.0]}}, "plan: the dict has no intensity_fractions"),
        ({"plan": {**PLAN, "distances_m": [-1.0]}}, "plan: "),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(tmp_path, keywords, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        uwllf.experiment_curves(uwllf.Scenario.default(), tmp_path / "out", **keywords)
    assert not (tmp_path / "out").exists()
