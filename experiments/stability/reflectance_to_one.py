#!/usr/bin/python3
"""Stability study (a): reflectance towards 1.

The failure: in a closed scene of reflectance rho every iterative solver contracts by about
rho per sweep, so the sweeps it needs grow like log(tol) / log(rho) ~ 1 / (1 - rho), and any
error in the form-factor row sums is amplified by rho / (1 - rho) in B. The built-in furnace
(closed unit cube, every face emitting E = 1, one reflectance) has the exact answer
B = E / (1 - rho) everywhere, so both the cost and the accuracy can be read off.

Every solver of hrad solves furnace:RHO for rho = 0.5 ... 0.999 with its defaults (flat: 4 x 4
elements a face, tol 1e-12 on the residual, at most 100000 sweeps; hierarchical: tol 1e-6 on
the relative change, at most 1000 sweeps a solve). The three hierarchical solvers run on the
hierarchy refined once at B = E (--max-refinements 0), so that they solve the same links; where
one stops at its limit it runs again with the limit raised to 100000, so that the sweeps it
would have needed are seen. The default multigridding (gather-gs, bf re-run after each solve)
runs at rho = 0.5, 0.9, 0.99, 0.999 only: as B = E / (1 - rho) grows, bf refines every link to
the minimum area (2 million links at rho = 0.99, most of a minute). Iterations, seconds,
`converged` and the error of the face radiosities against E / (1 - rho) go to
reflectance_to_one.csv / .json and to the figure reflectance_to_one.png / .pdf.

The solves run through the Python module (BUILD/python beside --hrad).

Usage: experiments/stability/reflectance_to_one.py --hrad PATH --out DIR
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import common  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RHOS = [0.5, 0.7, 0.9, 0.95, 0.99, 0.995, 0.999]
FLAT = ["jacobi", "gauss-seidel", "southwell", "direct"]
HIER = ["gather-jacobi", "gather-gs", "shoot"]
RAISED_LIMIT = 100000
MULTIGRID_RHOS = [0.5, 0.9, 0.99, 0.999]


def solve(hrad, rho, method, solver, **options):
    """One solve through the Python module (the same answer as `hrad solve`)."""
    scene = hrad.load("furnace:%g" % rho)
    r = hrad.solve(scene, method=method, solver=solver, progress=lambda message: None, **options)
    exact = 1.0 / (1.0 - rho)  # E = 1 on every face
    error = float(abs(r.patches.B - exact).max() / exact)
    st = r.stats  # hrad.FlatStats or hrad.HierarchicalStats
    hier = method == "hierarchical"
    flags = " ".join("--%s %s" % (k.replace("_", "-"), v) for k, v in options.items())
    return {
        "rho": rho,
        "method": method,
        "solver": solver,
        "limit": "raised" if "max_iterations" in options else "default",
        "multigrid": hier and "max_refinements" not in options,
        "links": st.links if hier else "",
        "iterations": st.iterations,
        "converged": st.converged,
        "stopped_by": st.stopped_by if hier else ("tol" if st.converged else "max_iterations"),
        "residual": st.residual,
        "seconds_solve": st.seconds.get("solve", 0.0),
        "seconds_total": st.seconds["total"],
        "elements": st.elements,
        "max_rel_error": error,
        "warnings": list(st.warnings),
        "command": ("hrad solve furnace:%g --method %s --solver %s %s"
                    % (rho, method, solver, flags)).strip(),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrad", required=True, help="the hrad executable")
    ap.add_argument("--out", required=True, help="folder for the figure and the numbers")
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figure from reflectance_to_one.json in --out")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.plot_only:
        with open(os.path.join(args.out, "reflectance_to_one.json")) as f:
            plot(json.load(f), args.out)
        return

    hrad = common.import_hrad(args.hrad)
    rows = []
    for rho in RHOS:
        for s in FLAT:
            rows.append(solve(hrad, rho, "flat", s))
        for s in HIER:
            r = solve(hrad, rho, "hierarchical", s, max_refinements=0)
            rows.append(r)
            if r["stopped_by"] == "max_iterations":
                rows.append(solve(hrad, rho, "hierarchical", s, max_refinements=0,
                                  max_iterations=RAISED_LIMIT))
        if rho in MULTIGRID_RHOS:
            rows.append(solve(hrad, rho, "hierarchical", "gather-gs"))
        print("rho %g done" % rho, file=sys.stderr)

    keys = ["rho", "method", "solver", "limit", "multigrid", "links", "iterations", "converged", "stopped_by",
            "residual", "seconds_solve", "seconds_total", "elements", "max_rel_error"]
    with open(os.path.join(args.out, "reflectance_to_one.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow([r[k] for k in keys])
    with open(os.path.join(args.out, "reflectance_to_one.json"), "w") as f:
        json.dump(rows, f, indent=1)

    plot(rows, args.out)


def plot(rows, out):
    x_of = lambda rho: 1.0 / (1.0 - rho)  # noqa: E731
    fig, axes = plt.subplots(1, 3, figsize=(16, 6.2))
    styles = {
        "jacobi": ("C0", "o", "-"), "gauss-seidel": ("C1", "s", "-"),
        "southwell": ("C2", "^", "-"), "direct": ("C3", "D", "-"),
        "gather-jacobi": ("C4", "o", "--"), "gather-gs": ("C5", "s", "--"),
        "shoot": ("C6", "^", "--"),
    }
    styles["multigrid"] = ("k", "*", "-")
    curves = [("flat", s, "default", False) for s in FLAT] + \
             [("hierarchical", s, "default", False) for s in HIER] + \
             [("hierarchical", s, "raised", False) for s in HIER] + \
             [("hierarchical", "gather-gs", "default", True)]
    for method, solver, limit, multigrid in curves:
        pts = sorted((r for r in rows if r["method"] == method and r["solver"] == solver
                      and r["limit"] == limit and r["multigrid"] == multigrid),
                     key=lambda r: r["rho"])
        if not pts:
            continue
        color, marker, ls = styles["multigrid" if multigrid else solver]
        raised = limit == "raised"
        label = "%s %s%s" % (method, solver, " (limit %d)" % RAISED_LIMIT if raised else "")
        if method == "hierarchical":
            label += ", default multigridding" if multigrid else ", refined once"
        xs = [x_of(r["rho"]) for r in pts]
        alpha = 0.45 if raised else 1.0
        lw = 1.0 if raised else 1.8
        for ax, key in zip(axes, ["iterations", "seconds_solve", "max_rel_error"]):
            # The direct solver takes no sweeps: drawn at 1 (one factorization).
            floor = {"iterations": 1, "seconds_solve": 1e-6, "max_rel_error": 1e-17}[key]
            ys = [max(r[key], floor) for r in pts]
            ax.plot(xs, ys, ls=":" if raised else ls, color=color, lw=lw, alpha=alpha,
                    marker=marker, ms=4, label=label, mfc="none" if raised else color)
            bad = [(x, y) for x, y, r in zip(xs, ys, pts) if not r["converged"]]
            if bad:
                ax.scatter([b[0] for b in bad], [b[1] for b in bad], marker="x", s=90,
                           color="red", zorder=5, lw=2)
    axes[0].axhline(1000, color="grey", lw=0.8, ls="-.")
    axes[0].text(1.9, 1150, "hierarchical default limit 1000", color="grey", fontsize=8)
    axes[0].axhline(RAISED_LIMIT, color="grey", lw=0.8, ls="-.")
    axes[0].text(1.9, RAISED_LIMIT * 1.15, "limit %d" % RAISED_LIMIT, color="grey", fontsize=8)
    axes[0].set_ylabel("iterations (sweeps) to stop")
    axes[1].set_ylabel("solve seconds")
    axes[2].set_ylabel("max relative error of face B vs E/(1-rho)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("1 / (1 - rho)")
        ax.grid(True, which="both", alpha=0.3)
        sec = ax.secondary_xaxis("top", functions=(lambda x: x, lambda x: x))
        sec.set_xticks([x_of(r) for r in RHOS])
        sec.set_xticklabels(["%g" % r for r in RHOS], fontsize=7)
        sec.set_xlabel("rho", fontsize=8)
    axes[0].scatter([], [], marker="x", color="red", s=60, lw=2,
                    label='"converged": false')
    axes[0].set_ylim(0.7, 4e5)
    axes[0].text(1.9, 1.25, "flat direct: one LU, no sweeps (drawn at 1)", fontsize=7,
                 color=styles["direct"][0])
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle("Furnace (furnace:RHO) as rho -> 1: sweeps grow like 1/(1-rho), and an error "
                 "in the row sums grows like rho/(1-rho) until the iteration diverges; "
                 "red x = stopped without converging", fontsize=11)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "reflectance_to_one." + ext), dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    main()
