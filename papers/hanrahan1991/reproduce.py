#!/usr/bin/python3
"""Reproduces the central claims of Hanrahan, Salzman and Aupperle, "A Rapid Hierarchical
Radiosity Algorithm" (SIGGRAPH 1991) on the Cornell Box and the SPLASH-2 room:

  1. links grow linearly with the number of elements (the paper: the form-factor matrix is
     decomposed into at most O(n) blocks), where the flat method has n^2 interactions:
     links_vs_elements.{png,pdf}, log-log, with the exponent b of links = a * elements^b
     fitted per curve;
  2. brightness-weighted (BF) refinement beats form-factor (F) refinement at equal error:
     bf_vs_f.{png,pdf}, error against links and against CPU seconds, and the ratio of F's
     cost to BF's at error levels both curves reach.

    reproduce.py --hrad PATH --work DIR --out FIGURES [--cornell-reference FILE]
                 [--jobs 2] [--splash-timeout S]

Runs go through experiments/sweep.py into WORK/hanrahan1991/{cornell,splash_room}; Cornell
runs that experiments/regenerate already made in WORK/cornell (same configuration and
reference) are copied, not redone. The numbers behind the figures go to claims.json and
points_*.csv in FIGURES.

Elements: every element of the hierarchy (interior ones included), as the paper counts the
blocks of the matrix over all levels; the flat method's elements are its leaves. Links:
the hierarchy's links; for the flat method, its ordered pairs of facing elements.
"""

import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
EXPERIMENTS = os.path.join(ROOT, "experiments")
sys.path.insert(0, EXPERIMENTS)
import common  # noqa: E402
import plot as sweep_plot  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PYTHON = "/usr/bin/python3"
SPLASH = os.path.join(ROOT, "scenes", "splash_room.obj")

# Claim 1: a fixed threshold, the minimum area going down, so that only the number of
# elements changes; the flat meshes of the Cornell sweep. Claim 2: the threshold ladders of
# the Cornell sweep (experiments/grids/cornell.json), at its minimum area.
CORNELL_GRID = [
    {"method": "flat", "solver": "direct", "flat-subdiv": [2, 4, 8, 16]},
    {"method": "hierarchical", "oracle": ["bf", "f"], "eps": 0.01,
     "min-area": [4e-4, 1e-4, 2.5e-5, 1e-5]},
    {"method": "hierarchical", "oracle": ["f", "bf"], "eps": [0.1, 0.03, 0.01, 0.003, 0.001],
     "min-area": 1e-4},
]
# The SPLASH room: the same two claims, the BF threshold fixed at 0.03 for claim 1; min area
# 1e-3 of the scene's area for the ladders of claim 2 (the room has 216 patches, many small).
# Two runs with the SPLASH-2 program's own settings (peers.md: BF eps 0.1 and area eps 5000,
# BF eps 0.015 and area eps 2000, areas absolute) put hrad's counts beside the program's.
# Every run is stopped after --splash-timeout seconds; what did not finish is reported.
SPLASH_GRID = [
    {"method": "flat", "solver": "direct", "flat-subdiv": [1, 2, 3, 4]},
    {"method": "hierarchical", "oracle": "bf", "eps": 0.03,
     "min-area": [4e-3, 1e-3, 2.5e-4, 6.25e-5, 1.6e-5]},
    {"method": "hierarchical", "oracle": ["bf", "f"], "eps": [0.1, 0.03, 0.01, 0.003],
     "min-area": 1e-3},
    {"method": "hierarchical", "oracle": "bf", "eps": 0.1, "min-area-abs": 5000},
    {"method": "hierarchical", "oracle": "bf", "eps": 0.015, "min-area-abs": 2000},
]
SPLASH_REFERENCE = ["--points", "2048", "--min-points", "4", "--samples", "8192", "--seed", "1"]


def run_sweep(hrad, scene, reference, grid, out, jobs, timeout=None, reuse=None):
    command = [PYTHON, os.path.join(EXPERIMENTS, "sweep.py"), "--hrad", hrad, "--scene", scene,
               "--reference", reference, "--out", out, "--jobs", str(jobs)]
    for g in grid:
        command += ["--grid", json.dumps(g)]
    if timeout:
        command += ["--timeout", str(timeout)]
    if reuse and os.path.isdir(reuse):
        command += ["--reuse", reuse]
    print(" ".join(command), flush=True)
    return subprocess.run(command).returncode


def all_manifests(run_dir):
    runs_dir = os.path.join(run_dir, "runs")
    found = []
    if os.path.isdir(runs_dir):
        for name in sorted(os.listdir(runs_dir)):
            path = os.path.join(runs_dir, name, "manifest.json")
            if os.path.exists(path):
                found.append(common.read_json(path))
    return found


def fit_exponent(x, y):
    """links = a * elements^b by least squares in log-log: (a, b)."""
    b, log_a = np.polyfit(np.log(x), np.log(y), 1)
    return math.exp(log_a), b


