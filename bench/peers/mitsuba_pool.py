#!/usr/bin/env python3
"""Render uwllf's Monte Carlo scene in Mitsuba 3 and compare the images region by region.

A hand-run peer check (not CI) of ``uwllf montecarlo`` (image mode). The script runs uwllf
(or reads an existing output directory of it), reads its ``scene.json``, builds the same
scene in Mitsuba 3, renders it with ``prbvolpath`` (or ``volpath``) and compares the mean luminance over uwllf's
regions (``regions.png``: target = 255, background ring = 128) with standard errors, the
difference in units of the combined standard error (z) and the wall times. Where the scene
allows it (no pool, no backdrop, and albedo 0 or ``max_scatter = 1``) a third, deterministic
reference is computed by quadrature: the directly lit target and the single-scattered beam.

Install
-------
::

    python3 -m venv /tmp/mitsuba-venv
    /tmp/mitsuba-venv/bin/pip install mitsuba numpy        # Mitsuba 3.9.1 was used
    apt-get install -y libllvm19    # the LLVM (CPU JIT) variants; Dr.Jit finds
                                    # libLLVM-19.so itself, or set
                                    # DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so
    cargo build --release -p uwllf

With Debian bookworm's LLVM 15 alone the ``llvm_ad_*`` variants crash; ``--variant
scalar_rgb`` (or ``scalar_spectral``) needs no LLVM but is several times slower.

Usage
-----
::

    PY=/tmp/mitsuba-venv/bin/python
    # one comparison (runs uwllf, then Mitsuba):
    $PY bench/peers/mitsuba_pool.py bench/peers/hg092.toml --resolution 160x120 \\
        --samples 64 --max-scatter 1 --range-m 5.1 --json /tmp/cmp.json
    # an existing uwllf output directory instead of running uwllf:
    $PY bench/peers/mitsuba_pool.py --uwllf-dir montecarlo-out
    # the set of RESULTS.md (albedo 0, single scattering, multiple scattering; HG and Petzold):
    $PY bench/peers/mitsuba_pool.py --suite --resolution 160x120 --json /tmp/suite.json
    # checks of the Mitsuba side alone (orientation, units, max_depth):
    $PY bench/peers/mitsuba_pool.py --selftest

Scene mapping (uwllf ``scene.json`` -> Mitsuba)
-----------------------------------------------
- Units: uwllf works photometrically (cd, lx, cd/m²). Transport is linear and has one band,
  so a ``spot`` emitter whose ``intensity`` (radiant intensity at the centre, "power per
  sr") is set to the lamp's cd makes Mitsuba's pixel values come out in cd/m². In the mono
  variants (default ``llvm_ad_mono``) the film has one channel; in RGB variants the
  intensity is grey ``[I, I, I]`` and the script reads the mean of the three (equal)
  channels; spectral variants are refused (the emitter's spectrum would be weighted).
- Lamps: ``spot`` with ``cutoff_angle`` = the half-angle in degrees (Mitsuba's cutoff is the
  half-angle) and ``beam_width`` = cutoff·(1 − 1e-6): Mitsuba's linear fall-off between the
  two then vanishes and the cone is uwllf's top hat (checked by ``--selftest``).
- Camera: ``perspective`` at the origin looking +z, ``fov_axis = x``, fov = 2·atan(tan_half_
  horizontal), box reconstruction filter (uwllf jitters uniformly inside the pixel), inside the
  medium. Mitsuba's ``look_at`` puts world +x on the image's *left*; uwllf's x is right, so
  the whole scene is mirrored (x -> −x) when it is built (``--selftest`` checks it with an
  off-centre board).
- Water: ``homogeneous`` medium, ``sigma_t`` = c, ``albedo`` = b/c; phase ``hg`` (exact) for
  Henyey–Greenstein, or ``tabphase`` for a table. ``tabphase`` wants values on a regular grid in
  cos θ on [−1, 1]; the script resamples uwllf's ``phase_table`` (log-linear in θ) to
  ``--tab-n`` nodes, which blunts a forward peak narrower than the first node's angle
  (the output says by how much: p(0) and the mean cosine g before and after).
- Surfaces: the board is a ``rectangle`` with a ``twosided`` ``diffuse`` BSDF (uwllf's board
  reflects on both faces), interior and exterior media the water. The pool: walls at x_min,
  x_max, floor y_min and the far wall z_max as twosided diffuse rectangles (open towards −z:
  the walls run to z = −40 m, e^(−40 c) is nothing), the water surface y_max a black
  rectangle (reflectance 0: a path ends there, as in uwllf). A backdrop is a 400 m square.
- Integrator: ``prbvolpath`` by default: its shadow rays take the analytic transmittance of a
  homogeneous medium, where ``volpath``'s are a 0/1 estimate (a collision kills the ray), which
  survives 7 optical lengths with probability 1e-3. ``prbvolpath`` does not start camera rays
  inside a medium, so the pinhole is wrapped in a 0.1 mm sphere with a ``null`` BSDF and the
  water on both sides (0.014 % of attenuation missed at c = 1.37 /m). Both reach a surface from
  the camera by free flight only (probability e^(−c r)): the directly lit target at 5.1 m needs
  ~1e3 times the paths uwllf needs, hence ``--crop`` and ``--mitsuba-spp``.
- Depth: uwllf's ``max_scatter`` counts scattering events (water and surfaces); Mitsuba's
  ``max_depth`` counts path segments including the emitter connection, so max_depth =
  max_scatter + 1 (1: only directly visible emitters; checked by ``--selftest``).

Statistics
----------
Mitsuba has no per-pixel error output, so it renders ``--repeats`` independent images (seeds
0, 1, ...; ``--mitsuba-spp`` paths a pixel in all, split evenly): the per-pixel standard error
is the spread of the repeats / sqrt(repeats), and a region's standard error is
sqrt(Σ σ_p²)/n over its pixels (as uwllf's ``summary.json`` does it). The time to reach 5 %
standard error on a region mean is *extrapolated* from the measured run with σ ∝ 1/sqrt(time):
t₅ = t·(σ_rel/0.05)². Mitsuba's time is the sum of the repeats' render times after a warm-up
render that compiles the JIT kernels (its time is reported apart); uwllf's is ``wall_s`` of
its ``summary.json``. Both use all cores of the machine.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
TARGET_LABEL = 255
RING_LABEL = 128
REL_GOAL = 0.05

# --------------------------------------------------------------------------------------
# uwllf side
# --------------------------------------------------------------------------------------


def run_uwllf(binary: str, scenario: str | None, resolution: str, samples: int, max_scatter: int,
              seed: int, range_m: float | None, pool: bool, out_dir: Path) -> None:
    cmd = [binary, "montecarlo"]
    if scenario:
        cmd.append(scenario)
    cmd += ["--resolution", resolution, "--samples", str(samples), "--max-scatter", str(max_scatter),
            "--seed", str(seed), "--quiet", "-o", str(out_dir)]
    if range_m is not None:
        cmd += ["--range-m", str(range_m)]
    if pool:
        cmd.append("--pool")
    print("$ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def read_uwllf(dir_: Path, mi) -> dict:
    scene = json.loads((dir_ / "scene.json").read_text())
    summary = json.loads((dir_ / "summary.json").read_text())
    lum = np.load(dir_ / "luminance.npy")
    err = np.load(dir_ / "stderr.npy")
    regions = np.array(mi.Bitmap(str(dir_ / "regions.png")), copy=True)
    if regions.ndim == 3:
        regions = regions[..., 0]
    return {"scene": scene, "summary": summary, "luminance": lum, "stderr": err, "regions": regions}


# --------------------------------------------------------------------------------------
# Mitsuba scene
# --------------------------------------------------------------------------------------


def mirror(v) -> list[float]:
    """uwllf's camera frame (x right) to Mitsuba's world as seen by its look_at camera."""
    return [-float(v[0]), float(v[1]), float(v[2])]


def perpendicular(d) -> list[float]:
    d = np.asarray(d, float)
    a = np.array([0.0, 1.0, 0.0]) if abs(d[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = a - d * a.dot(d)
    return list(u / np.linalg.norm(u))


def rect_transform(mi, centre, half_a, half_b, normal):
    """Mitsuba's rectangle ([-1, 1]², normal +z) onto centre + s·half_a + t·half_b."""
    m = np.eye(4)
    m[:3, 0] = half_a
    m[:3, 1] = half_b
    m[:3, 2] = normal
    m[:3, 3] = centre
    return mi.ScalarTransform4f(m.tolist())


