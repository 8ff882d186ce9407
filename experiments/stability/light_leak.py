#!/usr/bin/python3
"""Stability study (d): a light leak.

The failure: an element holds one radiosity. When a floor (or ceiling, or wall) polygon runs on
under a partition into the next room, every element of it that straddles the partition averages
the lit room with the dark one, and shows that average on both sides: light leaks into a room
no ray from the light can reach. A finer mesh shrinks the straddling elements but does not
remove them unless it happens to split exactly along the partition.

Scenes (scenes/studies/leak_*.obj, a 2 x 1 x 1 box cut into rooms A and B by a partition 0.02
thick, the light in room A, so room B should be exactly black):
  leak_t_junction  floor, ceiling, front and back are single faces running under and past the
                   partition, which stands on them (it touches them along its outline);
  leak_through     the same, with the partition's faces extended 0.1 past the box, so that they
                   pass through those four faces;
  leak_split       the repaired model: those four faces split where the partition stands.
Each is solved flat (2, 4, 8 elements a side) and hierarchical (min-area 3.2e-3, 8e-4 and the
default 2e-4), with hrad's scene conditioning (cuts along the contacts, the default) and
without (--no-conform); the leak is the radiosity of room B's end wall (x = 0) over that of
room A's (x = 2), and the same for the partition's two sides; the scene checks' warnings
(without conditioning) are kept. hrad render views room B from inside for each scene, with
and without conditioning. Figure light_leak.png / .pdf; numbers light_leak.csv,
light_leak.json (with the warning texts).

Usage: experiments/stability/light_leak.py --hrad PATH --out DIR
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import common  # noqa: E402  (experiments/common.py)

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
SCENES = os.path.join(SOURCE, "scenes", "studies")
VARIANTS = [("t_junction", "C3", "faces run under the partition (T-junctions)"),
            ("through", "C1", "partition passes through them"),
            ("split", "C2", "faces split at the partition (repaired)")]
CONFIGS = [("flat", ["--method", "flat", "--flat-subdiv", n], "flat %s x %s" % (n, n))
           for n in ("2", "4", "8")] + \
          [("hierarchical", ["--method", "hierarchical", "--min-area", a], "hierarchical min-area " + a)
           for a in ("3.2e-3", "8e-4", "2e-4")]
# Each configuration with hrad's scene conditioning (the default since issue 11) and without.
CONDITIONING = [("no-conform", ["--no-conform"]), ("conform", [])]
# Values below this are drawn on the axis floor: the log scale cannot show 0.
FLOOR = 1e-8


def leak_of(result, names):
    B = {names[p["index"]]: p["radiosity"][0] for p in result["patches"]}
    return {
        "end_wall_B": B["end wall x=0 (room B)"],
        "end_wall_A": B["end wall x=2 (room A)"],
        "partition_B": B["partition, room B side"],
        "partition_A": B["partition, room A side"],
        "leak_end_wall": B["end wall x=0 (room B)"] / B["end wall x=2 (room A)"],
        "leak_partition": B["partition, room B side"] / B["partition, room A side"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrad", required=True, help="the hrad executable")
    ap.add_argument("--out", required=True, help="folder for the figure and the numbers")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    rows, checks, renders = [], {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for variant, _, _ in VARIANTS:
            obj = os.path.join(SCENES, "leak_%s.obj" % variant)
            names = common.obj_face_names(obj)
            for (method, opts, label), (cond, copts) in [(c, k) for k in CONDITIONING
                                                         for c in CONFIGS]:
                out = os.path.join(tmp, "solve.json")
                cmd = [args.hrad, "solve", obj] + opts + copts + ["--json", out]
                proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      universal_newlines=True)
                if proc.returncode != 0:
                    sys.exit("failed: %s\n%s" % (" ".join(cmd), proc.stderr))
                result = json.load(open(out))
                warnings = [w[len("hrad: warning: "):] for w in proc.stderr.splitlines()
                            if w.startswith("hrad: warning: ")]
                if cond == "no-conform":  # the scene checks, without conditioning's warnings
                    checks[variant] = [common.portable(w, tmp) for w in warnings]
                st = result["stats"]
                row = {"variant": variant, "method": method, "config": label,
                       "conditioning": cond,
                       "escaped": st["energy_balance"]["solution_escape_fraction"],
                       "geometric_escape": st["energy_balance"]["geometric_escape_fraction"],
                       "elements": st["elements"], "links": st.get("links", ""),
                       "seconds": st["seconds"]["total"], "warnings": len(warnings),
                       "command": " ".join(common.portable(cmd[:-2], tmp))}
                row.update(leak_of(result, names))
                rows.append(row)
            for cond, copts in CONDITIONING:
                png = os.path.join(args.out, "light_leak_room_b_%s%s.png" % (
                    variant, "_conform" if cond == "conform" else ""))
                cmd = [args.hrad, "render", obj, "--camera-from", "0.08,0.55,0.5",
                       "--camera-at", "0.89,0.25,0.5", "--camera-up", "0,1,0", "--fov", "80",
                       "--size", "320x240", "--spp", "4", "--exposure", "2"] + copts + [
                       "--exr", os.path.join(tmp, "room_b.exr"), "--png", png]
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
                renders.setdefault(variant, {})[cond] = {
                    "png": os.path.basename(png),
                    "command": " ".join(common.portable(cmd, tmp))}
            print("%s done" % variant, file=sys.stderr)

    keys = ["variant", "method", "config", "conditioning", "escaped", "geometric_escape",
            "elements", "links", "seconds", "warnings", "leak_end_wall", "leak_partition",
            "end_wall_B", "end_wall_A", "partition_B", "partition_A", "command"]
    with open(os.path.join(args.out, "light_leak.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(args.out, "light_leak.json"), "w") as f:
        json.dump({"runs": rows, "scene_check_warnings": checks, "renders": renders}, f,
                  indent=1)
    plot(rows, checks, renders, args.out)


def plot(rows, checks, renders, out):
    fig = plt.figure(figsize=(16, 14))
    gs = fig.add_gridspec(3, 3, height_ratios=[1.2, 1, 1])
    for col, key, title in ((0, "leak_end_wall", "room B's end wall / room A's end wall"),
                            (1, "leak_partition", "partition, room B side / room A side")):
        ax = fig.add_subplot(gs[0, col])
        for variant, color, label in VARIANTS:
            for method, marker, ls in (("flat", "s", "--"), ("hierarchical", "o", "-")):
                for cond, fill in (("no-conform", "full"), ("conform", "none")):
                    pts = sorted((r for r in rows if r["variant"] == variant and
                                  r["method"] == method and r["conditioning"] == cond),
                                 key=lambda r: r["elements"])
                    ax.plot([r["elements"] for r in pts], [max(r[key], FLOOR) for r in pts],
                            color=color, marker=marker, ls=ls if cond == "no-conform" else ":",
                            fillstyle=fill, label="%s, %s%s" % (
                                label, method, ", conditioned" if cond == "conform" else ""))
        ax.axhline(FLOOR, color="grey", lw=0.6)
        ax.text(30, FLOOR * 1.6, "0 (exact answer) and below "
                "%g drawn here" % FLOOR, fontsize=7, color="grey")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(FLOOR / 3, 1)
        ax.set_xlabel("elements")
        ax.set_ylabel("leak: radiosity ratio (exact: 0)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        if col == 0:
            handles, labels = ax.get_legend_handles_labels()
    ax = fig.add_subplot(gs[0, 2])
    ax.legend(handles, labels, fontsize=7, loc="lower left")
    ax.axis("off")
    text = "What hrad warns without conditioning (hrad: warning: ...)\n\n"
    for variant, color, label in VARIANTS:
        w = checks[variant]
        text += "leak_%s.obj: %d warning%s\n" % (variant, len(w), "" if len(w) == 1 else "s")
        if w:
            text += textwrap.fill(w[0], 62, initial_indent="  ", subsequent_indent="  ",
                                  max_lines=3, placeholder=" ...") + "\n"
            if len(w) > 1:
                text += "  (and %d more of the same kind)\n" % (len(w) - 1)
        text += "\n"
    ax.text(0, 1, text, va="top", ha="left", fontsize=8, family="monospace")
    for row, (cond, _) in enumerate(CONDITIONING):
        for k, (variant, color, label) in enumerate(VARIANTS):
            ax = fig.add_subplot(gs[1 + row, k])
            ax.imshow(mpimg.imread(os.path.join(out, renders[variant][cond]["png"])))
            ax.set_title("room B from inside, leak_%s (hierarchical, exposure +2)%s" % (
                variant, ", conditioned" if cond == "conform" else ", --no-conform"),
                fontsize=9, color=color)
            ax.axis("off")
    def span(variant, method, cond="no-conform"):
        v = [r["leak_end_wall"] for r in rows if r["variant"] == variant and r["method"] == method
             and r["conditioning"] == cond]
        return "%.2g-%.2g" % (min(v), max(v))
    fig.suptitle("Light leak: faces that run under a partition carry room A's light into room B "
                 "(exact: black): room B's end wall at %s (flat) and %s (hierarchical) of room A's,"
                 "\nnot reduced by a finer mesh; splitting the faces at the partition removes it, "
                 "and so does hrad's conditioning (open markers, dotted: %s flat, %s hierarchical)."
                 % (span("t_junction", "flat"), span("t_junction", "hierarchical"),
                    span("t_junction", "flat", "conform"),
                    span("t_junction", "hierarchical", "conform")), fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "light_leak." + ext), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
