"""uwllf: the underwater layered light field (IEEE Access 2018) from Python.

The model (paper Eq. 1-7), the detection scan and the renderer of the ``uwllf`` toolkit, called
directly: results are dicts of numbers and numpy arrays whose keys carry their units
(``e_rsum_lx``, ``detection_distance_m``), the same records ``uwllf ... --format json`` prints.

>>> import uwllf, numpy as np
>>> s = uwllf.Scenario.default().with_water(c_per_m=1.2)
>>> uwllf.model(s, range_m=5.1)["contrast"]            # doctest: +SKIP
>>> uwllf.curve(s, ranges_m=np.linspace(1, 10, 91))    # doctest: +SKIP
>>> uwllf.design(s, energy_margin=2.0)["phi_a_rad"]    # doctest: +SKIP
>>> uwllf.experiment_curves(s, "out/curves", engine="model")["configurations"]  # doctest: +SKIP

The validation suite runs one configuration at a time (``SuiteOptions``, ``suite_open``,
``suite_run_configuration``, ``suite_assemble``), and ``uwllf.distributed.validate_suite`` spreads
it over a Dask cluster.
"""

from ._uwllf import (
    Scenario,
    ScenarioError,
    SuiteOptions,
    __version__,
    curve,
    design,
    detect,
    experiment_curves,
    field,
    model,
    montecarlo,
    render,
    suite_assemble,
    suite_configurations,
    suite_open,
    suite_record_failure,
    suite_run_configuration,
)
from .dataset import curve_dataset

# `uwllf.distributed` (the suite on a Dask cluster) is imported on its own: it needs no Dask
# to import, but it is no part of the core API.
__all__ = [
    "Scenario",
    "ScenarioError",
    "SuiteOptions",
    "__version__",
    "curve",
    "curve_dataset",
    "design",
    "detect",
    "experiment_curves",
    "field",
    "model",
    "montecarlo",
    "render",
    "suite_assemble",
    "suite_configurations",
    "suite_open",
    "suite_record_failure",
    "suite_run_configuration",
]