def table_cdf(theta, p):
    """Mass of p with scattering angle below each table angle (trapezoid in θ); what the table
    lacks of 1 (the peak below its first angle) is put below the first angle."""
    theta = np.asarray(theta, float)
    p = np.asarray(p, float)
    f = 2 * math.pi * p * np.sin(theta)
    mass = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(theta))])
    norm = mass[-1]
    return mass + (1.0 - norm), norm


def resample_table(theta, p, n):
    """uwllf's p(θ) table on n regular nodes in μ = cos θ (tabphase's grid, μ from −1 to 1),
    each node the mean of p over its cell [μ − Δ/2, μ + Δ/2] (so the masses are kept; the
    peak narrower than a cell is spread over it: that is the blunting)."""
    theta = np.asarray(theta, float)
    cdf, _ = table_cdf(theta, p)
    mu = np.linspace(-1.0, 1.0, n)
    h = mu[1] - mu[0]
    edges = np.clip(np.concatenate([[-1.0], 0.5 * (mu[1:] + mu[:-1]), [1.0]]), -1, 1)
    th_e = np.arccos(edges)  # decreasing
    mass_below = np.interp(th_e, theta, cdf, right=1.0)
    # Below the table's first angle the mass grows to cdf[0] at theta[0]: linear in θ² there.
    small = th_e < theta[0]
    mass_below[small] = cdf[0] * (th_e[small] / theta[0]) ** 2
    cell = mass_below[:-1] - mass_below[1:]
    width = np.diff(edges)
    vals = cell / (2 * math.pi * width)
    return mu, np.maximum(vals, 0.0)


def table_stats(theta, p):
    """Normalisation 2π∫p sinθ dθ of the table and the mean cosine, its missing peak included."""
    theta = np.asarray(theta, float)
    cdf, norm = table_cdf(theta, p)
    mid = np.cos(0.5 * (theta[1:] + theta[:-1]))
    g = cdf[0] * 1.0 + float((np.diff(cdf) * mid).sum())
    return norm, g


def tab_grid_stats(mu, vals):
    """p(0) and the mean cosine of tabphase's function (piecewise linear in μ, normalised)."""
    norm = 2 * math.pi * np.trapezoid(vals, mu)
    g = 2 * math.pi * np.trapezoid(vals * mu, mu) / norm
    return vals[-1] / norm, g


def phase_dict(scene: dict, tab_n: int, force_table: bool, notes: list[str]) -> dict:
    water = scene["water"]
    ph = water["phase"]
    if ph["kind"] == "henyey-greenstein" and not force_table:
        return {"type": "hg", "g": float(ph["g"])}
    tab = water["phase_table"]
    mu, vals = resample_table(tab["theta_rad"], tab["p_per_sr"], tab_n)
    norm, g0 = table_stats(tab["theta_rad"], tab["p_per_sr"])
    p0_new, g_new = tab_grid_stats(mu, vals)
    first_deg = math.degrees(math.acos(mu[-2]))
    notes.append(
        f"tabphase: {tab_n} nodes regular in cos θ (first node off forward at {first_deg:.3f}°): "
        f"this blunts the forward peak: p(0) {tab['p_per_sr'][0]:.4g} -> {p0_new:.4g} /sr, "
        f"mean cosine g {g0:.5f} -> {g_new:.5f} (uwllf's table holds {norm:.5f} of the mass; the rest, "
        f"below {tab['theta_rad'][0]:.1e} rad, is put in the first cell)")
    return {"type": "tabphase", "values": ",".join(f"{v:.9g}" for v in vals)}