def links_panel(ax, runs, scene_label, fixed_eps):
    """Claim 1 on one scene; returns the fitted exponents."""
    fits = {}
    groups = {}
    for m in runs:
        c = m["config"]
        if c["method"] == "flat":
            key = "flat"
        elif c.get("eps") == fixed_eps.get(c["oracle"]):
            key = f"hierarchical {c['oracle'].upper()}, eps {c['eps']:g}, min area varied"
        else:
            continue
        groups.setdefault(key, []).append((m["stats"]["elements"], sweep_plot.links_of(m)))
    for key, pts in sorted(groups.items()):
        pts = sorted(set(pts))
        color, marker = sweep_plot.STYLE.get(key.split(",")[0], ("tab:gray", "x"))
        x, y = np.array([p[0] for p in pts], float), np.array([p[1] for p in pts], float)
        label = key
        if len(pts) >= 2:
            a, b = fit_exponent(x, y)
            fits[key] = {"exponent": b, "coefficient": a, "points": [[int(p[0]), int(p[1])] for p in pts]}
            xs = np.geomspace(x.min(), x.max(), 50)
            ax.plot(xs, a * xs ** b, color=color, linewidth=0.8, linestyle="--")
            label += f": links ~ elements^{b:.2f}"
        else:
            fits[key] = {"exponent": None, "points": [[int(p[0]), int(p[1])] for p in pts]}
        ax.plot(x, y, color=color, marker=marker, linestyle="none", label=label)
    if groups:
        lo = min(p[0] for pts in groups.values() for p in pts)
        hi = max(p[0] for pts in groups.values() for p in pts)
        xs = np.geomspace(lo, hi, 10)
        ax.plot(xs, xs ** 2, color="gray", linewidth=0.6, linestyle=":", label="elements^2")
        ax.plot(xs, 100 * xs, color="gray", linewidth=0.6, linestyle="-.", label="100 x elements")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("elements (hierarchical: all levels; flat: its mesh)")
    ax.set_ylabel("links (flat: ordered facing element pairs)")
    ax.set_title(scene_label, fontsize=10)
    ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
    if groups:
        ax.legend(fontsize=7)
    return fits


def cost_at(front, level):
    """Log-log interpolation of the cost at which a Pareto front reaches `level`; None
    outside its range."""
    for (c0, e0, _), (c1, e1, _) in zip(front, front[1:]):
        if e1 <= level <= e0:
            t = (math.log(level) - math.log(e0)) / (math.log(e1) - math.log(e0)) if e0 != e1 else 0
            return math.exp(math.log(c0) + t * (math.log(c1) - math.log(c0)))
    return None


