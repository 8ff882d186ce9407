#!/usr/bin/python3
"""Error-versus-cost plots of a sweep's run folder (experiments/sweep.py).

    plot.py RUN_DIR [--out DIR] [--error reflected-L1] [--target 0.01] [--title TEXT]

Writes into DIR (default RUN_DIR/plots), log-log, one curve per method and oracle (flat runs
whose far factors used the hierarchy's link rule, --flat-quadrature N, are a curve of their
own: "flat, link rule"), flat and hierarchical on the same axes:

    error_vs_seconds       hrad's own wall-clock total (stats.seconds.total)
    error_vs_cpu_seconds   the run's CPU seconds (user + system, measured by sweep.py); with
                           --threads 1 this is what the run costs on an idle core
    error_vs_links         hierarchical: links; flat: its interactions, the ordered pairs of
                           facing elements (2 x element_pairs), i.e. the non-zero entries of F
    error_vs_form_factors  form factors computed (flat: one per unordered facing pair, the
                           other direction by reciprocity; hierarchical: links evaluated)
    error_vs_memory        peak resident memory of the process (stats.peak_memory_bytes)
    error_vs_cost          the four panels seconds, links, form factors, memory in one figure

each as PNG and PDF, points.csv (one row per run: configuration, costs, errors) and
summary.json: per curve, the Pareto front (runs no cheaper run beats) and, with --target, the
cost at which each curve first reaches the target error, from the measured runs (the cheapest
run at or below it) and by log-log interpolation between the two front points around it;
and the ratio flat / hierarchical of those costs for every pair of a flat and a hierarchical
curve. A flat curve that never reaches the target gives a lower bound: its most expensive
run is still above the target. The reference it names is a path relative to the repository
root (a temporary folder written <tmp>), so the summary can be kept in the repository.

--error names the figure (experiments/common.py, ERRORS): a hierarchical run's error is that of
B at the reference's points by the final gather (solvers/final_gather.h), a flat run's that of
its elements' constants; the leaves-* figures read every run at its leaves' constants, the
hierarchical ones from error.leaves, so both methods are measured alike.

Each curve connects its Pareto front; every run is drawn as a marker, so runs the front
leaves out are still seen. The reference's own noise (a Monte Carlo reference) is drawn as a
dotted line: errors near it are not resolved.

A hierarchical grid that names `clustering` gets one curve per mode and oracle. A run stopped
by sweep.py's --timeout has no answer: it is drawn on the two time axes as a dashed vertical
line at the time it had used, and listed in summary.json ("timeouts").
"""

import argparse
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def links_of(m):
    s = m["stats"]
    if "links" in s:
        return s["links"]
    return 2 * s["element_pairs"] if "element_pairs" in s else None


COSTS = {
    "seconds": (lambda m: m["stats"]["seconds"]["total"], "time (s, wall clock, hrad's total)"),
    "cpu_seconds": (lambda m: m["measured"]["cpu_seconds"], "time (s of CPU, one thread)"),
    "links": (links_of, "links (flat: ordered facing element pairs)"),
    "form_factors": (lambda m: m["stats"]["form_factors"], "form factors computed"),
    "memory": (lambda m: m["stats"]["peak_memory_bytes"] / 2**20, "peak memory (MiB)"),
}
PANELS = ["cpu_seconds", "links", "form_factors", "memory"]

STYLE = {"flat": ("black", "s"), "flat, link rule": ("tab:gray", "s"),
         "hierarchical F": ("tab:blue", "o"),
         "hierarchical BF": ("tab:red", "^"), "hierarchical ERROR": ("tab:green", "D")}
# A curve of one clustering mode ("hierarchical BF, isotropic clustering"): its own colour and
# marker, whatever the oracle.
CLUSTERING_STYLE = {"oriented": ("tab:red", "^"), "isotropic": ("tab:purple", "v"),
                    "none": ("tab:blue", "o")}
CONFIG_KEYS = ["method", "oracle", "clustering", "eps", "min-area", "min-area-abs", "quadrature", "rays",
               "solver", "flat-subdiv", "ff-tol", "flat-quadrature", "seed", "tol", "max-iterations",
               "max-refinements", "no-visibility", "exposure-rays"]


def style_of(label):
    """(colour, marker) of a curve label (common.curve_label)."""
    if label in STYLE:
        return STYLE[label]
    if label.endswith(", " + common.NO_EXPOSURE_LABEL):
        return ("tab:orange", "<")
    for mode, words in common.CLUSTERING_LABELS.items():
        if label.endswith(", " + words):
            return CLUSTERING_STYLE[mode]
    return ("tab:gray", "x")


def pareto_front(points):
    """(cost, error, run) sorted by cost, keeping only runs with a lower error than every
    cheaper run."""
    front = []
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if not front or p[1] < front[-1][1]:
            front.append(p)
    return front


