"""Ctrl-C (SIGINT) stops a long call with KeyboardInterrupt, and the module works after it."""

import os
import signal
import threading
import time

import pytest

import numpy as np
import uwllf


@pytest.fixture(scope="module")
def default():
    return uwllf.Scenario.default()


def interrupted_after(seconds, call):
    """Runs ``call`` with SIGINT sent to this process after ``seconds``; the seconds until
    ``call`` raised KeyboardInterrupt (the test fails if it returns)."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.monotonic() - start


def test_ctrl_c_stops_montecarlo(default):
    # The time of 20 000 paths, to size a run that would take far longer than the wait.
    start = time.monotonic()
    uwllf.montecarlo(default, samples=20_000, seed=2)
    per_path = (time.monotonic() - start) / 20_000
    samples = min(max(int(60.0 / per_path), 200_000), 1_000_000_000)
    took = interrupted_after(0.5, lambda: uwllf.montecarlo(default, samples=samples, seed=2))
    # The whole run would take about a minute; stopped, it ends within a round of paths.
    assert took < 0.5 + 10.0, f"{took:.1f} s for a run of {samples} paths ({per_path * samples:.0f} s whole)"
    # The module still works, and gives what it gave before.
    again = uwllf.montecarlo(default, samples=2000, seed=1)
    assert again == uwllf.montecarlo(default, samples=2000, seed=1)


def test_ctrl_c_stops_a_montecarlo_image(default):
    # 256 × 192 pixels at 512 paths a pixel: some 2.5e7 paths, many minutes; each row is short.
    took = interrupted_after(0.5, lambda: uwllf.montecarlo(default, resolution_px=(256, 192), samples=512, seed=2))
    assert took < 0.5 + 10.0, f"{took:.1f} s"
    small = uwllf.montecarlo(default, resolution_px=(8, 6), samples=4, seed=1)
    assert np.array_equal(small["luminance"], uwllf.montecarlo(default, resolution_px=(8, 6), samples=4, seed=1)["luminance"])


def with_design(scenario, **settings):
    """``scenario`` with its ``[design]`` settings replaced by ``settings``."""
    lines = [l for l in scenario.to_toml().splitlines() if l.split("=")[0].strip() not in settings]
    at = lines.index("[design]") + 1
    lines[at:at] = [f"{k} = {v}" for k, v in settings.items()]
    return uwllf.Scenario.from_toml("\n".join(lines) + "\n")


def test_ctrl_c_stops_design(default, tmp_path):
    # The largest sweep, 16 times the default's divergences: far longer than the wait.
    large = with_design(default, phi_steps=4096, intensity_steps=4096)
    start = time.monotonic()
    uwllf.design(with_design(default, phi_steps=16, intensity_steps=4096), field=False)
    whole = (time.monotonic() - start) * 4096 / 16
    report = tmp_path / "report"
    took = interrupted_after(0.5, lambda: uwllf.design(large, field=False, report_dir=report))
    assert took < min(0.5 + 10.0, 0.5 * whole), f"{took:.1f} s of a sweep of about {whole:.0f} s"
    # A stopped design writes no report.
    assert not (report / "summary.json").exists()
    assert uwllf.design(default, field=False)["sweep"]["phi_rad"].shape == (256,)


def test_ctrl_c_stops_the_monte_carlo_check_of_a_design(default):
    # A check of far more paths than the wait allows: 2e7 at the design range, about 20 times
    # the default's (tens of minutes); the default sweep before it takes a few seconds.
    start = time.monotonic()
    uwllf.design(default, field=False)
    sweep = time.monotonic() - start
    wait = sweep + 2.0
    took = interrupted_after(
        wait, lambda: uwllf.design(default, field=False, verify=True, samples=20_000_000, seed=1)
    )
    # Stopped, it ends within a round of paths (the check alone would take tens of minutes).
    assert took < wait + 10.0, f"{took:.1f} s (interrupted after {wait:.1f} s)"


def test_ctrl_c_stops_experiment_curves_by_transport(default, tmp_path):
    # One distance and divergence at 1e8 paths a run: tens of minutes of tracing, far longer
    # than the wait; a round of paths takes well under a second.
    plan = {"distances_m": [3.0], "intensity_fractions": [1.0], "divergences_deg": [8.0]}
    run = tmp_path / "curves"
    took = interrupted_after(
        0.5,
        lambda: uwllf.experiment_curves(default, run, plan=plan, engine="montecarlo", samples=100_000_000),
    )
    assert took < 0.5 + 10.0, f"{took:.1f} s"
    # The module still works, on the same directory (other options: force).
    again = uwllf.experiment_curves(default, run, plan=plan, engine="montecarlo", samples=2000, force=True)
    assert len(again["points"]) == 1


def test_ctrl_c_stops_render(default):
    # The largest image, 4096 × 4096: some 50 times the camera's 640 × 480, tens of seconds.
    took = interrupted_after(0.5, lambda: uwllf.render(default, resolution_px=(4096, 4096), noise=False))
    assert took < 0.5 + 5.0, f"{took:.1f} s"
    small = uwllf.render(default, resolution_px=(64, 48), noise=False)
    assert small["image"].shape == (48, 64)


def test_ctrl_c_stops_a_suite_configuration_and_leaves_it_pending(tmp_path):
    import shutil
    from pathlib import Path

    shipped = Path(__file__).resolve().parents[2] / "scenarios" / "validation"
    suite = tmp_path / "suite"
    suite.mkdir()
    shutil.copy(shipped / "hg-0.8.toml", suite / "hg-0.8.toml")
    out = tmp_path / "out"
    # 2e7 paths a run at two ranges: tens of minutes, far longer than the wait.
    options = uwllf.SuiteOptions(suite, samples=20_000_000, seed=3, ranges_al=[1.0, 3.0])
    assert uwllf.suite_open(options, out) == ["hg-0.8"]
    took = interrupted_after(1.0, lambda: uwllf.suite_run_configuration(options, out, "hg-0.8", threads=2))
    assert took < 1.0 + 10.0, f"{took:.1f} s"
    # Stopped, not failed: nothing recorded, the configuration still pending.
    assert not (out / "runs" / "hg-0.8.json").exists()
    assert not (out / "failed" / "hg-0.8.json").exists()
    assert uwllf.suite_open(options, out) == ["hg-0.8"]
