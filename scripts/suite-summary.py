#!/usr/bin/env python3
"""Summarise `uwllf validate --suite -o DIR` as the Markdown table of README.md.

Usage: scripts/suite-summary.py DIR

For each scenario of DIR/suite.csv and each model reading: the share of points within 10 % of
the Monte Carlo, and the median |relative error| of the background, L_T and C; then the
detection distances of DIR/detection.csv (Monte Carlo with its interval, and each reading);
then, for the multiple-scattering reading, the goals of docs/multiple-scattering.md §6 over the
ranges from 0.5 AL to 1 AL past each run's Monte Carlo detection distance (`L_T` and the
background within 10 %, `E_Rsum` within 5 %, `C` within 10 % where |C| >= 0.05), and the median
ratio of its path luminance to the Monte Carlo's at each range in AL.
"""
import csv
import statistics
import sys
from collections import defaultdict

READINGS = ["multiple", "duntley-hemisphere", "duntley-cone"]
SHORT = {"background_luminance_cd_m2": "background", "target_luminance_cd_m2": "L_T", "contrast": "C"}


def main(d):
    rows = list(csv.DictReader(open(f"{d}/suite.csv")))
    order, errs = [], defaultdict(list)
    for r in rows:
        name = r["scenario"] + (" (pool)" if r["pool"] == "true" else "")
        if name not in order:
            order.append(name)
        try:
            e = abs(float(r["relative_error"]))
        except ValueError:
            continue
        errs[(name, r["reading"], r["quantity"])].append(e)
        errs[(name, r["reading"], "all")].append(e)
    det = {}
    for r in csv.DictReader(open(f"{d}/detection.csv")):
        det[r["scenario"] + (" (pool)" if r["pool"] == "true" else "")] = r

    def med(k):
        v = errs.get(k)
        return f"{100 * statistics.median(v):.0f}" if v else "-"

    print("| scenario | within 10 %: multiple / hemisphere / cone | median error, multiple: background, L_T, C | "
          "median error, hemisphere: background, L_T, C | DD [m]: MC (interval) | multiple | hemisphere | cone |")
    print("|---|---|---|---|---|---|---|---|")
    for name in order:
        within = []
        for rd in READINGS:
            v = errs[(name, rd, "all")]
            within.append(f"{100 * sum(e <= 0.1 for e in v) / len(v):.0f} %")
        m = ", ".join(med((name, "multiple", q)) for q in SHORT)
        h = ", ".join(med((name, "duntley-hemisphere", q)) for q in SHORT)
        r = det.get(name)
        if r:
            f = lambda k: f"{float(r[k]):.2f}"
            if r["mc_beyond_last_range"] == "true":
                # Still detectable at the last range: the distance is at least that.
                mc = f"≥ {f('last_range_m')}"
            else:
                mc = f"{f('mc_dd_m')} ({f('mc_dd_low_m')}–{f('mc_dd_high_m')})"
            dd = [f(f"{rd}_dd_m") if r[f"{rd}_dd_m"] else "-" for rd in READINGS]
        else:
            mc, dd = "-", ["-"] * 3
        print(f"| {name} | {' / '.join(within)} | {m} % | {h} % | {mc} | {' | '.join(dd)} |")
    for rd in READINGS:
        v = [e for (n, r, q), es in errs.items() if r == rd and q == "all" for e in es]
        print(f"\n{rd}: {sum(e <= 0.1 for e in v)} of {len(v)} points within 10 % "
              f"({100 * sum(e <= 0.1 for e in v) / len(v):.0f} %), median error {100 * statistics.median(v):.0f} %", end="")
    print()
    goals(rows, det)


# quantity: (tolerance, least |Monte Carlo value| judged)
GOALS = {
    "target_luminance_cd_m2": (0.10, 0.0),
    "background_luminance_cd_m2": (0.10, 0.0),
    "e_rsum_lx": (0.05, 0.0),
    "contrast": (0.10, 0.05),
}


def window_end_al(d):
    """The goals' last range [AL]: 1 AL past the Monte Carlo's detection distance, or every
    range where the target is still detectable at the last one."""
    if d["mc_beyond_last_range"] == "true" or not d["mc_dd_al"]:
        return float("inf")
    return float(d["mc_dd_al"]) + 1.0


# The Monte Carlo's relative standard error at which the goals are stated.
PRECISE = 0.03


def goals(rows, det):
    """The multiple reading against the goals, from 0.5 AL to 1 AL past the Monte Carlo's DD:
    over every point, over the points where the Monte Carlo's relative standard error is at
    most 3 % (the goals' condition), and the verdicts (holds within 10 % with the Monte Carlo
    known well enough to tell, fails by more even allowing 2 standard errors, else undecided)."""
    met, judged, path = defaultdict(int), defaultdict(int), defaultdict(list)
    met_precise, precise, verdicts = defaultdict(int), defaultdict(int), defaultdict(lambda: defaultdict(int))
    for r in rows:
        if r["reading"] != "multiple":
            continue
        name = r["scenario"] + (" (pool)" if r["pool"] == "true" else "")
        try:
            model, mc = float(r["model"]), float(r["mc"])
        except ValueError:
            continue
        al = float(r["range_al"])
        if r["quantity"] == "path_luminance_cd_m2" and mc > 0:
            path[al].append(model / mc)
        d = det.get(name)
        if r["quantity"] not in GOALS or d is None or not (0.5 <= al <= window_end_al(d)):
            continue
        tol, least = GOALS[r["quantity"]]
        if abs(mc) < least or mc == 0:
            continue
        q = r["quantity"]
        ok = abs(model / mc - 1.0) <= tol
        judged[q] += 1
        met[q] += ok
        verdicts[q][r["verdict"]] += 1
        if float(r["mc_stderr"]) <= PRECISE * abs(mc):
            precise[q] += 1
            met_precise[q] += ok
    names = {"target_luminance_cd_m2": "L_T (10 %)", "background_luminance_cd_m2": "background (10 %)",
             "e_rsum_lx": "E_Rsum (5 %)", "contrast": "C (10 %, |C| >= 0.05)"}
    print("\nmultiple against the goals, 0.5 AL to the Monte Carlo's DD + 1 AL: " +
          ", ".join(f"{names[q]} {met[q]}/{judged[q]}" for q in GOALS))
    print(f"the same where the Monte Carlo's standard error is at most {PRECISE:.0%}: " +
          ", ".join(f"{names[q]} {met_precise[q]}/{precise[q]}" for q in GOALS))
    print("verdicts (holds / fails / undecided): " +
          ", ".join(f"{names[q].split(' (')[0]} {verdicts[q]['holds']} / {verdicts[q]['fails']} / "
                    f"{verdicts[q]['undecided']}" for q in GOALS))
    print("multiple's path luminance / Monte Carlo's, median by range: " +
          ", ".join(f"{al:g} AL {statistics.median(v):.2f}" for al, v in sorted(path.items())))

if __name__ == "__main__":
    main(sys.argv[1])
