#!/usr/bin/env python3
"""An independent check of the model's scattered light on a face (docs/multiple-scattering.md
§6, the fourteenth session): one top-hat cone lamp in infinite water with a Henyey–Greenstein
phase function, the irradiance its scattered light puts on faces towards `normal` at points.

Two estimates, neither using the project's code:
- `single`: single scattering by quadrature, `∫_cone dω ∫ ds I e^{−cs} c ω₀ p(θ) e^{−cr}/r²
  max(0, −v̂·n)` (Gauss–Legendre in the cone's polar angle and the range, midpoints in azimuth);
- `mc`: every order, by photons from the lamp with next-event estimation at every collision
  towards each point (the point's distance clamped at 1 cm, which biases it low by about
  (2/3) c · 1 cm, 1 % at c = 1.5 /m; heavy-tailed where the albedo is high: compare runs of
  several seeds there).

With `"quantity": "emission"` and `"out": [x, y, z]` the Monte Carlo gives instead the
scattered light's in-scatter towards `out` at each point, `c ω₀ ∫ p(ω · out) L_s(ω) dω`
[cd/m³], `L_s` the light scattered at least once (the model's tabulated emission, §2–3), and the
quadrature is left out.

Usage: scripts/face-light-check.py '{"c": 1.5, "albedo": 0.7, "g": 0.8, "pos": [1.35, 0, 0],
    "aim": [0, 0, 4.7], "div": 0.14, "I": 224000, "points": [[0, 0, 0.3333]],
    "normal": [0, 0, -1], "n": 1000000, "seed": 1}'
Prints, per point, lx: the single scattering and the Monte Carlo with its standard error.
"""
import json
import sys

import numpy as np


def hg(g):
    return lambda mu: (1 - g * g) / (4 * np.pi * (1 + g * g - 2 * g * mu) ** 1.5)


def sample_hg(g, rng, n):
    s = (1 - g * g) / (1 - g + 2 * g * rng.random(n))
    return np.clip((1 + g * g - s * s) / (2 * g), -1.0, 1.0)


def frame(axis):
    t = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(axis, t)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def turn(u, mu, rng):
    """Each direction of `u` turned by the polar cosine `mu` at a uniform azimuth."""
    n = len(mu)
    phi = 2 * np.pi * rng.random(n)
    st = np.sqrt(np.maximum(0, 1 - mu * mu))
    pick = np.where(np.abs(u[:, 0]) < 0.9, 0, 1)
    t = np.zeros_like(u)
    t[np.arange(n), pick] = 1
    v1 = np.cross(u, t)
    v1 /= np.linalg.norm(v1, axis=1)[:, None]
    v2 = np.cross(u, v1)
    return u * mu[:, None] + v1 * (st * np.cos(phi))[:, None] + v2 * (st * np.sin(phi))[:, None]


def single(cfg, points, normal):
    c, w0, p = cfg["c"], cfg["albedo"], hg(cfg["g"])
    pos, half, intensity = np.array(cfg["pos"], float), cfg["div"] / 2, cfg["I"]
    axis = np.array(cfg["aim"], float) - pos
    axis /= np.linalg.norm(axis)
    e1, e2 = frame(axis)
    xg, wg = np.polynomial.legendre.leggauss(32)
    cos_t = np.cos(half) + (1 - np.cos(half)) * (xg + 1) / 2
    w_cos = wg * (1 - np.cos(half)) / 2
    azimuths = 64
    phi = (np.arange(azimuths) + 0.5) * 2 * np.pi / azimuths
    xd, wd = np.polynomial.legendre.leggauss(3000)
    dmax = 25 / c
    d = (xd + 1) / 2 * dmax
    wdd = wd * dmax / 2
    out = []
    for q in points:
        total = 0.0
        for a, wa in zip(cos_t, w_cos):
            st = np.sqrt(1 - a * a)
            dirs = axis[None, :] * a + (e1[None, :] * np.cos(phi)[:, None] + e2[None, :] * np.sin(phi)[:, None]) * st
            x = pos[None, None, :] + dirs[:, None, :] * d[None, :, None]
            v = q - x
            r = np.linalg.norm(v, axis=2)
            vh = v / r[..., None]
            mu = np.einsum("ij,ikj->ik", dirs, vh)
            cos_in = np.maximum(-(vh @ normal), 0)
            f = intensity * np.exp(-c * d)[None, :] * c * w0 * p(mu) * np.exp(-c * r) / r**2 * cos_in
            total += wa * 2 * np.pi / azimuths * (f * wdd[None, :]).sum()
        out.append(total)
    return out