def bf_vs_f(axes, runs, scene_label, error_key, min_area):
    """Claim 2 on one scene: error against links and CPU seconds for F and BF at the sweep's
    minimum area; the ratio F / BF of the cost at shared error levels."""
    path, label = common.ERRORS[error_key]
    chosen = [m for m in runs if m["config"]["method"] == "hierarchical"
              and m["config"]["oracle"] in ("f", "bf") and m["config"].get("min-area") == min_area]
    result = {}
    for ax, cost in zip(axes, ["links", "cpu_seconds"]):
        curves = sweep_plot.curves_of(chosen, path, cost)
        fronts = {k: sweep_plot.pareto_front(v) for k, v in curves.items()}
        for k, pts in curves.items():
            color, marker = sweep_plot.STYLE.get(k, ("tab:gray", "x"))
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], color=color, marker=marker,
                       s=14, alpha=0.35, linewidths=0)
            f = fronts[k]
            ax.plot([p[0] for p in f], [p[1] for p in f], color=color, marker=marker,
                    label=f"{k} ({len(pts)} runs)")
        ratios = []
        if "hierarchical F" in fronts and "hierarchical BF" in fronts:
            F, BF = fronts["hierarchical F"], fronts["hierarchical BF"]
            lo = max(min(p[1] for p in F), min(p[1] for p in BF))
            hi = min(max(p[1] for p in F), max(p[1] for p in BF))
            if lo < hi:
                for level in np.geomspace(lo, hi, 5):
                    cf, cb = cost_at(F, level), cost_at(BF, level)
                    if cf and cb:
                        ratios.append({"error": level, "F": cf, "BF": cb, "F_over_BF": cf / cb})
        result[cost] = {"ratios": ratios,
                        "fronts": {k: [[p[0], p[1]] for p in v] for k, v in fronts.items()}}
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("links" if cost == "links" else sweep_plot.COSTS[cost][1])
        ax.set_ylabel(label)
        ax.set_title(scene_label, fontsize=10)
        ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
        if ratios:
            text = "F / BF at equal error: " + ", ".join(f"{r['F_over_BF']:.1f}x" for r in ratios)
            ax.text(0.02, 0.03, text, transform=ax.transAxes, fontsize=7)
        if curves:
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "no F or BF run finished", transform=ax.transAxes, ha="center",
                    color="tab:red")
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hrad", required=True)
    parser.add_argument("--work", required=True, help="folder of references and runs")
    parser.add_argument("--out", default=os.path.join(HERE, "figures"), help="figure folder")
    parser.add_argument("--cornell-reference", help="the Cornell Box reference (made if missing)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--splash-timeout", type=float, default=180,
                        help="seconds after which a SPLASH room run is stopped (default 180)")
    parser.add_argument("--error", default="reflected-L1", choices=sorted(common.ERRORS))
    args = parser.parse_args()
    hrad = os.path.abspath(args.hrad)
    work = os.path.abspath(args.work)
    os.makedirs(args.out, exist_ok=True)

    cornell_ref = args.cornell_reference or os.path.join(work, "references", "cornell_mc.json")
    if not os.path.exists(cornell_ref):
        common.make_reference(hrad, "cornell", "montecarlo", cornell_ref,
                              ["--points", "1024", "--samples", "32768", "--seed", "1"])
    splash_ref = os.path.join(work, "references", "splash_room_mc.json")
    common.make_reference(hrad, SPLASH, "montecarlo", splash_ref, SPLASH_REFERENCE)

    cornell_runs = os.path.join(work, "hanrahan1991", "cornell")
    splash_runs = os.path.join(work, "hanrahan1991", "splash_room")
    status = run_sweep(hrad, "cornell", cornell_ref, CORNELL_GRID, cornell_runs, args.jobs,
                       reuse=os.path.join(work, "cornell"))
    status |= run_sweep(hrad, SPLASH, splash_ref, SPLASH_GRID, splash_runs, args.jobs,
                        timeout=args.splash_timeout)

    claims = {"error": common.ERRORS[args.error][0], "scenes": {}}
    fig1, ax1 = plt.subplots(1, 2, figsize=(12, 4.8))
    fig2, ax2 = plt.subplots(2, 2, figsize=(11, 8.2))
    for row, (name, run_dir, label, min_area, fixed_eps) in enumerate([
            ("cornell", cornell_runs, "Cornell Box", 1e-4, {"bf": 0.01, "f": 0.01}),
            ("splash_room", splash_runs, "SPLASH-2 room", 1e-3, {"bf": 0.03})]):
        every = all_manifests(run_dir)
        ok = [m for m in every if m["status"] == "ok"]
        not_finished = [{"config": m["config"], "status": m["status"],
                         "cpu_seconds": m["measured"]["cpu_seconds"],
                         "wall_seconds": m["measured"]["wall_seconds"]}
                        for m in every if m["status"] != "ok"]
        fits = links_panel(ax1[row], ok, label, fixed_eps)
        if not_finished:
            ax1[row].text(0.02, 0.97, "\n".join(
                f"not finished ({n['status']} after {n['wall_seconds']:.0f} s): "
                f"{n['config']['method']} {n['config'].get('oracle', '')} eps {n['config'].get('eps', '')}"
                for n in not_finished), transform=ax1[row].transAxes, fontsize=7, va="top", color="tab:red")
        comparison = bf_vs_f(ax2[row], ok, label, args.error, min_area)
        if not_finished:
            ax2[row][0].text(0.02, 0.97, f"{len(not_finished)} run(s) did not finish within the timeout",
                             transform=ax2[row][0].transAxes, fontsize=7, va="top", color="tab:red")
        sweep_plot.write_csv(os.path.join(args.out, f"points_{name}.csv"), ok)
        claims["scenes"][name] = {"links_vs_elements": fits, "bf_vs_f": comparison,
                                  "not_finished": not_finished, "runs": len(ok)}
    fig1.suptitle("Links against elements (Hanrahan et al. 1991: at most O(n) links; flat: n^2)", fontsize=11)
    fig1.tight_layout()
    sweep_plot.save(fig1, args.out, "links_vs_elements")
    fig2.suptitle(f"BF against F refinement: {common.ERRORS[args.error][1]} against the Monte Carlo reference",
                  fontsize=11)
    fig2.tight_layout()
    sweep_plot.save(fig2, args.out, "bf_vs_f")
    common.write_json_atomic(os.path.join(args.out, "claims.json"), claims)
    for name, c in claims["scenes"].items():
        for key, fit in c["links_vs_elements"].items():
            if fit["exponent"] is not None:
                print(f"{name}: {key}: exponent {fit['exponent']:.2f}")
        for r in c["bf_vs_f"].get("links", {}).get("ratios", []):
            print(f"{name}: at error {r['error']:.4f}: F needs {r['F_over_BF']:.2f}x the links of BF")
        for r in c["bf_vs_f"].get("cpu_seconds", {}).get("ratios", []):
            print(f"{name}: at error {r['error']:.4f}: F needs {r['F_over_BF']:.2f}x the CPU time of BF")
    sys.exit(1 if status & ~1 else 0)


if __name__ == "__main__":
    main()
