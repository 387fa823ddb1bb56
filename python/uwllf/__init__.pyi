"""Type stubs of the uwllf module (the extension ``uwllf._uwllf``)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class ScenarioError(ValueError):
    """A scenario that cannot be used: the message names the file (and line), the key, the
    value and its unit; so do the attributes (``None`` where not known)."""

    origin: str
    """The file, or ``embedded default``."""
    line: Optional[int]
    """The 1-based line of the key in the file."""
    key: Optional[str]
    """The key (``water.c_per_m``; ``… (set by with_water(c_per_m=…))`` for a change)."""
    value: Optional[str]
    """The value refused, as the message shows it (``-1.5``, ``(0, 0, 2000)``, ``XYZ``)."""
    unit: Optional[str]
    """Its unit (``1/m``, ``deg``; ``1`` for a pure number or a name)."""
    reason: str
    """What is wrong, without the file and the key."""

class Scenario:
    """A resolved scenario file (docs/scenario.md), every default filled in. Immutable: the
    ``with_*`` methods return a changed copy."""

    @staticmethod
    def default() -> "Scenario":
        """The embedded default scenario: the paper's design case (Table 2, Eq. 8-9)."""
    @staticmethod
    def load(path: Union[str, "PathLike[str]"]) -> "Scenario":
        """Reads the scenario file at ``path``; ``OSError`` if unreadable, ``ScenarioError`` if
        invalid."""
    @staticmethod
    def from_toml(text: str, base_dir: Optional[Union[str, "PathLike[str]"]] = None) -> "Scenario":
        """Reads a scenario from TOML ``text``; phase tables are found relative to ``base_dir``."""
    def to_toml(self) -> str:
        """The scenario as TOML with every default filled in, changes included."""
    def with_water(
        self,
        *,
        c_per_m: Optional[float] = None,
        albedo: Optional[float] = None,
        phase: Optional[Union[str, Sequence[str]]] = None,
    ) -> "Scenario":
        """A copy with the beam attenuation ``c_per_m`` [1/m] (k follows as c / 2.7), the
        single-scattering ``albedo`` and the Petzold ``phase`` water(s) changed."""
    def with_source(
        self,
        i: int,
        *,
        divergence_rad: Optional[float] = None,
        intensity_cd: Optional[float] = None,
    ) -> "Scenario":
        """A copy with source ``i``'s full divergence [rad] and on-axis intensity [cd] changed."""
    def in_pool(self, *, reflectance: Optional[float] = 0.3, camera_from_wall_m: float = 0.5) -> "Scenario":
        """A copy in the paper's pool (its walls under the multiple-scattering model);
        ``reflectance=None``: open water again."""
    @property
    def pool_reflectance(self) -> Optional[float]: ...
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...

def model(scenario: Scenario, *, range_m: Optional[float] = None) -> Dict[str, Any]:
    """The model at ``range_m`` [m] on the axis: the dict ``uwllf model --format json`` prints."""

def curve(scenario: Scenario, ranges_m: npt.ArrayLike) -> Dict[str, Any]:
    """The model at each of ``ranges_m`` [m] (1-D, increasing): a dict of 1-D numpy arrays
    (``range_m``, ``e_rsum_lx``, ``contrast`` NaN where undefined, ``contrast_defined``, ...)
    and ``warnings``."""

def curve_dataset(scenario: Scenario, ranges_m: npt.ArrayLike) -> Any:
    """``curve(scenario, ranges_m)`` as an ``xarray.Dataset`` on the coordinate ``range_m`` [m]
    (``range_al`` beside it), each variable's unit in ``attrs["units"]``, the warnings in the
    dataset's ``attrs``; ``ImportError`` without xarray."""

def detect(scenario: Scenario) -> Dict[str, Any]:
    """The detection scan: the dict ``uwllf detect --format json`` prints."""