def cost_to_reach(front, target):
    """{"measured": cost of the cheapest run at or below target, "interpolated": log-log
    interpolation between the front points around the target, "run"}, or {"not_reached",
    "most_expensive": (cost, error)} when no run reaches it."""
    for i, (c, e, m) in enumerate(front):
        if e <= target:
            out = {"measured": c, "run": m["id"], "error": e}
            if i > 0:
                c0, e0, _ = front[i - 1]
                t = (math.log(target) - math.log(e0)) / (math.log(e) - math.log(e0))
                out["interpolated"] = math.exp(math.log(c0) + t * (math.log(c) - math.log(c0)))
            else:
                out["interpolated"] = None  # the cheapest run already reached it
            return out
    c, e, m = max(front, key=lambda p: p[0])
    return {"not_reached": True, "most_expensive": c, "error": e, "run": m["id"]}


def curves_of(runs, error_path, cost):
    fn = COSTS[cost][0]
    curves = {}
    for m in runs:
        e = common.error_of(m, error_path)
        c = fn(m)
        if e is None or c is None or e <= 0 or c <= 0:
            continue
        curves.setdefault(common.curve_label(m["config"]), []).append((c, e, m))
    return dict(sorted(curves.items(), key=lambda kv: (not kv[0].startswith("flat"), kv[0])))


# The cost of a timed-out run, as far as it got: the time axes only (it has no error, links
# or memory to show).
TIMEOUT_COSTS = {"seconds": lambda m: m["measured"]["wall_seconds"],
                 "cpu_seconds": lambda m: m["measured"]["cpu_seconds"]}


def draw(ax, runs, error_path, cost, target, noise, error_label, legend=True, timeouts=(),
         untrusted=()):
    for m in timeouts if cost in TIMEOUT_COSTS else ():
        label = common.curve_label(m["config"])
        c = TIMEOUT_COSTS[cost](m)
        ax.axvline(c, color=style_of(label)[0], linestyle="--", linewidth=1.2,
                   label=f"{label}: stopped at {c:.0f} s (timeout), no answer")
    for label, points in curves_of(runs, error_path, cost).items():
        color, marker = style_of(label)
        ax.scatter([p[0] for p in points], [p[1] for p in points], color=color, marker=marker,
                   s=14, alpha=0.35, linewidths=0)
        front = pareto_front(points)
        ax.plot([p[0] for p in front], [p[1] for p in front], color=color, marker=marker,
                markersize=5, linewidth=1.5, label=f"{label} ({len(points)} runs)")
    # Answers hrad did not trust (exit status 3): marked, never on a front.
    marked = [p for points in curves_of(untrusted, error_path, cost).values() for p in points]
    if marked:
        ax.scatter([p[0] for p in marked], [p[1] for p in marked], color="red", marker="x", s=30,
                   linewidths=1.2, label=f"untrusted (exit 3; {len(marked)} runs)")
    if target:
        ax.axhline(target, color="gray", linestyle="--", linewidth=1)
        ax.annotate(f"{100 * target:g}%", xy=(0, target), xycoords=("axes fraction", "data"),
                    xytext=(3, 3), textcoords="offset points", color="gray", fontsize=8)
    if noise:
        ax.axhline(noise, color="gray", linestyle=":", linewidth=1)
        ax.annotate("reference noise", xy=(1, noise), xycoords=("axes fraction", "data"),
                    xytext=(-3, 3), textcoords="offset points", color="gray", fontsize=8,
                    ha="right")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(COSTS[cost][1])
    ax.set_ylabel(error_label)
    ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
    if legend:
        ax.legend(fontsize=8)


def save(fig, out, name):
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=130)
    plt.close(fig)


def write_csv(path, runs):
    error_columns = sorted(common.ERRORS)
    noise_columns = sorted(common.NOISE)
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "label"] + CONFIG_KEYS + ["threads", "elements", "leaves", "links",
                    "form_factors", "rays", "iterations", "seconds", "cpu_seconds",
                    "peak_memory_bytes", "max_rss_bytes", "load_start"] +
                   [f"error_{k}" for k in error_columns] + [f"noise_{k}" for k in noise_columns])
        for m in runs:
            s, meas = m["stats"], m["measured"]
            load = (m.get("load_average") or {}).get("start")
            w.writerow([m["id"], common.curve_label(m["config"])] +
                       [m["config"].get(k, "") for k in CONFIG_KEYS] +
                       [m.get("threads"), s.get("elements"), s.get("leaves"), links_of(m),
                        s.get("form_factors"), s.get("rays"), s.get("iterations"),
                        s["seconds"]["total"], meas["cpu_seconds"], s.get("peak_memory_bytes"),
                        meas["max_rss_bytes"], load[0] if load else ""] +
                       [common.error_of(m, common.ERRORS[k][0]) for k in error_columns] +
                       [common.lookup(m, "error." + common.NOISE[k]) for k in noise_columns])
    os.replace(path + ".tmp", path)


