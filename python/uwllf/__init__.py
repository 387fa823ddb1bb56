"""uwllf: the underwater layered light field (IEEE Access 2018) from Python.

The model (paper Eq. 1-7), the detection scan and the renderer of the ``uwllf`` toolkit, called
directly: results are dicts of numbers and numpy arrays whose keys carry their units
(``e_rsum_lx``, ``detection_distance_m``), the same records ``uwllf ... --format json`` prints.

>>> import uwllf, numpy as np
>>> s = uwllf.Scenario.default().with_water(c_per_m=1.2)
>>> uwllf.model(s, range_m=5.1)["contrast"]            # doctest: +SKIP
>>> uwllf.curve(s, ranges_m=np.linspace(1, 10, 91))    # doctest: +SKIP
"""

from ._uwllf import Scenario, ScenarioError, __version__, curve, detect, field, model, montecarlo, render

__all__ = ["Scenario", "ScenarioError", "__version__", "curve", "detect", "field", "model", "montecarlo", "render"]
