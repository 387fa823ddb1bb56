#!/usr/bin/env python3
"""Summarise `uwllf validate --suite -o DIR` as the Markdown table of README.md.

Usage: scripts/suite-summary.py DIR

For each scenario of DIR/suite.csv and each model reading: the share of points within 10 % of
the Monte Carlo, and the median |relative error| of the background, L_T and C; then the
detection distances of DIR/detection.csv (Monte Carlo with its interval, and each reading).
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
            mc = f"{'≥ ' if r['mc_beyond_last_range'] == 'true' else ''}{f('mc_dd_m')} ({f('mc_dd_low_m')}–{f('mc_dd_high_m')})"
            dd = [f(f"{rd}_dd_m") if r[f"{rd}_dd_m"] else "-" for rd in READINGS]
        else:
            mc, dd = "-", ["-"] * 3
        print(f"| {name} | {' / '.join(within)} | {m} % | {h} % | {mc} | {' | '.join(dd)} |")
    for rd in READINGS:
        v = [e for (n, r, q), es in errs.items() if r == rd and q == "all" for e in es]
        print(f"\n{rd}: {sum(e <= 0.1 for e in v)} of {len(v)} points within 10 % "
              f"({100 * sum(e <= 0.1 for e in v) / len(v):.0f} %), median error {100 * statistics.median(v):.0f} %", end="")
    print()


if __name__ == "__main__":
    main(sys.argv[1])