def design(
    scenario: Scenario,
    *,
    energy_margin: Optional[float] = None,
    contrast_margin: Optional[float] = None,
    policy: Optional[str] = None,
    budget_cd: Optional[float] = None,
    coverage_width_m: Optional[float] = None,
    phi_rad: Optional[float] = None,
    intensity_cd: Optional[float] = None,
    field: bool = True,
    report_dir: Optional[Union[str, "PathLike[str]"]] = None,
    force: bool = False,
    verify: bool = False,
    samples: Optional[int] = None,
    seed: int = 1,
    target_error: Optional[float] = None,
    max_samples: Optional[int] = None,
) -> Dict[str, Any]:
    """The design method (docs/model.md §8, Eq. 8-10): the dict ``uwllf design --format json``
    prints (``feasible``, ``phi_a_rad``, ``i_a_cd``, ``detection_distance_m``, ``water``, ...)
    plus ``sweep``: ``phi_rad`` (n_phi,) [rad], ``intensity_cd`` (n_i,) [cd] and, of shape
    (n_phi, n_i), ``e_rsum_lx`` [lx], ``contrast`` (NaN where undefined), ``feasible`` (bool),
    ``detection_distance_m`` [m] (NaN where never detectable). ``policy`` is ``"min-flux"``,
    ``"min-intensity"`` or ``"max-range"``; ``phi_rad`` and ``intensity_cd`` go together (a
    given point, verified). ``field=False`` skips the field maps. With ``report_dir`` the CLI's
    report directory is written (report.html, summary.json, sweep.csv, ...). ``verify=True``
    adds the Monte Carlo's check (``--verify``, the summary's ``verify``) at ``samples`` paths
    per range and run (default 1e6) from the streams of ``seed``; ``target_error`` takes the
    design range's run and the background's on to that relative standard error, at most
    ``max_samples`` paths a run (``--target-error``, ``--max-samples``). Raises ``ValueError`` for a
    bad argument or an unusable report directory. Ctrl-C stops the sweep within a divergence,
    or the check within a round of paths, and raises ``KeyboardInterrupt`` (no report is
    written)."""

def experiment_curves(
    scenario: Scenario,
    output_dir: Union[str, "PathLike[str]"],
    *,
    plan: Optional[Union[str, Dict[str, Sequence[float]]]] = None,
    engine: str = "model",
    samples: Optional[int] = None,
    target_se: float = 0.05,
    target_se_abs: float = 0.01,
    max_paths: int = 20_000_000,
    seed: int = 1,
    max_scatter: int = 64,
    force: bool = False,
) -> Dict[str, Any]:
    """The experiment's curves without images (docs/model.md §9, ``uwllf experiment curves``):
    the contrast C (Eq. 7) and E_Rsum (Eq. 5) on the axis at every point of ``plan`` (``"paper"``,
    Table 3, by default; a plan file's path; or a dict of ``distances_m`` [m],
    ``intensity_fractions``, ``divergences_deg`` [deg]) by ``engine`` ``"model"`` or
    ``"montecarlo"`` (``samples`` paths a run, else each point to ``max(target_se * |C|,
    target_se_abs)`` with at most ``max_paths``; streams of ``seed``), written to ``output_dir``
    (curves.csv, curves.json; a rerun resumes). Returns the dict ``uwllf experiment curves
    --format json`` prints (``configurations`` with each detection distance, DOF and
    negative-contrast zone, ``failed``, ``paths_traced``, ...) with ``points`` the list of
    every point. Raises ``ValueError`` for a bad argument or an unusable directory. Ctrl-C stops
    it and raises ``KeyboardInterrupt`` (the finished divergences stay in curves.json)."""

def field(
    scenario: Scenario,
    *,
    x_m: Tuple[float, float] = (-2.5, 2.5),
    z_m: Optional[Tuple[float, float]] = None,
    y_m: float = 0.0,
    points: Tuple[int, int] = (512, 512),
    exact: bool = False,
) -> Dict[str, Any]:
    """E_Tsum and C over the plane y = y_m (Eq. 1-2, Figure 1): ``x_m`` (columns,), ``z_m``
    (rows,) and arrays of shape (rows, columns): ``e_tsum_lx``, ``e_<level>_lx``, the
    luminances [cd/m²], ``contrast`` (NaN where undefined), ``defined``. The target's light is
    evaluated where it bends and interpolated between (within a few 1e-3, docs/model.md §6);
    ``exact=True`` evaluates every point on its own line of sight. Ctrl-C stops it and raises
    ``KeyboardInterrupt``."""

def render(
    scenario: Scenario,
    *,
    range_m: Optional[float] = None,
    resolution_px: Optional[Tuple[int, int]] = None,
    noise: bool = True,
    seed: int = 1,
) -> Dict[str, Any]:
    """One rendered frame: ``image`` (uint16 DN), ``mask`` (uint8), ``radiance`` (float64
    cd/m²), each of shape (height, width), and the exposure and contrasts. Ctrl-C stops it and
    raises ``KeyboardInterrupt``."""

