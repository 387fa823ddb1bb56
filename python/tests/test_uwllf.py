"""The Python module against the `uwllf` binary: the same scenario gives the same numbers to the
last digit, arrays have their documented shapes and dtypes, bad input raises the named
exception.

The binary's path is in the environment variable ``UWLLF_BIN`` (``.ci/run`` sets it to the one
it built); without it the comparisons fail rather than pass unchecked.
"""

import json
import os
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import uwllf

REPO = Path(__file__).resolve().parents[2]


def uwllf_bin():
    path = os.environ.get("UWLLF_BIN")
    if not path:
        pytest.fail("UWLLF_BIN is not set: point it at the uwllf binary to compare with (e.g. target/release/uwllf)")
    return path


def cli_json(*args, cwd=None):
    """What ``uwllf ARGS --format json`` prints, parsed."""
    out = subprocess.run(
        [uwllf_bin(), *args, "--format", "json"], check=True, capture_output=True, text=True, cwd=cwd
    )
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def default():
    return uwllf.Scenario.default()


# --- the same numbers as the CLI ---------------------------------------------------------------


def test_model_of_the_default_is_the_cli_json(default):
    assert uwllf.model(default) == cli_json("model")


def test_model_at_a_range_is_the_cli_json(default):
    assert uwllf.model(default, range_m=3.25) == cli_json("model", "--range-m", "3.25")


def test_detect_of_the_default_is_the_cli_json(default):
    assert uwllf.detect(default) == cli_json("detect")


def test_the_model_in_the_pool_is_the_cli_json(default):
    pool = default.in_pool()
    assert pool.pool_reflectance == 0.3 and default.pool_reflectance is None
    assert uwllf.model(pool) == cli_json("model", "--pool")
    assert uwllf.detect(pool) == cli_json("detect", "--pool")
    dark = default.in_pool(reflectance=0.1, camera_from_wall_m=1.0)
    assert uwllf.model(dark) == cli_json("model", "--pool", "--pool-reflectance", "0.1", "--camera-from-wall-m", "1")
    # A changed copy keeps its pool; `reflectance=None` is open water again.
    assert pool.with_water(albedo=0.8).pool_reflectance == 0.3
    assert uwllf.model(pool.in_pool(reflectance=None)) == uwllf.model(default)


def test_a_loaded_file_is_the_cli_json():
    path = REPO / "scenarios" / "default.toml"
    assert uwllf.model(uwllf.Scenario.load(path)) == cli_json("model", str(path))


def test_curve_is_the_cli_curve(default):
    ranges = np.arange(1.0, 10.01, 0.5)
    c = uwllf.curve(default, ranges_m=ranges)
    out = subprocess.run(
        [uwllf_bin(), "model", "--from-m", "1", "--to-m", "10", "--step-m", "0.5", "--format", "json"],
        check=True,
        capture_output=True,
        text=True,
    )
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(lines) == len(ranges)
    for key in ["range_m", "range_al", "e_rd_lx", "e_rs_lx", "e_rsum_lx", "target_luminance_cd_m2",
                "path_luminance_cd_m2", "background_luminance_cd_m2"]:
        assert c[key].tolist() == [line[key] for line in lines], key
    assert c["contrast"].tolist() == [line["contrast"] for line in lines]
    for key in ["energy_ok", "contrast_ok", "detectable", "imaging"]:
        assert c[key].tolist() == [line[key] for line in lines], key
    assert c["layer"].tolist() == [line["layer"] for line in lines]


def test_a_changed_water_is_the_cli_with_that_file(default, tmp_path):
    changed = default.with_water(c_per_m=1.2, albedo=0.7).with_source(0, intensity_cd=5e4)
    path = tmp_path / "changed.toml"
    path.write_text(changed.to_toml())
    cli = cli_json("model", str(path))
    ours = uwllf.model(uwllf.Scenario.load(path))
    assert ours == cli
    # The change itself gives the same numbers as the file it writes (only the origin differs).
    direct = uwllf.model(changed)
    for d in (direct, ours):
        d.pop("scenario_origin")
    assert direct == ours
    assert cli["scenario"]["water"]["c_per_m"] == 1.2


