#!/usr/bin/env python3
"""Two `uwllf field` outputs compared point by point, by bands of range: the relative
difference of the target luminance L_T (max, 99th percentile, median), the absolute
difference of the contrast C, and that difference over max(|C|, 0.1) (the contrast's error
where it matters against a threshold); the last row takes every point. For a model change or a numerical setting, e.g. the board's
return grid (docs/multiple-scattering.md section 4):

    uwllf field -o A            # the reference (say, a finer grid)
    uwllf field -o B            # the change
    python3 scripts/field-diff.py A/field.csv B/field.csv
"""
import csv
import sys

BANDS = [(0, 0.5), (0.5, 1), (1, 2), (2, 4), (4, 8), (8, 1e9)]


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    value = lambda v: float(v) if v else None  # empty: the point has no value
    return [(float(r["range_m"]), value(r["target_luminance_cd_m2"]), value(r["contrast"])) for r in rows]


def quantile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = load(sys.argv[1]), load(sys.argv[2])
    if len(a) != len(b) or any(x[0] != y[0] for x, y in zip(a, b)):
        sys.exit("the two fields are not on the same grid")
    valued = [(x[1] is None or x[2] is None, y[1] is None or y[2] is None) for x, y in zip(a, b)]
    if any(p != q for p, q in valued):
        print(f"points with a value in one field only: {sum(p != q for p, q in valued)}")
    pairs_all = [(x, y) for (x, y), (p, q) in zip(zip(a, b), valued) if not (p or q)]
    print(f"points without a value in either: {sum(p or q for p, q in valued)}")
    print(f"{'range [m]':>12} {'points':>7} {'L_T max':>9} {'p99':>9} {'median':>9} {'C abs max':>10} {'p99':>9}"
          f" {'C rel max':>10} {'p99':>9}")
    for lo, hi in BANDS + [(0, 1e9)]:
        pairs = [(x, y) for x, y in pairs_all if lo <= x[0] < hi]
        if not pairs:
            continue
        rel = [abs(y[1] / x[1] - 1) if x[1] != 0 else (0.0 if y[1] == 0 else float("inf")) for x, y in pairs]
        dc = [abs(y[2] - x[2]) for x, y in pairs]
        dcr = [abs(y[2] - x[2]) / max(abs(x[2]), 0.1) for x, y in pairs]
        band = "all" if (lo, hi) == (0, 1e9) else f"{lo}-{hi if hi < 1e9 else ''}"
        print(f"{band:>12} {len(pairs):7d} {max(rel):9.2e} {quantile(rel, 0.99):9.2e} {quantile(rel, 0.5):9.2e} "
              f"{max(dc):10.2e} {quantile(dc, 0.99):9.2e} {max(dcr):10.2e} {quantile(dcr, 0.99):9.2e}")


if __name__ == "__main__":
    main()
