"""The model's curve as an ``xarray.Dataset`` (``uwllf.curve_dataset``), for users of xarray.

The same numbers as ``uwllf.curve``: one data variable a quantity along the coordinate
``range_m`` (with ``range_al`` beside it), each with its unit in ``attrs["units"]`` (from the
key's suffix: ``_lx``, ``_cd_m2``, ``_m``; the contrast and the flags are dimensionless), and the
model's warnings in the dataset's ``attrs["warnings"]``. xarray is optional: without it,
``curve_dataset`` raises ``ImportError`` saying so, and ``uwllf.curve`` needs nothing.
"""

from typing import Any

import numpy.typing as npt

from ._uwllf import Scenario, curve

# Key suffix -> unit, longest first.
_UNITS = (("_cd_m2", "cd/m²"), ("_lx", "lx"), ("_al", "AL"), ("_m", "m"))


def _unit(key: str) -> str:
    for suffix, unit in _UNITS:
        if key.endswith(suffix):
            return unit
    return "1"


def curve_dataset(scenario: Scenario, ranges_m: npt.ArrayLike) -> Any:
    """``uwllf.curve(scenario, ranges_m)`` as an ``xarray.Dataset`` on the coordinate
    ``range_m`` [m]; raises ``ImportError`` when xarray is not installed."""
    try:
        import xarray as xr
    except ImportError as e:
        raise ImportError("uwllf.curve_dataset needs xarray (pip install xarray); uwllf.curve returns the same numbers as numpy arrays") from e
    c = curve(scenario, ranges_m)
    warnings = c.pop("warnings")
    ranges = c.pop("range_m")
    coords = {"range_m": ("range_m", ranges, {"units": "m"})}
    al = c.pop("range_al")
    coords["range_al"] = ("range_m", al, {"units": "AL"})
    data = {k: ("range_m", v, {"units": _unit(k)}) for k, v in c.items()}
    return xr.Dataset(data, coords=coords, attrs={"warnings": list(warnings)})