def test_render_is_the_cli_render(default, tmp_path):
    r = uwllf.render(default, resolution_px=(64, 48), seed=7)
    radiance = tmp_path / "radiance.npy"
    summary = cli_json(
        "render", "--resolution", "64x48", "--seed", "7", "-o", str(tmp_path / "image.png"),
        "--radiance", str(radiance),
    )
    assert np.array_equal(np.load(radiance), r["radiance"])
    for key in ["measured_contrast", "luminance_contrast", "model_contrast", "exposure_s", "gain_dn_per_e",
                "saturated_pixels", "range_m", "seed", "noise"]:
        assert r[key] == summary[key], key
    assert summary["target_pixels"] == int((r["mask"] == 255).sum())
    assert summary["background_pixels"] == int((r["mask"] == 128).sum())


def test_field_is_the_cli_field_csv(default, tmp_path):
    f = uwllf.field(default, points=(16, 12))
    out = tmp_path / "field"
    cli_json("field", "--resolution", "16x12", "-o", str(out))
    rows = (out / "field.csv").read_text().splitlines()
    header = rows[0].split(",")
    table = [dict(zip(header, r.split(","))) for r in rows[1:]]
    assert len(table) == 16 * 12
    for i, row in enumerate(table):
        iz, ix = divmod(i, 16)
        assert float(row["x_m"]) == f["x_m"][ix] and float(row["z_m"]) == f["z_m"][iz]
        for key in ["e_tsum_lx", "e_lilf_lx", "e_hclf_lx", "e_rdlf_lx", "e_pplf_lx", "e_blf_lx",
                    "target_luminance_cd_m2", "path_luminance_cd_m2", "background_luminance_cd_m2"]:
            assert float(row[key]) == f[key][iz, ix], (key, ix, iz)
        assert (row["contrast"] == "") == bool(np.isnan(f["contrast"][iz, ix]))
        if row["contrast"]:
            assert float(row["contrast"]) == f["contrast"][iz, ix]


def test_montecarlo_is_the_cli_montecarlo(default):
    ours = uwllf.montecarlo(default, samples=4000, seed=3)
    cli = cli_json("montecarlo", "--axis", "--samples", "4000", "--seed", "3")
    assert set(ours) <= set(cli), set(ours) - set(cli)
    for key, value in ours.items():
        assert value == cli[key], key
    at = uwllf.montecarlo(default, range_m=3.0, samples=2000, seed=5, max_scatter=8)
    cli_at = cli_json("montecarlo", "--axis", "--range-m", "3", "--samples", "2000", "--seed", "5", "--max-scatter", "8")
    assert {k: cli_at[k] for k in at} == at


def test_montecarlo_image_is_the_cli_image(default, tmp_path):
    ours = uwllf.montecarlo(default, resolution_px=(16, 12), samples=6, seed=3, max_scatter=8)
    cli = cli_json("montecarlo", "--resolution", "16x12", "--samples", "6", "--seed", "3", "--max-scatter", "8",
                   "-o", str(tmp_path / "mc"))
    for key in ["luminance", "stderr"]:
        assert ours[key].shape == (12, 16) and ours[key].dtype == np.float64, key
        assert np.array_equal(ours[key], np.load(tmp_path / "mc" / f"{key}.npy")), key
    assert ours["regions"].dtype == np.uint8 and set(np.unique(ours["regions"])) <= {0, 128, 255}
    for name, key in [("target", "target_mean_cd_m2"), ("background_ring", "background_ring_mean_cd_m2")]:
        region = cli["regions"][name]
        assert (ours[key], ours[f"{key}_stderr"]) == ((region["mean"], region["stderr"]) if region else (None, None))
    assert ours["samples_per_pixel"] == 6 and ours["resolution_px"] == (16, 12)
    assert ours["vertices"] == cli["vertices"]


