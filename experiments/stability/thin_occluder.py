#!/usr/bin/python3
"""Stability study (c): a thin occluder over a floor.

The failure: a link's visibility is the fraction of its n stratified rays that pass. A thin
occluder that all n rays of a link miss leaves the link fully visible, and an oracle that
refines only where it saw partial visibility never looks again: the shadow is missed. With one
ray per link visibility is 0 or 1 and the shadow comes out several times too dark or not at all,
depending on the seed.

Scene scenes/studies/thin_occluder.obj: a unit floor, a 0.3 x 0.3 light at height 1, and a black
strip 0.04 x 0.8 at height 0.1 between them (light and strip black, so the floor's radiosity has
a closed form: rho E times the exact point factor to the part of the light the strip leaves
visible). The program study_shadow (experiments/studies/shadow.cpp) solves it with
solve_hierarchical for every oracle (f, bf, error), each at its default eps and at 4x and 16x
it (coarser links), with 1, 4, 16, 64 and 256 rays a link and 5 seeds, and measures
  recovered = (P_free - P_hrad) / (P_free - P_exact)
(P the floor's power, P_free without the strip): the fraction of the shadow the solution holds,
and the L1 error of B in the band under the strip. Figure thin_occluder.png / .pdf; numbers
thin_occluder.csv (summary), shadow_runs.csv (every run), shadow_profile.csv (the floor across
the strip), thin_occluder.json. Renders of the floor seen from above (hrad render) for three
runs show the shadow missed, found, and exaggerated.

Usage: experiments/stability/thin_occluder.py --hrad PATH --out DIR [--build DIR]
"""
import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import common  # noqa: E402  (experiments/common.py)

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
SCENE = os.path.join(SOURCE, "scenes", "studies", "thin_occluder.obj")
SEEDS = 5
ORACLES = [("f", "C0"), ("bf", "C1"), ("error", "C2")]
# Renders: (label, oracle, eps scale, rays), seed 1.
RENDERS = [("error, eps x16, 1 ray: shadow missed", "error", 16, 1),
           ("bf, default eps, 16 rays: shadow found", "bf", 1, 16),
           ("f, default eps, 1 ray: shadow exaggerated", "f", 1, 1)]