def monte_carlo(cfg, points, normal, out=None):
    c, w0, g = cfg["c"], cfg["albedo"], cfg["g"]
    p = hg(g)
    pos, half, intensity = np.array(cfg["pos"], float), cfg["div"] / 2, cfg["I"]
    axis = np.array(cfg["aim"], float) - pos
    axis /= np.linalg.norm(axis)
    e1, e2 = frame(axis)
    flux = intensity * 2 * np.pi * (1 - np.cos(half))
    rng = np.random.default_rng(cfg.get("seed", 1))
    total_n, batch = int(cfg.get("n", 1_000_000)), 250_000
    sums, squares, done = np.zeros(len(points)), np.zeros(len(points)), 0
    while done < total_n:
        n = min(batch, total_n - done)
        done += n
        mu = 1 - rng.random(n) * (1 - np.cos(half))
        phi = 2 * np.pi * rng.random(n)
        st = np.sqrt(1 - mu * mu)
        u = axis * mu[:, None] + (e1 * np.cos(phi)[:, None] + e2 * np.sin(phi)[:, None]) * st[:, None]
        x = np.tile(pos, (n, 1))
        w = np.ones(n)
        per = np.zeros((n, len(points)))
        alive = np.arange(n)
        while len(alive):
            step = -np.log(rng.random(len(alive))) / c
            x[alive] += u[alive] * step[:, None]
            for k, q in enumerate(points):
                v = q - x[alive]
                r = np.linalg.norm(v, axis=1)
                v /= r[:, None]
                r = np.maximum(r, 0.01)
                # What the light arriving from the collision gives: on the face, its cosine; as
                # emission, its scattering towards `out`.
                towards = np.maximum(-(v @ normal), 0) if out is None else c * w0 * p(v @ out)
                per[alive, k] += w[alive] * w0 * p(np.sum(u[alive] * v, 1)) * np.exp(-c * r) / r**2 * towards
            w[alive] *= w0
            u[alive] = turn(u[alive], sample_hg(g, rng, len(alive)), rng)
            low = alive[w[alive] < 1e-3]
            if len(low):
                w[low] = np.where(rng.random(len(low)) < 0.1, w[low] * 10, 0)
            far = np.linalg.norm(x[alive] - pos, axis=1) > 40 / c
            alive = alive[(w[alive] > 0) & ~far]
        sums += per.sum(0)
        squares += (per**2).sum(0)
    mean = sums / total_n
    stderr = np.sqrt(np.maximum(squares / total_n - mean**2, 0) / total_n)
    return mean * flux, stderr * flux


def main():
    cfg = json.loads(sys.argv[1])
    points = [np.array(q, float) for q in cfg["points"]]
    normal = np.array(cfg.get("normal", [0, 0, -1]), float)
    normal /= np.linalg.norm(normal)
    if cfg.get("quantity", "planar") == "emission":
        out = np.array(cfg["out"], float)
        out /= np.linalg.norm(out)
        mc, se = monte_carlo(cfg, points, normal, out)
        print("point_m                      mc_cd_m3       mc_stderr")
        for q, m, s in zip(points, mc, se):
            print(f"{str(q.tolist()):28s} {m:<14.6g} {s:.2g}")
        return
    exact = single(cfg, points, normal)
    mc, se = monte_carlo(cfg, points, normal)
    print("point_m                      single_lx      mc_lx          mc_stderr")
    for q, e, m, s in zip(points, exact, mc, se):
        print(f"{str(q.tolist()):28s} {e:<14.6g} {m:<14.6g} {s:.2g}")


if __name__ == "__main__":
    main()