def test_montecarlo_values_come_with_standard_errors(default):
    m = uwllf.montecarlo(default, samples=2000, seed=1)
    for key in ["target_luminance_cd_m2", "path_luminance_cd_m2", "background_luminance_cd_m2", "contrast",
                "received_illuminance_lx"]:
        assert m[key] > 0 and m[f"{key}_stderr"] > 0, key
    parts = m["single_scatter_path_luminance_cd_m2"] + m["multiple_scatter_path_luminance_cd_m2"]
    assert parts == pytest.approx(m["target_run_path_luminance_cd_m2"], rel=1e-9)
    # The path in front of the board is the background less what the board blocks of it.
    blocked = m["background_luminance_cd_m2"] - m["path_luminance_cd_m2"]
    assert blocked == pytest.approx(m["blocked_luminance_cd_m2"], rel=1e-9)


# --- shapes, dtypes, units ---------------------------------------------------------------------


def test_render_arrays_have_shape_height_by_width(default):
    r = uwllf.render(default, range_m=4.0, resolution_px=(40, 30), noise=False)
    assert r["image"].shape == (30, 40) and r["image"].dtype == np.uint16
    assert r["mask"].shape == (30, 40) and r["mask"].dtype == np.uint8
    assert r["radiance"].shape == (30, 40) and r["radiance"].dtype == np.float64
    assert r["range_m"] == 4.0
    assert set(np.unique(r["mask"])) <= {0, 128, 255}
    assert (r["mask"] == 255).any() and (r["mask"] == 128).any()
    assert np.isfinite(r["radiance"]).all() and (r["radiance"] > 0).all()


def test_field_arrays_are_rows_by_columns_with_coordinates(default):
    f = uwllf.field(default, x_m=(-1.0, 1.0), z_m=(0.5, 6.0), points=(9, 7), exact=True)
    assert np.allclose(f["x_m"], np.linspace(-1.0, 1.0, 9), rtol=0, atol=1e-15)
    assert f["x_m"].shape == (9,) and f["z_m"].shape == (7,) and f["y_m"] == 0.0
    assert f["z_m"][0] == 0.5 and f["z_m"][-1] == 6.0
    for key in ["e_tsum_lx", "e_pplf_lx", "target_luminance_cd_m2", "contrast", "defined"]:
        assert f[key].shape == (7, 9), key
    assert f["defined"].all()
    total = sum(f[f"e_{l}_lx"] for l in ["lilf", "hclf", "rdlf", "pplf", "blf"])
    assert np.allclose(total, f["e_tsum_lx"], rtol=1e-12, atol=0)


def test_noise_off_is_deterministic_and_noise_follows_the_seed(default):
    a = uwllf.render(default, resolution_px=(32, 24), noise=False, seed=1)["image"]
    b = uwllf.render(default, resolution_px=(32, 24), noise=False, seed=2)["image"]
    assert np.array_equal(a, b)
    n1 = uwllf.render(default, resolution_px=(32, 24), seed=1)["image"]
    n1_again = uwllf.render(default, resolution_px=(32, 24), seed=1)["image"]
    n2 = uwllf.render(default, resolution_px=(32, 24), seed=2)["image"]
    assert np.array_equal(n1, n1_again) and not np.array_equal(n1, n2)


def test_curve_arrays_are_one_entry_a_range(default):
    ranges = np.linspace(0.5, 12.0, 47)
    c = uwllf.curve(default, ranges_m=ranges)
    for key, value in c.items():
        if key != "warnings":
            assert value.shape == ranges.shape, key
    assert c["range_m"].tolist() == ranges.tolist()
    assert c["e_rsum_lx"].dtype == np.float64 and c["detectable"].dtype == np.bool_
    assert np.array_equal(np.isnan(c["contrast"]), ~c["contrast_defined"])
    # E_Rsum rises while the off-axis beam (S0 = 1.35 m, 7.6 deg) comes to cover the target,
    # then falls with range (Eq. 3-5: exp(-c r) and the spreading).
    far = c["range_m"] >= 4.0  # past the peak (3.75 m on this grid)
    assert (np.diff(c["e_rsum_lx"][far]) < 0).all()
    assert c["e_rsum_lx"][0] < c["e_rsum_lx"].max()
    # A list works as well as an array.
    assert uwllf.curve(default, ranges_m=[1, 2, 3])["range_m"].tolist() == [1.0, 2.0, 3.0]