def montecarlo(
    scenario: Scenario,
    *,
    range_m: Optional[float] = None,
    samples: Optional[int] = None,
    seed: int = 1,
    max_scatter: int = 64,
    resolution_px: Optional[Tuple[int, int]] = None,
) -> Dict[str, Any]:
    """Photon transport on the camera axis (``uwllf montecarlo --axis``, ``samples`` paths a
    run, default 1e6): L_T, L(0, r0), L(0, r2), C and their parts [cd/m²], each with
    ``<key>_stderr``. L(0, r0) is the background less ``blocked_luminance_cd_m2``, what the
    board hides of it, measured on the background's own paths
    (``target_run_path_luminance_cd_m2`` is the board's run's estimate); C = (L_T − blocked) /
    L(0, r2). With ``resolution_px = (width, height)`` the camera's image instead (``uwllf
    montecarlo --resolution``, ``samples`` paths a pixel, default 64): ``luminance`` and
    ``stderr`` (float64 [cd/m²], shape (height, width)), ``regions`` (uint8: 255 board, 128
    background ring, 0 the rest), ``target_mean_cd_m2`` and ``background_ring_mean_cd_m2``
    with their ``_stderr``. Ctrl-C stops it within a round of paths (a row of the image) and
    raises ``KeyboardInterrupt``."""

class SuiteOptions:
    """The options of a validation suite run (``uwllf validate --suite``), checked once; every
    ``suite_*`` function takes them first. Picklable (a Dask task carries a copy)."""

    def __init__(
        self,
        suite_dir: Union[str, "PathLike[str]"],
        *,
        samples: int = 500_000,
        seed: int = 1,
        max_scatter: int = 64,
        estimator: str = "backward",
        ranges_al: Optional[Sequence[float]] = None,
        pool: bool = False,
        only: Optional[Sequence[str]] = None,
        target_error: Optional[float] = None,
        max_samples: Optional[int] = None,
    ) -> None:
        """``samples`` paths per range and run, taken on towards the relative standard error
        ``target_error`` up to ``max_samples`` (default 8 × ``samples``), the random streams of
        ``seed``, ``max_scatter`` events a path, the ``estimator`` (``"backward"`` or
        ``"combined"``), ``ranges_al`` [AL] in place of the suite file's, ``pool`` puts every
        scenario in the paper's pool, ``only`` these configurations. ``ValueError`` for an
        option no configuration could run with."""
    @property
    def suite_dir(self) -> str:
        """The suite directory."""
    def keywords(self) -> Dict[str, Any]:
        """The keywords given (``SuiteOptions(o.suite_dir, **o.keywords())`` is a copy)."""

def suite_configurations(options: SuiteOptions) -> List[Dict[str, Any]]:
    """The configurations of the suite (``suite.toml``, or every ``*.toml``; ``only`` and
    ``ranges_al`` applied): dicts ``name``, ``file``, ``pool``, ``ranges_al`` [AL]."""

def suite_open(options: SuiteOptions, output_dir: Union[str, "PathLike[str]"], *, force: bool = False) -> List[str]:
    """Claims ``output_dir`` for the suite run of ``options`` (as ``uwllf validate --suite -o``:
    a run with the same options is resumed, other options are refused unless ``force``) and
    returns the names of the configurations not yet done."""

def suite_run_configuration(
    options: SuiteOptions, output_dir: Union[str, "PathLike[str]"], name: str, *, threads: int = 1
) -> Dict[str, Any]:
    """Runs one configuration into a directory ``suite_open`` claimed with the same options, on
    ``threads`` threads of its own, GIL released: writes ``runs/NAME.json`` (or
    ``failed/NAME.json``) and returns ``name``, ``done``, ``error``, ``wall_s``."""

def suite_record_failure(options: SuiteOptions, output_dir: Union[str, "PathLike[str]"], name: str, error: str) -> None:
    """Records that a configuration failed for good (a row of ``errors.csv``); it stays
    pending."""

def suite_assemble(options: SuiteOptions, output_dir: Union[str, "PathLike[str]"]) -> Dict[str, Any]:
    """Writes ``suite.csv``, ``suite.json``, ``detection.csv``, ``errors.csv``, ``maps/`` and
    ``report.html`` from the configurations' files and returns ``rows`` (suite.csv's rows as
    dicts), ``errors``, ``wall_s`` and ``written``."""
