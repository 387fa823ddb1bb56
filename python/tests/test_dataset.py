"""``uwllf.curve_dataset``: the curve as an xarray Dataset, the same numbers as ``uwllf.curve``."""

import sys

import numpy as np
import pytest

import uwllf

xr = pytest.importorskip("xarray")


def test_the_dataset_holds_the_curves_numbers_with_their_units():
    s = uwllf.Scenario.default()
    ranges = np.linspace(0.5, 9.5, 19)
    c = uwllf.curve(s, ranges_m=ranges)
    ds = uwllf.curve_dataset(s, ranges_m=ranges)
    assert isinstance(ds, xr.Dataset)
    assert list(ds.sizes.items()) == [("range_m", 19)]
    np.testing.assert_array_equal(ds["range_m"].values, c["range_m"])
    np.testing.assert_array_equal(ds["range_al"].values, c["range_al"])
    for key in ("e_rsum_lx", "target_luminance_cd_m2", "background_luminance_cd_m2", "contrast", "detectable"):
        np.testing.assert_array_equal(ds[key].values, c[key])
    assert ds["e_rsum_lx"].attrs["units"] == "lx"
    assert ds["path_luminance_cd_m2"].attrs["units"] == "cd/m²"
    assert ds["contrast"].attrs["units"] == "1"
    assert ds["range_m"].attrs["units"] == "m" and ds["range_al"].attrs["units"] == "AL"
    assert ds.attrs["warnings"] == c["warnings"]
    # Selecting by range works as xarray users expect.
    assert float(ds["contrast"].sel(range_m=5.0).values) == pytest.approx(c["contrast"][9])


def test_without_xarray_it_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match="pip install xarray"):
        uwllf.curve_dataset(uwllf.Scenario.default(), ranges_m=[1.0, 2.0])
