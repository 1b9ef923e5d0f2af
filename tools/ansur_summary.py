#!/usr/bin/env python3
"""Summary statistics of ANSUR II for src/body/anthropometry.cpp.

Reads the public ANSUR II CSV files (Gordon et al. 2014, US Army Natick; public domain) and
prints the C++ table that src/body/anthropometry.cpp ships, so that the default manikin
needs no data file. Plain python3, no numpy.

usage: tools/ansur_summary.py ../shared/data/anthropometry/ansur2_female.csv \
                              ../shared/data/anthropometry/ansur2_male.csv

Percentiles are unweighted, linear interpolation between order statistics (numpy's default,
Hyndman-Fan type 7). Lengths are converted from mm to m, weightkg from tenths of kg to kg.
Correlations are Pearson's r with stature; SDs use n - 1.
"""
import csv
import math
import sys

# (C++ field name, CSV column, factor to SI)
MEASURES = [
    ("stature", "stature", 1e-3),
    ("weight", "weightkg", 0.1),
    ("acromial_height", "acromialheight", 1e-3),
    ("shoulder_elbow", "shoulderelbowlength", 1e-3),
    ("forearm_hand", "forearmhandlength", 1e-3),
    ("acromion_radiale", "acromionradialelength", 1e-3),
    ("radiale_stylion", "radialestylionlength", 1e-3),
    ("hand_length", "handlength", 1e-3),
    ("palm_length", "palmlength", 1e-3),
    ("biacromial_breadth", "biacromialbreadth", 1e-3),
    ("suprasternale_height", "suprasternaleheight", 1e-3),
    ("trochanterion_height", "trochanterionheight", 1e-3),
    ("tibial_height", "tibialheight", 1e-3),
    ("lateral_malleolus_height", "lateralmalleolusheight", 1e-3),
    ("sitting_height", "sittingheight", 1e-3),
    ("span", "span", 1e-3),
]
PCTS = [1, 5, 50, 95, 99]


def percentile(sorted_x, p):
    h = (len(sorted_x) - 1) * p / 100.0
    lo = math.floor(h)
    hi = min(lo + 1, len(sorted_x) - 1)
    return sorted_x[lo] + (h - lo) * (sorted_x[hi] - sorted_x[lo])


def summarise(path):
    with open(path, newline="", encoding="latin-1") as f:
        rows = list(csv.DictReader(f))
    cols = {name: [float(r[col]) * k for r in rows] for name, col, k in MEASURES}
    s = cols["stature"]
    n = len(s)
    ms = sum(s) / n
    sds = math.sqrt(sum((v - ms) ** 2 for v in s) / (n - 1))
    out = []
    for name, _, _ in MEASURES:
        x = cols[name]
        m = sum(x) / n
        sd = math.sqrt(sum((v - m) ** 2 for v in x) / (n - 1))
        cov = sum((a - m) * (b - ms) for a, b in zip(x, s)) / (n - 1)
        r = cov / (sd * sds)
        xs = sorted(x)
        out.append((name, m, sd, [percentile(xs, p) for p in PCTS], r))
    return n, out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    for sex, path in (("female", sys.argv[1]), ("male", sys.argv[2])):
        n, rows = summarise(path)
        print(f"// {sex}: n = {n}; mean, SD, P1, P5, P50, P95, P99, r with stature")
        print(f"constexpr SexTable k{sex.capitalize()} = {{{n}, {{{{")
        for name, m, sd, p, r in rows:
            ps = ", ".join(f"{v:.5g}" for v in p)
            print(f"    {{{m:.6g}, {sd:.5g}, {ps}, {r:.4f}}},  // {name}")
        print("}}};")


if __name__ == "__main__":
    main()