def test_to_toml_reads_back_to_the_same_scenario(default):
    again = uwllf.Scenario.from_toml(default.to_toml())
    a, b = uwllf.model(default), uwllf.model(again)
    assert a.pop("scenario_origin") == "embedded default scenario"
    assert b.pop("scenario_origin") == "scenario text"
    assert a == b


def test_a_change_returns_a_new_scenario(default):
    before = uwllf.model(default)
    clearer = default.with_water(c_per_m=0.8)
    assert uwllf.model(default) == before
    assert uwllf.model(clearer)["e_rsum_lx"] > before["e_rsum_lx"]
    assert uwllf.model(clearer)["scenario"]["water"]["c_per_m"] == 0.8
    wider = default.with_source(0, divergence_rad=0.5)
    assert wider.to_toml() != default.to_toml()
    assert uwllf.model(wider)["scenario"]["sources"][0]["divergence_rad"] == 0.5
    assert uwllf.model(default.with_water(phase="coastal"))["scenario"]["water"]["phase"] == {
        "kind": "petzold",
        "water": "coastal",
    }


# --- bad input ---------------------------------------------------------------------------------

SCENARIO_ERRORS = [
    # (change, words the message must hold: key, value, unit)
    (lambda s: s.with_water(c_per_m=-1.0), ["water.c_per_m", "with_water(c_per_m=…)", "-1", "1/m"]),
    (lambda s: s.with_water(c_per_m=float("nan")), ["water.c_per_m", "NaN", "1/m"]),
    (lambda s: s.with_water(albedo=1.5), ["water.albedo", "with_water(albedo=…)", "1.5"]),
    (lambda s: s.with_water(phase="murky"), ["water.phase", "murky"]),
    (lambda s: s.with_source(0, divergence_rad=-0.1), ["sources[0].divergence_rad", "-0.1", "rad"]),
    (lambda s: s.with_source(0, intensity_cd=-5.0), ["sources[0].intensity_cd", "-5", "cd"]),
    (lambda s: uwllf.Scenario.from_toml("schema_version = 1\n[water]\nc_per_m = 'x'\n"), ["scenario text:3", "c_per_m"]),
    (lambda s: uwllf.Scenario.from_toml(s.to_toml().replace("[camera]", "[camera]\nzoom = 3")), ["zoom"]),
    (lambda s: uwllf.Scenario.from_toml("not toml ["), ["scenario text:1"]),
]


@pytest.mark.parametrize("change,words", SCENARIO_ERRORS)
def test_bad_scenarios_raise_scenario_error_naming_key_value_unit(default, change, words):
    with pytest.raises(uwllf.ScenarioError) as e:
        change(default)
    for w in words:
        assert w in str(e.value), (w, str(e.value))
    assert isinstance(e.value, ValueError)


SCENARIO_ERROR_FIELDS = [
    # (change, key (its start), value, unit)
    (lambda s: s.with_water(c_per_m=-1.5), "water.c_per_m", "-1.5", "1/m"),
    (lambda s: s.with_water(albedo=1.5), "water.albedo", "1.5", "1"),
    (lambda s: s.with_source(0, divergence_rad=-0.1), "sources[0].divergence_rad", "-0.1", "rad"),
    (lambda s: s.with_water(phase="murky"), "water.phase", "murky", "1"),
    (lambda s: uwllf.Scenario.from_toml("schema_version = 1\n[water]\nc_per_m = 'x'\n"), "water.c_per_m", None, None),
]