def build_scene(mi, scene: dict, variant: str, tab_n: int = 65536, force_table: bool = False,
                notes: list[str] | None = None, integrator: str = "prbvolpath") -> dict:
    notes = notes if notes is not None else []
    img = scene["image"]
    w, h = int(img["width_px"]), int(img["height_px"])
    th, tv = float(img["tan_half_horizontal"]), float(img["tan_half_vertical"])
    if abs(tv - th * h / w) > 1e-9 * th:
        raise SystemExit(f"non-square pixels (tan_half_v {tv} != tan_half_h·H/W {th * h / w}): not supported")
    water = scene["water"]
    mono = "mono" in variant
    if "spectral" in variant:
        raise SystemExit("spectral variants weight the emitter's spectrum: use a mono or rgb variant")

    def spectrum(x):
        return float(x) if mono else {"type": "rgb", "value": [float(x)] * 3}

    ref = {"type": "ref", "id": "water"}
    media = {"interior": ref, "exterior": ref}

    def diffuse(r):
        return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": spectrum(r)}}

    d: dict = {
        "type": "scene",
        "water": {
            "type": "homogeneous",
            "sigma_t": float(water["c_per_m"]),
            "albedo": spectrum(water["albedo"]),
            "phase": phase_dict(scene, tab_n, force_table, notes),
            "sample_emitters": True,
        },
        "integrator": {"type": integrator, "max_depth": int(scene["run"]["max_scatter"]) + 1},
        # prbvolpath starts camera rays outside every medium ("TODO: support sensors inside
        # media"): a null-BSDF shell of 0.1 mm round the pinhole hands them to the water
        # (volpath, whose sensor holds the medium, passes it unchanged).
        "camera_shell": {"type": "sphere", "center": [0, 0, 0], "radius": 1e-4, "bsdf": {"type": "null"},
                         "interior": ref, "exterior": ref},
        "sensor": {
            "type": "perspective",
            "fov_axis": "x",
            "fov": math.degrees(2 * math.atan(th)),
            "near_clip": 1e-6,
            "far_clip": 1e5,
            "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 0], target=[0, 0, 1], up=[0, 1, 0]),
            "medium": ref,
            "sampler": {"type": "independent", "sample_count": 1},
            "film": {
                "type": "hdrfilm",
                "width": w,
                "height": h,
                "rfilter": {"type": "box"},
                "component_format": "float32",
            },
        },
    }
    for i, lamp in enumerate(scene["lamps"]):
        pos = mirror(lamp["position_m"])
        dirn = mirror(lamp["direction"])
        half = math.degrees(float(lamp["half_angle_rad"]))
        d[f"lamp{i}"] = {
            "type": "spot",
            "intensity": spectrum(lamp["intensity_cd"]),
            "cutoff_angle": half,
            "beam_width": half * (1 - 1e-6),
            "to_world": mi.ScalarTransform4f().look_at(
                origin=pos, target=list(np.add(pos, dirn)), up=perpendicular(dirn)),
            "medium": ref,
        }
    board = scene.get("board")
    if board:
        if board.get("pattern", "plain") != "plain":
            raise SystemExit(f"board pattern {board['pattern']!r}: only plain boards are built")
        c = mirror(board["centre_m"])
        a = np.array(mirror(board["across"])) * 0.5 * float(board["width_m"])
        u = np.array(mirror(board["up"])) * 0.5 * float(board["height_m"])
        n = np.array(mirror(board["normal"]))
        d["board"] = {"type": "rectangle", "to_world": rect_transform(mi, c, a, u, n),
                      "bsdf": diffuse(board["reflectance"]), **media}
    pool = scene.get("pool")
    if pool:
        # In uwllf coordinates, then mirrored.
        x0, x1, y0, y1, z1 = (float(pool[k]) for k in ("x_min", "x_max", "y_min", "y_max", "z_max"))
        z0 = -40.0
        zc, zh = 0.5 * (z0 + z1), 0.5 * (z1 - z0)
        xc, xh = 0.5 * (x0 + x1), 0.5 * (x1 - x0)
        yc, yh = 0.5 * (y0 + y1), 0.5 * (y1 - y0)
        r = float(pool["reflectance"])
        walls = {
            "wall_xmin": ([x0, yc, zc], [0, yh, 0], [0, 0, zh], [1, 0, 0], r),
            "wall_xmax": ([x1, yc, zc], [0, yh, 0], [0, 0, zh], [-1, 0, 0], r),
            "floor": ([xc, y0, zc], [xh, 0, 0], [0, 0, zh], [0, 1, 0], r),
            "far_wall": ([xc, yc, z1], [xh, 0, 0], [0, yh, 0], [0, 0, -1], r),
            "surface": ([xc, y1, zc], [xh, 0, 0], [0, 0, zh], [0, -1, 0], 0.0),
        }
        for name, (cc, ha, hb, nn, refl) in walls.items():
            d[name] = {"type": "rectangle",
                       "to_world": rect_transform(mi, mirror(cc), mirror(ha), mirror(hb), mirror(nn)),
                       "bsdf": diffuse(refl), **media}
    backdrop = scene.get("backdrop")
    if backdrop:
        zb = float(backdrop["z_m"])
        d["backdrop"] = {"type": "rectangle",
                         "to_world": rect_transform(mi, [0, 0, zb], [200, 0, 0], [0, 200, 0], [0, 0, -1]),
                         "bsdf": diffuse(backdrop["reflectance"]), **media}
    return d


def to_gray(img) -> np.ndarray:
    a = np.array(img, dtype=np.float64)
    if a.ndim == 3:
        a = a[..., :3].mean(axis=2) if a.shape[2] >= 3 else a[..., 0]
    return a


def crop_box(regions: np.ndarray):
    """The bounding box (x0, y0, w, h) of the target and ring pixels."""
    ys, xs = np.nonzero(regions > 0)
    x0, y0 = int(xs.min()), int(ys.min())
    return x0, y0, int(xs.max()) - x0 + 1, int(ys.max()) - y0 + 1