def summarise(runs, error_path, target):
    summary = {"error": error_path, "target": target, "curves": {}}
    for cost in COSTS:
        for label, points in curves_of(runs, error_path, cost).items():
            front = pareto_front(points)
            entry = summary["curves"].setdefault(label, {})
            entry[cost] = {"front": [{"cost": c, "error": e, "run": m["id"]} for c, e, m in front]}
            if target:
                entry[cost]["to_target"] = cost_to_reach(front, target)
    flat_labels = [label for label in summary["curves"] if label.startswith("flat")]
    if target and flat_labels:
        # {hierarchical curve: {flat curve: {cost: ratios}}}
        summary["ratios_flat_over_hierarchical"] = {}
        for label, entry in summary["curves"].items():
            if label in flat_labels:
                continue
            by_flat = {}
            for flat in flat_labels:
                ratios = {}
                for cost in COSTS:
                    f = summary["curves"][flat].get(cost, {}).get("to_target")
                    h = entry.get(cost, {}).get("to_target")
                    if not f or not h or h.get("not_reached"):
                        continue
                    if f.get("not_reached"):
                        ratios[cost] = {"at_least": f["most_expensive"] / h["measured"]}
                    else:
                        ratios[cost] = {"measured": f["measured"] / h["measured"]}
                        if f.get("interpolated") and h.get("interpolated"):
                            ratios[cost]["interpolated"] = f["interpolated"] / h["interpolated"]
                by_flat[flat] = ratios
            summary["ratios_flat_over_hierarchical"][label] = by_flat
    return summary


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="output folder (default RUN_DIR/plots)")
    parser.add_argument("--error", default="reflected-L1", choices=sorted(common.ERRORS),
                        help="the error on the vertical axis (default reflected-L1: B - E)")
    parser.add_argument("--target", type=float, help="an error level to draw and reach, e.g. 0.01")
    parser.add_argument("--title", help="figure title (default: the scene)")
    args = parser.parse_args()

    runs = common.load_runs(args.run_dir)
    timeouts = common.load_runs(args.run_dir, statuses=("timeout",))
    untrusted = common.load_runs(args.run_dir, statuses=("untrusted",))
    if not runs:
        common.fail(f"{args.run_dir}: no finished run with status ok")
    with_error = [m for m in runs if m.get("error")]
    if not with_error:
        common.fail(f"{args.run_dir}: no run has an error (sweep without --reference?)")
    out = args.out or os.path.join(args.run_dir, "plots")
    os.makedirs(out, exist_ok=True)
    error_path, error_label = common.ERRORS[args.error]
    ref = with_error[0]["reference"] or {}
    noises = [common.lookup(m, "error." + common.NOISE[args.error]) for m in with_error] \
        if args.error in common.NOISE else []
    noise = noises[0] if noises and noises[0] else None
    scene = os.path.basename(str(with_error[0]["scene"]))
    title = args.title or f"{scene}: error against the {ref.get('kind', '?')} reference"

    for cost in COSTS:
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        draw(ax, with_error, error_path, cost, args.target, noise, error_label, timeouts=timeouts,
             untrusted=untrusted)
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        save(fig, out, f"error_vs_{cost}")
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.2))
    for i, (ax, cost) in enumerate(zip(axes.flat, PANELS)):
        draw(ax, with_error, error_path, cost, args.target, noise, error_label, legend=(i == 0),
             timeouts=timeouts, untrusted=untrusted)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    save(fig, out, "error_vs_cost")

    write_csv(os.path.join(out, "points.csv"), runs)
    summary = summarise(with_error, error_path, args.target)
    summary["reference"] = common.portable(ref)  # its file relative to the repository, or <tmp>
    summary["noise"] = noise
    summary["runs"] = len(runs)
    summary["timeouts"] = [{"run": m["id"], "label": common.curve_label(m["config"]),
                            "config": m["config"], "wall_seconds": m["measured"]["wall_seconds"],
                            "cpu_seconds": m["measured"]["cpu_seconds"],
                            "max_rss_bytes": m["measured"]["max_rss_bytes"]} for m in timeouts]
    summary["untrusted"] = [{"run": m["id"], "label": common.curve_label(m["config"]),
                             "config": m["config"], "reasons": m.get("untrusted_reasons", [])}
                            for m in untrusted]
    common.write_json_atomic(os.path.join(out, "summary.json"), summary)
    for label, by_flat in summary.get("ratios_flat_over_hierarchical", {}).items():
        for flat, ratios in by_flat.items():
            for cost, r in ratios.items():
                text = ", ".join(f"{k} {v:.3g}" for k, v in r.items())
                print(f"{label}: {flat} / hierarchical cost to {args.target:g} by {cost}: {text}")
    print(f"plots of {len(with_error)} runs in {out}")


if __name__ == "__main__":
    main()