@pytest.mark.parametrize("change,key,value,unit", SCENARIO_ERROR_FIELDS)
def test_scenario_error_names_key_value_and_unit_as_attributes(default, change, key, value, unit):
    with pytest.raises(uwllf.ScenarioError) as e:
        change(default)
    assert e.value.key.startswith(key), e.value.key
    assert (e.value.value, e.value.unit) == (value, unit), str(e.value)
    assert e.value.reason in str(e.value) and e.value.origin in str(e.value)
    assert e.value.line is None or e.value.line >= 1


BAD_ARGUMENTS = [
    (lambda s: s.with_source(3, intensity_cd=1.0), ValueError, "no source 3"),
    (lambda s: s.with_source(-1, intensity_cd=1.0), ValueError, "no source -1"),
    (lambda s: s.with_water(phase=[]), ValueError, "at least one"),
    (lambda s: s.with_water(phase=3), ValueError, "phase"),
    (lambda s: uwllf.model(s, range_m=-3.0), ValueError, "-3 m"),
    (lambda s: uwllf.model(s, range_m=float("inf")), ValueError, "range_m"),
    (lambda s: uwllf.curve(s, ranges_m=np.array([3.0, 2.0])), ValueError, "ranges_m"),
    (lambda s: uwllf.curve(s, ranges_m=np.array([1.0, float("nan")])), ValueError, "ranges_m"),
    (lambda s: uwllf.render(s, resolution_px=(0, 10)), ValueError, "resolution_px"),
    (lambda s: uwllf.render(s, resolution_px=(100000, 10)), ValueError, "resolution_px"),
    (lambda s: uwllf.render(s, range_m=0.0), ValueError, "range_m"),
    (lambda s: uwllf.field(s, z_m=(-1.0, 3.0)), ValueError, "field"),
    (lambda s: uwllf.montecarlo(s, samples=1), ValueError, "samples"),
    (lambda s: uwllf.montecarlo(s, range_m=-2.0), ValueError, "range_m"),
    (lambda s: uwllf.montecarlo(s, samples=10, max_scatter=0), ValueError, "max_scatter"),
    (lambda s: uwllf.montecarlo(s, resolution_px=(0, 10)), ValueError, "resolution_px"),
    (lambda s: uwllf.montecarlo(s, resolution_px=(8000, 8000), samples=64), ValueError, "paths"),
    (lambda s: uwllf.montecarlo(s, resolution_px=(8, 8), samples=1), ValueError, "samples"),
    (lambda s: uwllf.field(s, x_m=(float("nan"), 1.0)), ValueError, "field"),
    (lambda s: uwllf.field(s, points=(0, 4)), ValueError, "field"),
    (lambda s: s.in_pool(reflectance=1.5), ValueError, "reflectance must lie in [0, 1], got 1.5"),
    (lambda s: s.in_pool(camera_from_wall_m=9.0), ValueError, "camera_from_wall_m"),
    (lambda s: uwllf.Scenario.load("/nonexistent/uwllf/scenario.toml"), FileNotFoundError, "scenario.toml"),
    (lambda s: uwllf.Scenario.load(REPO / "scenarios"), IsADirectoryError, "scenarios"),
]


@pytest.mark.parametrize("call,kind,words", BAD_ARGUMENTS)
def test_bad_arguments_raise_value_error_or_os_error(default, call, kind, words):
    with pytest.raises(kind) as e:
        call(default)
    assert words in str(e.value)
    assert not isinstance(e.value, uwllf.ScenarioError), "a bad argument is not a bad scenario"


def test_a_warned_scenario_warns(default):
    text = default.to_toml().replace("position_m = [", "position_m = [0.0, 0.0, -1.0]\n# was [", 1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = uwllf.Scenario.from_toml(text)
    assert s.warnings, "a source behind the camera is warned about"
    assert any("sources[0]" in str(w.message) for w in caught)