def render_mitsuba(mi, dr, scene_dict: dict, spp_total: int, repeats: int, crop=None,
                   lanes: int = 1 << 22) -> dict:
    """``repeats`` independent renders of ``spp_total / repeats`` paths a pixel each, every one
    in passes of at most ``lanes`` paths (Dr.Jit keeps a whole pass in memory); ``crop`` =
    (x0, y0, w, h) renders only that window of the film (the rest is NaN)."""
    W, H = scene_dict["sensor"]["film"]["width"], scene_dict["sensor"]["film"]["height"]
    if crop:
        x0, y0, cw, ch = crop
        scene_dict = dict(scene_dict)
        scene_dict["sensor"] = dict(scene_dict["sensor"])
        scene_dict["sensor"]["film"] = dict(scene_dict["sensor"]["film"], crop_offset_x=x0, crop_offset_y=y0,
                                            crop_width=cw, crop_height=ch)
    else:
        x0, y0, cw, ch = 0, 0, W, H
    scene = mi.load_dict(scene_dict)
    spp = max(1, spp_total // repeats)
    passes = max(1, math.ceil(cw * ch * spp / lanes))
    while spp % passes:
        passes += 1
    spp_pass = spp // passes
    t0 = time.perf_counter()
    to_gray(mi.render(scene, spp=spp_pass, seed=1 << 30))  # compiles the kernels
    warm_s = time.perf_counter() - t0
    imgs, times = [], []
    for k in range(repeats):
        t0 = time.perf_counter()
        acc = np.zeros((ch, cw))
        for j in range(passes):
            acc += to_gray(mi.render(scene, spp=spp_pass, seed=k * passes + j))  # forces evaluation
        times.append(time.perf_counter() - t0)
        full = np.full((H, W), np.nan)
        full[y0:y0 + ch, x0:x0 + cw] = acc / passes
        imgs.append(full)
    stack = np.stack(imgs)
    mean = stack.mean(axis=0)
    stderr = stack.std(axis=0, ddof=1) / math.sqrt(repeats) if repeats > 1 else np.full_like(mean, np.nan)
    return {"luminance": mean, "stderr": stderr, "repeats": stack, "spp_per_repeat": spp,
            "spp_total": spp * repeats, "passes": passes, "render_s": float(sum(times)), "repeat_s": times,
            "warmup_s": warm_s, "crop": [x0, y0, cw, ch], "rendered_px": cw * ch}


# --------------------------------------------------------------------------------------
# Deterministic reference: directly lit target + single-scattered beam (no pool/backdrop)
# --------------------------------------------------------------------------------------


def phase_eval(scene: dict):
    ph = scene["water"]["phase"]
    if ph["kind"] == "henyey-greenstein":
        g = float(ph["g"])
        return lambda cos: (1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * cos) ** 1.5)
    tab = scene["water"]["phase_table"]
    theta = np.asarray(tab["theta_rad"], float)
    logp = np.log(np.asarray(tab["p_per_sr"], float))
    return lambda cos: np.exp(np.interp(np.arccos(np.clip(cos, -1, 1)), theta, logp))


def board_hit(board, d):
    """Distance along unit directions d (N,3) from the origin to the board, inf where missed."""
    c = np.asarray(board["centre_m"], float)
    n = np.asarray(board["normal"], float)
    a = np.asarray(board["across"], float)
    u = np.asarray(board["up"], float)
    den = d @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (c @ n) / den
    p = d * t[:, None] - c
    ok = (t > 0) & (np.abs(p @ a) <= 0.5 * board["width_m"]) & (np.abs(p @ u) <= 0.5 * board["height_m"])
    return np.where(ok, t, np.inf)


def segment_blocked(board, pts, s):
    """Whether the segment from points pts (...,3) to the lamp at s crosses the board."""
    c = np.asarray(board["centre_m"], float)
    n = np.asarray(board["normal"], float)
    a = np.asarray(board["across"], float)
    u = np.asarray(board["up"], float)
    v = s - pts
    den = v @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        f = ((c - pts) @ n) / den
    q = pts + v * f[..., None] - c
    return (f > 1e-12) & (f < 1 - 1e-12) & (np.abs(q @ a) <= 0.5 * board["width_m"]) & \
        (np.abs(q @ u) <= 0.5 * board["height_m"])