DEFAULT_EPS = {"f": 0.015, "bf": 0.015, "error": 0.01}  # checked against shadow_runs.csv


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrad", required=True, help="the hrad executable (study_* lie beside it)")
    ap.add_argument("--out", required=True, help="folder for the figure and the numbers")
    ap.add_argument("--build", help="build folder holding study_shadow (default: beside --hrad)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    program = common.study_program(args.hrad, args.build, "shadow")
    subprocess.run([program, SCENE, args.out, str(SEEDS)], check=True)

    runs = list(csv.DictReader(open(os.path.join(args.out, "shadow_runs.csv"))))
    for r in runs:
        for k in ("eps_scale", "eps", "recovered", "floor_L1", "band_L1", "seconds"):
            r[k] = float(r[k])
        for k in ("rays", "seed", "links", "leaves", "visibility_rays"):
            r[k] = int(r[k])
        if r["eps_scale"] == 1 and abs(r["eps"] - DEFAULT_EPS[r["oracle"]]) > 1e-12:
            sys.exit("the default eps of %s changed: update DEFAULT_EPS" % r["oracle"])
    summary = []
    for oracle, _ in ORACLES:
        for scale in sorted({r["eps_scale"] for r in runs}):
            for rays in sorted({r["rays"] for r in runs}):
                sub = [r for r in runs if r["oracle"] == oracle and r["eps_scale"] == scale
                       and r["rays"] == rays]
                rec = [r["recovered"] for r in sub]
                summary.append({
                    "oracle": oracle, "eps_scale": scale, "eps": sub[0]["eps"], "rays": rays,
                    "seeds": len(sub), "recovered_mean": statistics.mean(rec),
                    "recovered_min": min(rec), "recovered_max": max(rec),
                    "band_L1_mean": statistics.mean(r["band_L1"] for r in sub),
                    "floor_L1_mean": statistics.mean(r["floor_L1"] for r in sub),
                    "links_mean": statistics.mean(r["links"] for r in sub),
                    "seconds_mean": statistics.mean(r["seconds"] for r in sub),
                })
    keys = list(summary[0].keys())
    with open(os.path.join(args.out, "thin_occluder.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(summary)

    renders = []
    tmp = tempfile.mkdtemp()
    for label, oracle, scale, rays in RENDERS:
        stem = os.path.join(args.out, "thin_occluder_%s_eps%g_rays%d" % (oracle, scale, rays))
        cmd = [args.hrad, "render", SCENE, "--oracle", oracle,
               "--eps", repr(DEFAULT_EPS[oracle] * scale), "--rays", str(rays), "--seed", "1",
               "--camera-from", "1.05,0.75,0.5", "--camera-at", "0.45,0,0.5",
               "--camera-up", "-1,0,0", "--fov", "70", "--size", "320x320", "--spp", "4",
               "--shading", "flat", "--exposure", "4",
               "--exr", os.path.join(tmp, "render.exr"), "--png", stem + ".png"]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        renders.append({"label": label, "png": os.path.basename(stem + ".png"),
                        "command": " ".join(common.portable(cmd, tmp))})
    shutil.rmtree(tmp)

    with open(os.path.join(args.out, "thin_occluder.json"), "w") as f:
        json.dump({"summary": summary, "renders": renders}, f, indent=1)
    plot(summary, args.out, renders)


def plot(summary, out, renders):
    profile = list(csv.DictReader(open(os.path.join(out, "shadow_profile.csv"))))
    fig = plt.figure(figsize=(17, 10))
    gs = fig.add_gridspec(2, 3, height_ratios=[1.15, 1])
    ax_rec = fig.add_subplot(gs[0, 0])
    ax_l1 = fig.add_subplot(gs[0, 1])
    ax_prof = fig.add_subplot(gs[0, 2])
    for oracle, color in ORACLES:
        for scale, ls, marker in ((1, "-", "o"), (16, "--", "s")):
            pts = [s for s in summary if s["oracle"] == oracle and s["eps_scale"] == scale]
            xs = [s["rays"] * (1.06 if scale > 1 else 1) for s in pts]
            label = "%s, eps %s (%d links)" % (oracle, "default" if scale == 1 else "x%g" % scale,
                                              round(pts[2]["links_mean"]))
            ax_rec.errorbar(xs, [s["recovered_mean"] for s in pts],
                            yerr=[[s["recovered_mean"] - s["recovered_min"] for s in pts],
                                  [s["recovered_max"] - s["recovered_mean"] for s in pts]],
                            color=color, ls=ls, marker=marker, ms=5, capsize=3, label=label)
            ax_l1.plot(xs, [s["band_L1_mean"] for s in pts], color=color, ls=ls, marker=marker,
                       ms=5, label=label)
    ax_rec.axhline(1, color="k", lw=0.8)
    ax_rec.axhline(0, color="grey", lw=0.8)
    ax_rec.set_xscale("log", base=2)
    ax_rec.set_xlabel("visibility rays a link")
    ax_rec.set_ylabel("shadow recovered = (P_free - P) / (P_free - P_exact)")
    ax_rec.set_title("fraction of the shadow's power the solution holds\n"
                     "(mean, min..max over %d seeds; 1 = exact, 0 = missed)" % SEEDS, fontsize=10)
    ax_rec.set_ylim(-0.2, 3.5)
    ax_rec.legend(fontsize=7)
    ax_rec.grid(True, alpha=0.3)
    ax_l1.set_xscale("log", base=2)
    ax_l1.set_xlabel("visibility rays a link")
    ax_l1.set_ylabel("L1 error of B in the band |x - 0.5| < 0.15")
    ax_l1.set_title("sharpness: relative L1 error under the strip (mean over seeds)", fontsize=10)
    ax_l1.grid(True, alpha=0.3)

    def curve(oracle, scale, rays):
        pts = [p for p in profile if p["oracle"] == oracle and float(p["eps_scale"]) == scale
               and int(p["rays"]) == rays]
        return [float(p["x"]) for p in pts], [float(p["B"]) for p in pts]

    x, b = curve("exact", 0, 0)
    ax_prof.plot(x, b, color="k", lw=2.2, label="exact")
    for oracle, scale, rays, color, ls in (("bf", 1, 16, "C1", "-"), ("error", 1, 16, "C2", "-"),
                                           ("error", 16, 1, "C2", ":"), ("f", 1, 1, "C0", "--")):
        x, b = curve(oracle, scale, rays)
        ax_prof.plot(x, b, color=color, ls=ls, lw=1.4,
                     label="%s, eps %s, %d ray%s" % (oracle, "default" if scale == 1 else
                                                      "x%g" % scale, rays, "s" if rays > 1 else ""))
    ax_prof.set_xlabel("x on the floor (z = 0.5), the strip spans 0.48..0.52")
    ax_prof.set_ylabel("B on the floor (leaf values)")
    ax_prof.set_title("the floor across the strip, seed 1", fontsize=10)
    ax_prof.legend(fontsize=7)
    ax_prof.grid(True, alpha=0.3)
    for k, r in enumerate(renders):
        ax = fig.add_subplot(gs[1, k])
        ax.imshow(mpimg.imread(os.path.join(out, r["png"])))
        ax.set_title("hrad render, " + r["label"], fontsize=9)
        ax.axis("off")
    fig.suptitle("Thin occluder: with few rays a link, or coarse links, the strip's shadow is "
                 "missed (0) or exaggerated (> 1); bf at its default eps recovers it from 4 rays, "
                 "error needs 64+", fontsize=11)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "thin_occluder." + ext), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
