#!/usr/bin/python3
"""Stability study (e): float against double storage of link form factors.

The failure looked for: the hierarchy stores each link's form factor as float
(hierarchy/link.h); rounding moves a factor by up to 2^-24 relative, the row sums of a closed
scene by ~1e-8, and in a closed scene of reflectance rho the radiosity by about
rho / (1 - rho) times that, so float storage must eventually show as rho -> 1.

hrad has no switch for double link storage, so the program study_precision
(experiments/studies/precision.cpp) builds one hierarchy as `hrad solve` does, recomputes every
link's factor in double with the same kernel, quadrature and rays (it checks that rounding the
double reproduces every stored float), and runs the same Gauss-Seidel gather with push-pull to a
relative change of 1e-14 twice, with the float and with the double factors. For the flat method
it solves the same matrix by LU in double and rounded to float. Scenes: the furnace at
rho = 0.5, 0.9, 0.99, 0.999 (hierarchy refined once at B = E, --max-refinements 0, since with
rho -> 1 the default multigridding of bf refines every link and takes minutes), the furnace at
0.5 and the Cornell Box with the default multigridding. The furnace's exact answer E / (1 - rho)
shows how the float effect compares with each method's own error, and the leaves' row sums
(sum of the factors of a leaf's links and its ancestors', 1 in a closed scene) where that error
comes from. Figure precision.png / .pdf; numbers precision.csv, precision.json.

Usage: experiments/stability/precision.py --hrad PATH --out DIR [--build DIR]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import common  # noqa: E402  (experiments/common.py)

FURNACE_RHOS = [0.5, 0.9, 0.99, 0.999]
FLOAT_EPS = 2.0 ** -24  # relative rounding of a float


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrad", required=True, help="the hrad executable (study_* lie beside it)")
    ap.add_argument("--out", required=True, help="folder for the figure and the numbers")
    ap.add_argument("--build", help="build folder holding study_precision (default: beside --hrad)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    program = common.study_program(args.hrad, args.build, "precision")
    entries = []
    with tempfile.TemporaryDirectory() as tmp:
        for refinements, scenes in (("0", ["furnace:%g" % r for r in FURNACE_RHOS]),
                                    ("12", ["furnace:0.5", "cornell"])):
            out = os.path.join(tmp, "precision.json")
            subprocess.run([program, out, refinements] + scenes, check=True)
            entries += json.load(open(out))
    for e in entries:
        h = e["hierarchical"]
        if h["links_not_reproduced"] != 0:
            sys.exit("%s: %d links not reproduced in double: the study no longer matches "
                     "hierarchy/link_factors.cpp" % (e["scene"], h["links_not_reproduced"]))

    rows = []
    for e in entries:
        for method in ("flat", "hierarchical"):
            m = e[method]
            rows.append({
                "scene": e["scene"], "rho": e["rho"],
                "max_refinements": e["max_refinements"] if method == "hierarchical" else "",
                "method": method, "elements": m["elements"], "links": m.get("links", ""),
                "float_vs_double_max": m["float_vs_double"]["max_rel"],
                "float_vs_double_mean": m["float_vs_double"]["mean_rel"],
                "double_vs_exact_max": m.get("double_vs_exact", {}).get("max_rel", ""),
                "double_vs_exact_mean": m.get("double_vs_exact", {}).get("mean_rel", ""),
                "float_vs_exact_max": m.get("float_vs_exact", {}).get("max_rel", ""),
                "row_sum_float_minus_double_max": m["max_row_sum_float_minus_double"],
                "row_sum_deviation_max": m["max_row_sum_deviation_double"],
                "gather_converged": (m["gather_float"]["converged"] and
                                     m["gather_double"]["converged"]) if "gather_float" in m else "",
                "gather_diverged": (m["gather_float"]["diverged"] or
                                    m["gather_double"]["diverged"]) if "gather_float" in m else "",
                "gather_sweeps": m["gather_float"]["sweeps"] if "gather_float" in m else "",
            })
    with open(os.path.join(args.out, "precision.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    slim = json.loads(json.dumps(entries))
    for e in slim:
        e["hierarchical"].pop("leaf_row_sums_double", None)
    with open(os.path.join(args.out, "precision.json"), "w") as f:
        json.dump({"rows": rows, "entries": slim}, f, indent=1)
    plot(entries, args.out)


def plot(entries, out):
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.5))
    furnace0 = sorted((e for e in entries if e["scene"].startswith("furnace")
                       and e["max_refinements"] == 0), key=lambda e: e["rho"])
    ok = lambda e, m: m == "flat" or not (e[m]["gather_float"]["diverged"] or  # noqa: E731
                                          e[m]["gather_double"]["diverged"])
    x = lambda e: 1 / (1 - e["rho"])  # noqa: E731
    ax = axes[0]
    for method, color in (("flat", "C0"), ("hierarchical", "C3")):
        pts = [e for e in furnace0 if ok(e, method)]
        ax.plot([x(e) for e in pts], [e[method]["float_vs_double"]["max_rel"] for e in pts],
                color=color, marker="o", label="furnace, %s: max over elements" % method)
        ax.plot([x(e) for e in pts], [e[method]["float_vs_double"]["mean_rel"] for e in pts],
                color=color, marker="o", ls="--", mfc="none", label="furnace, %s: mean" % method)
        bad = [e for e in furnace0 if not ok(e, method)]
        for e in bad:
            ax.annotate("rho %g: gather diverges\n(rho x row sum > 1)" % e["rho"],
                        (x(e), 1e-6), fontsize=7, color=color, ha="right")
    cornell = [e for e in entries if e["scene"] == "cornell"][0]
    for method, color in (("flat", "C0"), ("hierarchical", "C3")):
        ax.axhline(cornell[method]["float_vs_double"]["max_rel"], color=color, lw=0.8, ls=":",
                   label="Cornell Box, %s: max" % method)
    xs = [x(e) for e in furnace0]
    ax.plot(xs, [FLOAT_EPS * e["rho"] / (1 - e["rho"]) for e in furnace0], color="grey",
            lw=1, label="2^-24 rho/(1-rho)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("1 / (1 - rho)")
    ax.set_ylabel("|B_float - B_double| / B_double")
    ax.set_title("the float effect: B with float link factors vs double", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)

    ax = axes[1]
    for method, color in (("flat", "C0"), ("hierarchical", "C3")):
        pts = [e for e in furnace0 if ok(e, method)]
        ax.plot([x(e) for e in pts], [e[method]["double_vs_exact"]["mean_rel"] for e in pts],
                color=color, marker="s", label="%s (double) vs E/(1-rho): mean" % method)
        ax.plot([x(e) for e in pts], [e[method]["float_vs_double"]["mean_rel"] for e in pts],
                color=color, marker="o", ls="--", mfc="none",
                label="%s: float vs double, mean" % method)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("1 / (1 - rho)")
    ax.set_ylabel("relative difference of B")
    ax.set_title("furnace: the float effect beside each method's own error", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)

    ax = axes[2]
    for e, color, label in (
            ([e for e in furnace0 if e["rho"] == 0.5][0], "C3", "refined once at B = E"),
            ([e for e in entries if e["scene"] == "furnace:0.5" and e["max_refinements"] == 12][0],
             "C1", "default multigridding")):
        sums = e["hierarchical"]["leaf_row_sums_double"]
        ax.hist(sums, bins=60, color=color, alpha=0.55,
                label="hierarchical leaves, %s (%d links)" % (label, e["hierarchical"]["links"]))
    f05 = [e for e in furnace0 if e["rho"] == 0.5][0]
    ax.axvline(1, color="k", lw=1)
    ax.set_xlabel("leaf row sum (1 in the closed furnace)")
    ax.set_ylabel("leaves")
    ax.set_title("where the hierarchy's furnace error comes from: its row sums\n"
                 "float moves a row sum by <= %.1e; flat's deviate by <= %.1e"
                 % (f05["hierarchical"]["max_row_sum_float_minus_double"],
                    f05["flat"]["max_row_sum_deviation_double"]), fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.suptitle("Float storage of link factors: B moves by %.0e (rho 0.5) to %.0e (rho 0.99), "
                 "growing like rho/(1-rho) as predicted, far below the methods' own errors"
                 % (f05["hierarchical"]["float_vs_double"]["max_rel"],
                    [e for e in furnace0 if e["rho"] == 0.99][0]["hierarchical"]
                    ["float_vs_double"]["max_rel"]), fontsize=11)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "precision." + ext), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
