#!/usr/bin/env python3
"""Independent reference for the uwllf model's test values (X-Val source of tests/paper.rs).

Written from docs/model.md alone, in plain Python (no numpy), with brute-force numerics: the
Petzold table is interpolated and renormalised here by its own rule, the path integral of
Eq. 6 is a composite Simpson rule on a fine uniform grid (no splitting at the cone), and the
contrast follows Eq. 7. Run: python3 tools/reference_model.py
"""
import math

TSV = "data/petzold_1972.tsv"


def petzold(column="pf_turbid"):
    rows, header = [], None
    for line in open(TSV):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split("\t")
        if header is None:
            header = [h.strip() for h in f]
            continue
        rows.append((float(f[0]), float(f[header.index(column)])))
    ang = [r[0] for r in rows]
    val = [r[1] for r in rows]
    m = math.log(val[1] / val[0]) / math.log(ang[1] / ang[0])

    def raw(theta_deg):
        if theta_deg <= ang[0]:
            return val[0] * (theta_deg / ang[0]) ** m
        if theta_deg >= ang[-1]:
            return val[-1]
        lo, hi = 0, len(ang) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if ang[mid] <= theta_deg:
                lo = mid
            else:
                hi = mid
        t = (theta_deg - ang[lo]) / (ang[hi] - ang[lo])
        return math.exp((1 - t) * math.log(val[lo]) + t * math.log(val[hi]))

    # Normalise: 2π ∫ p sinθ dθ over [0, π]. Below the first angle the power law is
    # integrated by its sin-series, each table segment by a 4000-interval Simpson rule (the
    # integrand is smooth inside a segment; the kinks sit at the segment ends).
    t0, p0 = math.radians(ang[0]), val[0]
    total = p0 * t0 ** (-m) * (t0 ** (m + 2) / (m + 2) - t0 ** (m + 4) / (6 * (m + 4)) + t0 ** (m + 6) / (120 * (m + 6)))
    for i in range(len(ang) - 1):
        a, b = math.radians(ang[i]), math.radians(ang[i + 1])
        n = 4000
        h = (b - a) / n
        seg = 0.0
        for j in range(n + 1):
            th = a + j * h
            w = 1 if j in (0, n) else (4 if j % 2 else 2)
            seg += w * raw(math.degrees(th)) * math.sin(th)
        total += seg * h / 3
    total *= 2 * math.pi
    return (lambda cos_t: raw(math.degrees(math.acos(max(-1.0, min(1.0, cos_t))))) / total), 1.0 / total


C = 7 / 5.10
K = C / 2.7
ALBEDO = 1.824 / 2.190
B = ALBEDO * C
RHO, TAU, DF = 0.6, 0.9, 1 / 1.4
I, PHI = 2.24e5, 0.14
SRC = (1.35, 0.0, 0.0)
AIM = (0.0, 0.0, 5.10)


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def norm(a):
    return math.sqrt(dot(a, a))


AX = tuple(x / norm(sub(AIM, SRC)) for x in sub(AIM, SRC))
F = 2.5 - 1.5 * math.log10(2 * math.pi / PHI)


def e_src(p, spread="hemisphere"):
    d = sub(p, SRC)
    l = norm(d)
    cosang = dot(d, AX) / l
    in_cone = cosang >= math.cos(PHI / 2)
    g = l * K / (4 * math.pi) * math.exp(-K * l) * max(F, 0) * (1 + 7 * math.sqrt(2 * math.pi / PHI) * math.exp(-K * l))
    spread_here = cosang >= 0 if spread == "hemisphere" else in_cone
    return I / l**2 * ((math.exp(-C * l) if in_cone else 0.0) + (g if spread_here else 0.0))


def received(r):
    e = e_src((0, 0, r))
    erd = e * math.exp(-C * r) * RHO * TAU * DF**2 / 4
    ers = e * math.exp(-K * r) * RHO * TAU * DF**2 * r * K * (1 + 7 * math.sqrt(2) * math.exp(-K * r)) / 7.81
    return erd, ers


def path(p_of_cos, a, b, n=2_000_000):
    """Composite Simpson on [a, b] along the axis."""
    h = (b - a) / n

    def f(s):
        p = (0.0, 0.0, s)
        d = sub(p, SRC)
        l = norm(d)
        cos_t = -d[2] / l
        return e_src(p) * B * p_of_cos(cos_t) * math.exp(-C * s)

    tot = f(a) + f(b)
    for i in range(1, n):
        tot += (4 if i % 2 else 2) * f(a + i * h)
    return tot * h / 3


if __name__ == "__main__":
    p, factor = petzold()
    print(f"Petzold turbid normalisation factor {factor:.6f}")
    r = 5.10
    erd, ers = received(r)
    print(f"E_src(5.10) = {e_src((0, 0, r)):.6f} lx")
    print(f"E_Rd = {erd:.9e} lx, E_Rs = {ers:.9e} lx, E_Rsum = {erd + ers:.9e} lx")
    lt = (erd + ers) / (math.pi * TAU * DF**2 / 4)
    lp = path(p, 0.0, r)
    lb = lp + path(p, r, 40.0)
    print(f"L_T = {lt:.9e}, L(0, r0) = {lp:.9e}, L(0, r2) = {lb:.9e} cd/m2")
    print(f"C(5.10) = {(lt + lp - lb) / lb:.9f}")
    for r in (1.0, 3.0):
        erd, ers = received(r)
        lt = (erd + ers) / (math.pi * TAU * DF**2 / 4)
        lp = path(p, 0.0, r, 400_000)
        print(f"r = {r}: E_Rsum = {erd + ers:.9e} lx, L(0,r) = {lp:.9e}, C = {(lt + lp - lb) / lb:.9f}")