def single_radiance(scene: dict, dirs: np.ndarray, nodes: int) -> np.ndarray:
    """Exact single-scattering radiance along unit directions ``dirs`` (N,3) from the camera:
    the directly lit target through the water, plus the beams scattered once in the water,
    by Gauss–Legendre in u = 1 − e^{−c t} on each stretch of the line of sight inside a lamp's
    cone (cut at the board), with the lamp's visibility (the board's shadow) at every node."""
    water = scene["water"]
    b = float(water["b_per_m"])
    c = float(water["c_per_m"])
    board = scene.get("board")
    p_of = phase_eval(scene)
    xg, wg = np.polynomial.legendre.leggauss(nodes)
    total = np.zeros(len(dirs))
    t_end = board_hit(board, dirs) if board else np.full(len(dirs), np.inf)
    for lamp in scene["lamps"]:
        s = np.asarray(lamp["position_m"], float)
        ax = np.asarray(lamp["direction"], float)
        cos_a = math.cos(float(lamp["half_angle_rad"]))
        I = float(lamp["intensity_cd"])
        if board:
            # Direct target: Lambertian ρ/π times the illuminance, through the water.
            hit = np.isfinite(t_end)
            if hit.any():
                ph = dirs[hit] * t_end[hit, None]
                to = s - ph
                lsq = (to * to).sum(axis=1)
                l = np.sqrt(lsq)
                n = np.asarray(board["normal"], float)
                n_cam = np.where(((dirs[hit] @ n) > 0)[:, None], -n, n)  # the face the camera sees
                cos_i = (to * n_cam).sum(axis=1) / l
                incone = ((-to) @ ax) / l >= cos_a
                e = np.where((cos_i > 0) & incone, I * cos_i / lsq * np.exp(-c * l), 0.0)
                total[hit] += float(board["reflectance"]) / math.pi * e * np.exp(-c * t_end[hit])
        if b == 0.0:
            continue
        # In-cone stretches of t·d: roots of ((w + t d)·D)² − cos²α |w + t d|² with w = −s.
        w = -s
        dD = dirs @ ax
        wD = w @ ax
        wd = dirs @ w
        A = dD ** 2 - cos_a ** 2
        B = 2 * (wD * dD - cos_a ** 2 * wd)
        C = wD ** 2 - cos_a ** 2 * (w @ w)
        disc = B * B - 4 * A * C
        sq = np.sqrt(np.maximum(disc, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r1 = np.where(disc > 0, (-B - sq) / (2 * A), 0.0)
            r2 = np.where(disc > 0, (-B + sq) / (2 * A), 0.0)
        r_lo, r_hi = np.minimum(r1, r2), np.maximum(r1, r2)
        cuts = np.stack([np.zeros(len(dirs)), np.clip(r_lo, 0, None), np.clip(r_hi, 0, None), t_end], axis=1)
        cuts = np.sort(np.minimum(cuts, t_end[:, None]), axis=1)
        for k in range(3):
            a0, a1 = cuts[:, k], cuts[:, k + 1]
            mid = np.where(np.isfinite(a1), 0.5 * (a0 + a1), a0 + 1.0)
            pm = dirs * mid[:, None] - s
            inside = (a1 > a0) & ((pm @ ax) >= np.linalg.norm(pm, axis=1) * cos_a)
            idx = np.nonzero(inside)[0]
            for chunk in np.array_split(idx, max(1, len(idx) // 4096)):
                if len(chunk) == 0:
                    continue
                lo, hi = a0[chunk], a1[chunk]
                umax = np.where(np.isfinite(hi), -np.expm1(-c * (hi - lo)), 1.0)
                uu = 0.5 * umax[:, None] * (xg[None, :] + 1)
                wu = 0.5 * umax[:, None] * wg[None, :]
                t = lo[:, None] - np.log1p(-uu) / c
                # dt = du / (c (1 − u)) and e^{−c t} = e^{−c lo} (1 − u)
                jac_tr = np.exp(-c * lo)[:, None] / c
                pts = dirs[chunk, None, :] * t[..., None]
                to = s - pts
                lsq = (to * to).sum(axis=2)
                l = np.sqrt(lsq)
                cos_sc = ((pts - s) * (-dirs[chunk, None, :])).sum(axis=2) / l
                f = b * p_of(cos_sc) * I / lsq * np.exp(-c * l)
                if board:
                    f = np.where(segment_blocked(board, pts, s), 0.0, f)
                total[chunk] += (f * wu * jac_tr).sum(axis=1)
    return total


def pixel_dirs(scene: dict, us, vs, sub: int, shifted: bool = False, closed: bool = False) -> np.ndarray:
    """Directions through a sub × sub grid of points in each pixel (us, vs); ``shifted``: the
    grid moved by a random offset inside its cell, one per pixel (so that a board edge
    parallel to the grid does not bias every pixel the same way)."""
    img = scene["image"]
    W, H = int(img["width_px"]), int(img["height_px"])
    th, tv = float(img["tan_half_horizontal"]), float(img["tan_half_vertical"])
    us, vs = np.asarray(us), np.asarray(vs)
    if closed:  # sub points from edge to edge (a probe that sees slivers at the pixel's border)
        su = sv = 0.0
        off = np.linspace(0.0, 1.0, sub)
    elif shifted:
        rng = np.random.default_rng(12345 + int(us.sum()) * 7 + int(vs.sum()))
        su, sv = rng.random(len(us))[:, None] / sub, rng.random(len(us))[:, None] / sub
    else:
        su = sv = 0.5 / sub
    if not closed:
        off = np.arange(sub) / sub
    du, dv = np.meshgrid(off, off)
    U = (us[:, None] + du.ravel()[None, :] + su).ravel()
    V = (vs[:, None] + dv.ravel()[None, :] + sv).ravel()
    d = np.stack([(2 * U / W - 1) * th, (1 - 2 * V / H) * tv, np.ones(len(U))], axis=1)
    return d / np.linalg.norm(d, axis=1)[:, None]


def reference(scene: dict, regions: np.ndarray, sub: int = 4, nodes: int = 128, sub_edge: int = 64,
              pixels: bool = False) -> dict | None:
    """Pixel means over the target and ring pixels of the exact single-scattering image
    (``max_scatter = 1``, or any max_scatter at albedo 0; no pool, no backdrop): ``sub × sub``
    stratified points a pixel, ``sub_edge × sub_edge`` (the grid shifted at random in each
    pixel) in pixels that a board edge or a cone edge on the board crosses (probed on a 9 × 9
    grid from border to border of the pixel), where the pixel mean is discontinuous. What is left of the edges' discretisation is
    a random error of about 1/sub_edge² of an edge pixel, not a bias."""
    b = float(scene["water"]["b_per_m"])
    ms = int(scene["run"]["max_scatter"])
    if scene.get("pool") or scene.get("backdrop") or not (ms == 1 or b == 0.0):
        return None
    board = scene.get("board")
    out = {}
    for name, label in (("target", TARGET_LABEL), ("background_ring", RING_LABEL)):
        vs, us = np.nonzero(regions == label)
        if len(us) == 0:
            continue
        edgy = np.zeros(len(us), bool)
        if board:
            probe = pixel_dirs(scene, us, vs, 9, closed=True)
            t = board_hit(board, probe)
            cls = np.isfinite(t).astype(int)
            for lamp in scene["lamps"]:
                s = np.asarray(lamp["position_m"], float)
                ax = np.asarray(lamp["direction"], float)
                p = probe * np.where(np.isfinite(t), t, 0.0)[:, None] - s
                lit = (p @ ax) >= np.linalg.norm(p, axis=1) * math.cos(float(lamp["half_angle_rad"]))
                cls = cls * 2 + (lit & np.isfinite(t))
            cls = cls.reshape(len(us), 81)
            edgy = (cls != cls[:, :1]).any(axis=1)
        pix = np.zeros(len(us))
        for mask, k, shifted in ((~edgy, sub, False), (edgy, sub_edge, True)):
            idx = np.nonzero(mask)[0]
            for chunk in np.array_split(idx, max(1, len(idx) * k * k // 65536)):
                if len(chunk):
                    dirs = pixel_dirs(scene, us[chunk], vs[chunk], k, shifted)
                    pix[chunk] = single_radiance(scene, dirs, nodes) \
                        .reshape(len(chunk), k * k).mean(axis=1)
        out[name] = {"mean": float(pix.mean()), "pixels": int(len(us)), "edge_pixels": int(edgy.sum())}
        if pixels:
            out[name]["image"] = (us, vs, pix, edgy)
    return out


# --------------------------------------------------------------------------------------
# Comparison
# --------------------------------------------------------------------------------------


def region_stats(lum, err, regions, label):
    m = regions == label
    n = int(m.sum())
    if n == 0:
        return None
    return {"mean": float(lum[m].mean()), "stderr": float(math.sqrt((err[m] ** 2).sum()) / n), "pixels": n}


def t5(t, st):
    if st is None or st["mean"] <= 0 or not math.isfinite(st["stderr"]):
        return None
    rel = st["stderr"] / st["mean"]
    return t * (rel / REL_GOAL) ** 2


def compare(u: dict, m: dict, ref: dict | None) -> dict:
    res = {}
    t_u = float(u["summary"]["wall_s"])
    t_m = m["render_s"]
    for name, label in (("target", TARGET_LABEL), ("background_ring", RING_LABEL)):
        su = region_stats(u["luminance"], u["stderr"], u["regions"], label)
        sm = region_stats(m["luminance"], m["stderr"], u["regions"], label)
        if su is None:
            continue
        # The spread of the repeats' region means: a cross-check of the pixel-sum estimate.
        mask = u["regions"] == label
        reps = m["repeats"][:, mask].mean(axis=1)
        sm["stderr_from_repeat_means"] = float(reps.std(ddof=1) / math.sqrt(len(reps))) if len(reps) > 1 else None
        comb = math.hypot(su["stderr"], sm["stderr"])
        row = {
            "uwllf": su, "mitsuba": sm,
            "rel_diff": (sm["mean"] - su["mean"]) / su["mean"] if su["mean"] else None,
            "z": (sm["mean"] - su["mean"]) / comb if comb > 0 else None,
            "t5_uwllf_s": t5(t_u, su), "t5_mitsuba_s": t5(t_m, sm),
        }
        if row["t5_uwllf_s"] and row["t5_mitsuba_s"]:
            row["t5_ratio_mitsuba_over_uwllf"] = row["t5_mitsuba_s"] / row["t5_uwllf_s"]
        if ref and name in ref:
            r = ref[name]["mean"]
            row["reference"] = r
            row["uwllf_vs_reference"] = {"rel": (su["mean"] - r) / r, "z": (su["mean"] - r) / su["stderr"]}
            row["mitsuba_vs_reference"] = {"rel": (sm["mean"] - r) / r, "z": (sm["mean"] - r) / sm["stderr"]}
        res[name] = row
    return res


def fmt(x, p=4):
    if x is None:
        return "—"
    return f"{x:.{p}g}"


def print_case(label: str, case: dict) -> None:
    print(f"\n== {label}: {case['settings']}")
    for n in case.get("notes", []):
        print(f"   note: {n}")
    print(f"   wall: uwllf {case['uwllf_wall_s']:.2f} s ({case['uwllf_threads']} threads), "
          f"Mitsuba {case['mitsuba_render_s']:.2f} s render ({case['mitsuba_repeats']} × "
          f"{case['mitsuba_spp_per_repeat']} spp on {case['mitsuba_rendered_px']} px; uwllf "
          f"{case['settings']['uwllf_spp']} spp on {case['uwllf_rendered_px']} px) + {case['mitsuba_warmup_s']:.2f} s warm-up/JIT")
    hdr = (f"   {'region':16} {'uwllf mean ± se':>22} {'Mitsuba mean ± se':>22} {'diff %':>8} {'z':>6}"
           f" {'ref':>10} {'u-ref %':>8} {'m-ref %':>8} {'t5 u [s]':>9} {'t5 m [s]':>9} {'m/u':>6}")
    print(hdr)
    for name, r in case["regions"].items():
        u, m = r["uwllf"], r["mitsuba"]
        ref = r.get("reference")
        print(f"   {name:16} {u['mean']:>11.5g} ± {u['stderr']:<8.2g} {m['mean']:>11.5g} ± {m['stderr']:<8.2g}"
              f" {100 * r['rel_diff']:>8.3f} {fmt(r['z'], 3):>6}"
              f" {fmt(ref, 6):>10} {fmt(100 * r['uwllf_vs_reference']['rel'] if ref else None, 3):>8}"
              f" {fmt(100 * r['mitsuba_vs_reference']['rel'] if ref else None, 3):>8}"
              f" {fmt(r['t5_uwllf_s'], 3):>9} {fmt(r['t5_mitsuba_s'], 3):>9}"
              f" {fmt(r.get('t5_ratio_mitsuba_over_uwllf'), 3):>6}")


def run_case(mi, dr, args, label: str, scenario: str | None, max_scatter: int, range_m: float | None,
             samples: int, uwllf_dir: str | None = None, pool: bool = False, force_table: bool = False,
             mitsuba_spp: int | None = None, crop: bool | None = None) -> dict:
    tmp = None
    if uwllf_dir:
        d = Path(uwllf_dir)
    else:
        tmp = Path(tempfile.mkdtemp(prefix="uwllf-mc-"))
        d = tmp / "out"
        run_uwllf(args.uwllf, scenario, args.resolution, samples, max_scatter, args.seed, range_m, pool, d)
    u = read_uwllf(d, mi)
    sc = u["scene"]
    notes: list[str] = []
    sd = build_scene(mi, sc, args.variant, args.tab_n, force_table, notes, args.integrator)
    spp = mitsuba_spp or args.mitsuba_spp or int(sc["run"]["samples_per_pixel"])
    crop = crop_box(u["regions"]) if (args.crop if crop is None else crop) else None
    m = render_mitsuba(mi, dr, sd, spp, args.repeats, crop)
    ref = None if args.no_reference else reference(sc, u["regions"], args.ref_sub, args.ref_nodes, args.ref_sub_edge)
    if ref is None and not args.no_reference:
        notes.append("no quadrature reference (needs no pool/backdrop and max_scatter 1 or albedo 0)")
    case = {
        "label": label,
        "settings": {"scenario": scenario or "(embedded default)", "resolution": f"{sc['image']['width_px']}x{sc['image']['height_px']}",
                     "max_scatter": sc["run"]["max_scatter"], "uwllf_spp": sc["run"]["samples_per_pixel"],
                     "mitsuba_spp_total": m["spp_total"], "range_m": (sc.get("board") or {}).get("centre_m", [0, 0, None])[2],
                     "phase": sc["water"]["phase"]["kind"] + (f" g={sc['water']['phase']['g']}" if "g" in sc["water"]["phase"] else ""),
                     "mitsuba_phase": sd["water"]["phase"]["type"],
                     "albedo": sc["water"]["albedo"], "pool": bool(sc.get("pool")), "variant": args.variant,
                     "integrator": args.integrator},
        "notes": notes,
        "uwllf_wall_s": float(u["summary"]["wall_s"]),
        "uwllf_threads": u["summary"].get("threads"),
        "mitsuba_render_s": m["render_s"],
        "mitsuba_warmup_s": m["warmup_s"],
        "mitsuba_repeats": args.repeats,
        "mitsuba_spp_per_repeat": m["spp_per_repeat"],
        "mitsuba_crop_px": m["crop"],
        "mitsuba_rendered_px": m["rendered_px"],
        "uwllf_rendered_px": int(sc["image"]["width_px"]) * int(sc["image"]["height_px"]),
        "regions": compare(u, m, ref),
    }
    if args.keep:
        keep = Path(args.keep) / label.replace(" ", "_")
        keep.mkdir(parents=True, exist_ok=True)
        np.save(keep / "mitsuba_luminance.npy", m["luminance"])
        np.save(keep / "mitsuba_stderr.npy", m["stderr"])
        for f in ("luminance.npy", "stderr.npy", "regions.png", "summary.json", "scene.json"):
            shutil.copy(d / f, keep / f"uwllf_{f}")
    if tmp:
        shutil.rmtree(tmp, ignore_errors=True)
    print_case(label, case)
    return case


# --------------------------------------------------------------------------------------
# Self-test of the Mitsuba mapping (orientation, units, depth)
# --------------------------------------------------------------------------------------


def selftest(mi, dr, variant: str, integrator: str) -> int:
    """Albedo-0 scene with an off-centre board lit by an off-centre lamp: where the board lands
    in the image, its mean luminance against the quadrature reference (ρ/π·I·cos/l²·e^{−c(l+r)}
    averaged over the pixels), what max_depth 1 shows, and then single scattering (albedo 1,
    max_scatter 1) in the ring round the board against the quadrature."""
    W, H = 64, 48
    th = 0.5
    c, I, rho = 0.5, 1000.0, 0.6
    centre = np.array([0.6, 0.2, 3.0])
    board = {"centre_m": list(centre), "width_m": 0.4, "height_m": 0.3, "across": [1, 0, 0], "up": [0, 1, 0],
             "normal": [0, 0, 1], "reflectance": rho, "pattern": "plain"}
    s = np.array([0.3, -0.1, 0.0])
    lamp = {"position_m": list(s), "direction": list((centre - s) / np.linalg.norm(centre - s)),
            "half_angle_rad": 0.1, "intensity_cd": I}
    scene = {"image": {"width_px": W, "height_px": H, "tan_half_horizontal": th, "tan_half_vertical": th * H / W},
             "water": {"c_per_m": c, "b_per_m": 0.0, "albedo": 0.0, "phase": {"kind": "henyey-greenstein", "g": 0.5}},
             "lamps": [lamp], "board": board, "pool": None, "backdrop": None,
             "run": {"samples_per_pixel": 16, "max_scatter": 1, "seed": 1}}
    # uwllf's regions from the centre rays.
    v, u = np.mgrid[0:H, 0:W]
    dirs = np.stack([(2 * (u.ravel() + 0.5) / W - 1) * th, (1 - 2 * (v.ravel() + 0.5) / H) * th * H / W,
                     np.ones(W * H)], axis=1)
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    regions = np.where(np.isfinite(board_hit(board, dirs)), TARGET_LABEL, 0).reshape(H, W)
    big = dict(board, width_m=0.8, height_m=0.6)
    regions[(regions == 0) & np.isfinite(board_hit(big, dirs)).reshape(H, W)] = RING_LABEL
    ok = True
    spp = 4096
    img = to_gray(mi.render(mi.load_dict(build_scene(mi, scene, variant, integrator=integrator)), spp=spp))
    u_exp = (centre[0] / centre[2] / th + 1) * W / 2
    v_exp = (1 - centre[1] / centre[2] / (th * H / W)) * H / 2
    ys, xs = np.nonzero(img > 0.3 * img.max())
    u_got, v_got = xs.mean() + 0.5, ys.mean() + 0.5
    good = abs(u_got - u_exp) < 1.0 and abs(v_got - v_exp) < 1.0
    ok &= good
    print(f"orientation: board centre expected at pixel ({u_exp:.1f}, {v_exp:.1f}) (uwllf's projection), "
          f"found ({u_got:.1f}, {v_got:.1f}): {'OK' if good else 'WRONG'}")
    ref = reference(scene, regions)
    m = img[regions == TARGET_LABEL]
    got, se = m.mean(), m.std(ddof=1) / math.sqrt(m.size)  # the pixels differ: se is an upper bound
    r = ref["target"]["mean"]
    good = abs(got - r) < 3 * se + 0.002 * r
    ok &= good
    print(f"units: target mean {got:.5g} (± < {se:.2g}) against the quadrature {r:.5g}: ratio {got / r:.4f} "
          f"{'OK' if good else 'WRONG'}")
    sc0 = dict(scene, run=dict(scene["run"], max_scatter=0))
    img0 = to_gray(mi.render(mi.load_dict(build_scene(mi, sc0, variant, integrator=integrator)), spp=16))
    good = float(img0.max()) == 0.0
    ok &= good
    print(f"depth: max_depth 1 (max_scatter 0) image max {img0.max():.3g}, expected 0: {'OK' if good else 'WRONG'}")
    sc1 = dict(scene, water=dict(scene["water"], b_per_m=c, albedo=1.0))
    ms = []
    for k in range(4):
        im = to_gray(mi.render(mi.load_dict(build_scene(mi, sc1, variant, integrator=integrator)), spp=spp // 4, seed=k))
        ms.append(im[regions == RING_LABEL].mean())
    ref1 = reference(sc1, regions)["background_ring"]["mean"]
    got, se = float(np.mean(ms)), float(np.std(ms, ddof=1) / 2)
    good = abs(got - ref1) < 3 * se + 0.002 * ref1
    ok &= good
    print(f"single scattering (albedo 1, HG g 0.5, max_depth 2): ring mean {got:.5g} ± {se:.2g} against the "
          f"quadrature {ref1:.5g}: ratio {got / ref1:.4f} {'OK' if good else 'WRONG'}")
    return 0 if ok else 1


# --------------------------------------------------------------------------------------


# label, scenario, max_scatter, range [m], tabphase for HG, Mitsuba spp (None: uwllf's),
# crop. The correctness cases render Mitsuba's crop with many more paths (its direct target
# through 5–7 optical lengths of water is a rare event for a free-flight path tracer); the
# "equal" cases render both full frames at equal paths a pixel, for the time to 5 %.
SUITE = [
    ("albedo0 r5.1", "bench/peers/albedo0.toml", 64, 5.1, False, 65536, True),
    ("single HG0.92 r5.1", "bench/peers/hg092.toml", 1, 5.1, False, 32768, True),
    ("single HG0.92 r3.5", "bench/peers/hg092.toml", 1, 3.5, False, 8192, True),
    ("single Petzold r5.1", None, 1, 5.1, False, 32768, True),
    ("multiple HG0.92 r5.1", "bench/peers/hg092.toml", 64, 5.1, False, 16384, True),
    ("multiple HG0.92 r3.5", "bench/peers/hg092.toml", 64, 3.5, False, 4096, True),
    ("multiple Petzold r5.1", None, 64, 5.1, False, 16384, True),
    ("equal multiple HG0.92 r5.1", "bench/peers/hg092.toml", 64, 5.1, False, None, False),
    ("equal multiple HG0.92 r3.5", "bench/peers/hg092.toml", 64, 3.5, False, None, False),
    ("equal multiple Petzold r5.1", None, 64, 5.1, False, None, False),
]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario", nargs="?", help="scenario TOML for uwllf (default: its embedded default)")
    ap.add_argument("--uwllf", default=str(ROOT / "target/release/uwllf"), help="the uwllf binary")
    ap.add_argument("--uwllf-dir", help="an existing `uwllf montecarlo` output directory (uwllf is not run)")
    ap.add_argument("--resolution", default="160x120")
    ap.add_argument("--samples", type=int, default=64, help="uwllf's paths per pixel")
    ap.add_argument("--max-scatter", type=int, default=64)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--range-m", type=float)
    ap.add_argument("--pool", action="store_true", help="uwllf --pool (the paper's pool walls)")
    ap.add_argument("--variant", default="llvm_ad_mono", help="Mitsuba variant (mono or rgb)")
    ap.add_argument("--integrator", default="prbvolpath", choices=["prbvolpath", "volpath"],
                    help="Mitsuba integrator (see the docstring)")
    ap.add_argument("--mitsuba-spp", type=int, help="Mitsuba's paths per pixel in all (default uwllf's)")
    ap.add_argument("--repeats", type=int, default=4, help="independent Mitsuba renders (for its error)")
    ap.add_argument("--crop", action="store_true",
                    help="Mitsuba renders only the bounding box of the target and ring (times then "
                         "cover fewer pixels than uwllf's: see mitsuba_rendered_px)")
    ap.add_argument("--tab-n", type=int, default=65536, help="tabphase nodes (regular in cos θ)")
    ap.add_argument("--force-table", action="store_true", help="tabphase even for Henyey–Greenstein")
    ap.add_argument("--no-reference", action="store_true", help="skip the quadrature reference")
    ap.add_argument("--ref-sub", type=int, default=4, help="reference: sub × sub points a pixel")
    ap.add_argument("--ref-nodes", type=int, default=128, help="reference: Gauss–Legendre nodes a stretch")
    ap.add_argument("--ref-sub-edge", type=int, default=64, help="reference: sub × sub points in edge pixels")
    ap.add_argument("--suite", action="store_true", help="run the comparison set of RESULTS.md")
    ap.add_argument("--only", help="suite: only the cases whose label contains this")
    ap.add_argument("--suite-scale", type=int, default=1, help="suite: multiply Mitsuba's paths of the crop cases")
    ap.add_argument("--keep", help="keep both images of each case under this directory")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--selftest", action="store_true", help="check the Mitsuba mapping and stop")
    args = ap.parse_args()

    import drjit as dr
    import mitsuba as mi
    mi.set_variant(args.variant)
    print(f"Mitsuba {mi.__version__}, variant {args.variant}, {os.cpu_count()} cores", flush=True)
    if args.selftest:
        return selftest(mi, dr, args.variant, args.integrator)
    cases = []
    if args.suite:
        os.chdir(ROOT)
        for label, sc, ms, r, ft, mspp, crop in SUITE:
            if args.only and args.only not in label:
                continue
            cases.append(run_case(mi, dr, args, label, sc, ms, r, args.samples, pool=args.pool, force_table=ft,
                                  mitsuba_spp=None if mspp is None else mspp * args.suite_scale, crop=crop))
    else:
        cases.append(run_case(mi, dr, args, "case", args.scenario, args.max_scatter, args.range_m, args.samples,
                              uwllf_dir=args.uwllf_dir, pool=args.pool, force_table=args.force_table))
    if args.json:
        Path(args.json).write_text(json.dumps({"mitsuba": mi.__version__, "variant": args.variant,
                                               "cores": os.cpu_count(), "cases": cases}, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
