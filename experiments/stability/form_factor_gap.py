#!/usr/bin/python3
"""Stability study (b): form factors of patches that close in on each other.

The failure: the point form factor from x to a polygon s is smooth over the receiver only
while s is far compared with the two sizes. As two parallel patches close in, or as the gap
between two perpendicular patches shrinks to a shared edge (where the integrand has a
logarithmic singularity), the cheap point-to-disc estimate of the oracles and fixed-rule point
sampling lose accuracy; only the adaptive kernel stays at its tolerance, at a cost in
evaluations that grows as the gap shrinks.

The program study_ff_gap (experiments/studies/ff_gap.cpp) evaluates, against the closed forms
of Howell's catalog (C-11 parallel rectangles, C-14 perpendicular rectangles with a common
edge, by superposition for a gap; checked first against tests/data/form_factors.json):
estimate_ff (the point-to-disc estimate and its vertex spread), average_point_ff at n x n points
(n = 1, 2, 4, 8, 16), link_form_factor with the hierarchy's default quadrature 4 (the fixed rule
far, the adaptive kernel near) and area_form_factor at tolerances 1e-4 and 1e-6.
Numbers: form_factor_gap.csv (every evaluation) and form_factor_gap.json (summary); figure:
form_factor_gap.png / .pdf.

Usage: experiments/stability/form_factor_gap.py --hrad PATH --out DIR [--build DIR]
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import common  # noqa: E402  (experiments/common.py)

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrad", required=True, help="the hrad executable (study_* lie beside it)")
    ap.add_argument("--out", required=True, help="folder for the figure and the numbers")
    ap.add_argument("--build", help="build folder holding study_ff_gap (default: beside --hrad)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    csv_path = os.path.join(args.out, "form_factor_gap.csv")
    ref = os.path.join(SOURCE, "tests", "data", "form_factors.json")
    program = common.study_program(args.hrad, args.build, "ff_gap")
    subprocess.run([program, ref, csv_path], check=True)

    rows = []
    with open(csv_path) as f:
        for r in csv.DictReader(f):
            for k in ("gap", "F", "exact", "rel_error", "claimed_error"):
                r[k] = float(r[k])
            r["evaluations"] = int(r["evaluations"])
            rows.append(r)

    summary = {}
    for config in ("parallel", "perpendicular"):
        sub = [r for r in rows if r["config"] == config]
        methods = sorted({r["method"] for r in sub})
        summary[config] = {}
        for m in methods:
            pts = sorted((r for r in sub if r["method"] == m), key=lambda r: -r["gap"])
            summary[config][m] = {
                "max_rel_error": max(r["rel_error"] for r in pts),
                "gap_of_max": max(pts, key=lambda r: r["rel_error"])["gap"],
                "rel_error_at_smallest_gap": pts[-1]["rel_error"],
                "smallest_gap": pts[-1]["gap"],
                "evaluations_at_smallest_gap": pts[-1]["evaluations"],
                "max_evaluations": max(r["evaluations"] for r in pts),
                "adaptive_error_within_claim": all(
                    r["claimed_error"] < 0 or abs(r["F"] - r["exact"]) <= 10 * r["claimed_error"]
                    for r in pts),
            }
    with open(os.path.join(args.out, "form_factor_gap.json"), "w") as f:
        json.dump(summary, f, indent=1)
    plot(rows, args.out)


STYLE = {
    "estimate_ff": ("point-to-disc estimate (estimate_ff)", "k", "-", "o"),
    "average_point_ff_n1": ("point sampling n=1", "C0", "-", "."),
    "average_point_ff_n2": ("point sampling n=2", "C1", "-", "."),
    "average_point_ff_n4": ("point sampling n=4", "C2", "-", "."),
    "average_point_ff_n8": ("point sampling n=8", "C3", "-", "."),
    "average_point_ff_n16": ("point sampling n=16", "C4", "-", "."),
    "link_form_factor_q4": ("hierarchy link factor (q=4)", "C9", "--", "x"),
    "area_form_factor_tol1e-04": ("adaptive kernel tol 1e-4", "C5", "-", "s"),
    "area_form_factor_tol1e-06": ("adaptive kernel tol 1e-6", "C6", "-", "D"),
}

# Gap 0 (a shared edge) cannot sit on a log axis: it is drawn at this x, left of the rest.
EDGE_X = 3e-8


def plot(rows, out):
    fig, axes = plt.subplots(2, 2, figsize=(14, 10))
    for col, (config, xlabel) in enumerate([
            ("parallel", "distance c between parallel unit squares"),
            ("perpendicular", "gap g between perpendicular unit squares (0 = shared edge)")]):
        sub = [r for r in rows if r["config"] == config]
        ax, axc = axes[0][col], axes[1][col]
        for m, (label, color, ls, marker) in STYLE.items():
            pts = sorted((r for r in sub if r["method"] == m), key=lambda r: r["gap"])
            xs = [r["gap"] if r["gap"] > 0 else EDGE_X for r in pts]
            ys = [max(r["rel_error"], 1e-16) for r in pts]
            ax.plot(xs, ys, color=color, ls=ls, marker=marker, ms=4, label=label)
            if m.startswith("area_form_factor") or m == "link_form_factor_q4":
                axc.plot(xs, [max(r["evaluations"], 1) for r in pts], color=color, ls=ls,
                         marker=marker, ms=4, label=label)
            if m == "area_form_factor_tol1e-06":
                ax.plot(xs, [max(r["claimed_error"] / r["exact"], 1e-16) for r in pts],
                        color=color, ls=":", lw=1, label="  its claimed error")
        for a in (ax, axc):
            a.set_xscale("log")
            a.set_yscale("log")
            a.grid(True, which="both", alpha=0.3)
            a.set_xlabel(xlabel)
            if config == "perpendicular":
                a.axvline(EDGE_X * 3, color="grey", lw=0.6)
                a.text(EDGE_X, a.get_ylim()[0] if a is axc else 2e-16, "g=0", fontsize=8,
                       ha="center", va="bottom")
        ax.set_ylabel("relative error of F against Howell's closed form")
        ax.axhline(1e-4, color=STYLE["area_form_factor_tol1e-04"][1], lw=0.8, ls="-.")
        ax.axhline(1e-6, color=STYLE["area_form_factor_tol1e-06"][1], lw=0.8, ls="-.")
        # Where the adaptive kernel stops at its first rule while missing its tolerance by
        # more than 10x: the false convergence this study exposes.
        for m in ("area_form_factor_tol1e-04", "area_form_factor_tol1e-06"):
            tol = float(m.split("tol")[1])
            bad = [r for r in sub if r["method"] == m and r["rel_error"] > 10 * tol]
            ax.scatter([r["gap"] if r["gap"] > 0 else EDGE_X for r in bad],
                       [r["rel_error"] for r in bad], s=140, facecolors="none",
                       edgecolors="red", lw=1.5, zorder=6,
                       label="adaptive kernel > 10x its tolerance" if m.endswith("04") else None)
        ax.set_ylim(1e-16, 10)
        axc.set_ylabel("point-to-polygon evaluations")
        ax.set_title(("C-11 parallel squares closing in" if config == "parallel" else
                      "C-14 perpendicular squares, gap closing to a shared edge"))
        if col == 0:
            ax.legend(fontsize=7, loc="lower left")
            axc.legend(fontsize=7, loc="upper right")
    fig.suptitle("Near pairs: the disc estimate and fixed point sampling lose accuracy as the gap "
                 "shrinks (worst where the gap is near the sample spacing); the adaptive kernel\n"
                 "spends evaluations to hold its tolerance, until at small gaps its first error "
                 "estimate sees a flat integrand and it stops after 45 evaluations, far off "
                 "(red circles)", fontsize=10)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "form_factor_gap." + ext), dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    main()
