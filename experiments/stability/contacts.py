#!/usr/bin/python3
"""Stability study (f): contacts (issue 11). Faces that touch along lines, with and without
scene conditioning.

The failure: in a furnished interior, a floor runs on under the boxes standing on it and a
ceiling on over the lamp fixtures fixed to it. Elements straddling a contact line average
the lit part with the hidden one; the hidden part receives light it cannot see and re-emits
it at the backs of the boxes' walls, where it is lost. The repair (hrad's scene conditioning,
on by default, --no-conform turns it off): cut the faces along their contacts and leave out
the pieces nothing sees.

Scenes: scenes/hall.obj (experiments/scenes/make_hall.py: a closed hall 100 x 100 x 30, 16
boxes on the floor, 4 ceiling lamp fixtures) and the partition standing on a floor of study d
(scenes/studies/leak_t_junction.obj). For each, a Monte Carlo reference of the conditioned
scene (`hrad reference --kind montecarlo`, conditioned by default: its points lie on what can
be seen), then hierarchical solves with and without conditioning at the bf oracle's default
and finer thresholds and minimum areas, all against that reference (a --no-conform solve maps
the reference's points onto the uncut faces): the luminance L1 of B at the reference's points
by the final gather (the default, solvers/final_gather.h) and by the leaves' constants (the
error's "leaves"), the reference's noise figure, the escaped power against what the geometry lets escape (stats.energy_balance), links
and seconds, and what conditioning cut and left out (stats.conform). Numbers: contacts.csv,
contacts.json (with the references' cost and a per-face table of each scene at the defaults);
figure contacts.png / .pdf.

Usage: experiments/stability/contacts.py --hrad PATH --out DIR [--samples N] [--refs DIR]
"""
import argparse
import csv
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import common  # noqa: E402  (experiments/common.py)

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
SCENES = [("hall", os.path.join(SOURCE, "scenes", "hall.obj")),
          ("partition", os.path.join(SOURCE, "scenes", "studies", "leak_t_junction.obj"))]
SETTINGS = [("defaults", []),
            ("eps 0.004", ["--eps", "0.004"]),
            ("eps 0.004, min-area 5e-5", ["--eps", "0.004", "--min-area", "5e-5"])]
CONDITIONING = [("conform", []), ("no-conform", ["--no-conform"])]
# stats.conform's counts kept in each row (0 without conditioning).
CONFORM_KEYS = ["segments", "patches_cut", "patches_after", "pieces_dropped", "faces_dropped",
                "area_dropped", "area_before"]


def solve(hrad, obj, ref, opts, tmp):
    """One `hrad solve` against the reference; returns its JSON and its measured cost."""
    out = os.path.join(tmp, "solve.json")
    err = os.path.join(tmp, "stderr.txt")
    cmd = [hrad, "solve", obj, "--reference", ref, "--json", out] + opts
    cost = common.run_measured(cmd, stderr_path=err)
    if cost["returncode"] != 0:
        with open(err) as f:
            common.fail("failed (status %d): %s\n%s" % (cost["returncode"], " ".join(cmd),
                                                         f.read().strip()))
    return common.read_json(out), cost


def row_of(scene, label, cond, command, j, cost):
    st, e = j["stats"], j["error"]
    b = st["energy_balance"]
    c = st.get("conform") or {}
    row = {"scene": scene, "settings": label, "conditioning": cond,
           "L1_luminance": e["L1"]["luminance"],
           "L1_leaves": (e.get("leaves") or e)["L1"]["luminance"],
           "L1_noise": e["noise"]["L1"]["luminance"],
           "L1_reflected": e["reflected"]["L1"]["luminance"],
           "escaped": b["solution_escape_fraction"],
           "geometric_escape": b["geometric_escape_fraction"],
           "departure": b["departure"],
           "departure_se": b["departure_standard_error"],
           "links": st["links"], "elements": st["elements"], "leaves": st["leaves"],
           "seconds": st["seconds"]["total"],
           "final_gather_seconds": st["seconds"].get("final_gather", 0.0),
           "cpu_seconds": cost["cpu_seconds"],
           "wall_seconds": cost["wall_seconds"],
           "refinement_stopped_by": st.get("refinement_stopped_by"),
           "converged": st.get("converged"),
           "warnings": len(j.get("warnings") or []),
           "patches": len(j["patches"])}
    for k in CONFORM_KEYS:
        row["conform_" + k] = c.get(k, 0)
    row["conform_seconds"] = sum((c.get("seconds") or {}).values())
    row["command"] = command
    return row


def face_table(j, names):
    """Per input face at one run: its name, kept and left-out area, and its error."""
    area = {p["index"]: (p["area"], p.get("area_left_out", 0.0)) for p in j["patches"]}
    leaves = {f["index"]: f for f in (j["error"].get("leaves") or j["error"])["faces"]}
    table = []
    for f in j["error"]["faces"]:
        i = f["index"]
        table.append({"face": i, "name": names[i], "area": area[i][0],
                      "area_left_out": area[i][1], "L1_luminance": f["L1"]["luminance"],
                      "L1_leaves": leaves[i]["L1"]["luminance"],
                      "noise": f["noise"]["L1"]["luminance"]})
    return table


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrad", required=True, help="the hrad executable")
    ap.add_argument("--out", required=True, help="folder for the figure and the numbers")
    ap.add_argument("--samples", type=int, default=32768, help="Monte Carlo paths a point")
    ap.add_argument("--refs", help="folder to keep (and reuse) the references in "
                    "(default: made anew in a temporary folder)")
    args = ap.parse_args()
    if args.samples < 1:
        common.fail("--samples must be positive")
    os.makedirs(args.out, exist_ok=True)
    rows, tables, references = [], {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for scene, obj in SCENES:
            ref = os.path.join(args.refs or tmp, "contacts_%s_mc.json" % scene)
            sidecar = common.make_reference(args.hrad, obj, "montecarlo", ref,
                                            ["--samples", args.samples],
                                            log=lambda m: print(m, file=sys.stderr))
            references[scene] = {
                "command": " ".join(sidecar["command"][1:]).replace(SOURCE + "/", "")
                .replace(ref, os.path.basename(ref)),
                "wall_seconds": sidecar["measured"]["wall_seconds"],
                "cpu_seconds": sidecar["measured"]["cpu_seconds"],
                "settings": sidecar["settings"], "cost": sidecar["cost"]}
            names = common.obj_face_names(obj)
            for label, opts in SETTINGS:
                for cond, copts in CONDITIONING:
                    j, cost = solve(args.hrad, obj, ref, opts + copts, tmp)
                    command = " ".join(["hrad", "solve", os.path.relpath(obj, SOURCE)] + opts
                                       + copts + ["--reference", "REF"])
                    row = row_of(scene, label, cond, command, j, cost)
                    rows.append(row)
                    print("%s, %s, %s: L1 %.4f (leaves %.4f, noise %.4f), escaped %.4f "
                          "(geometry %.4f), %d links, %.1f s" % (scene, label, cond,
                                                row["L1_luminance"], row["L1_leaves"],
                                                row["L1_noise"], row["escaped"],
                                                row["geometric_escape"], row["links"],
                                                row["seconds"]), file=sys.stderr)
                    if label == "defaults":
                        tables.setdefault(scene, {})[cond] = face_table(j, names)
    with open(os.path.join(args.out, "contacts.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    common.write_json_atomic(os.path.join(args.out, "contacts.json"),
                             {"hrad_sha256": common.file_sha256(args.hrad),
                              "git": common.git_revision(), "references": references,
                              "runs": rows, "per_face_at_defaults": tables})
    plot(rows, args.out)


def plot(rows, out):
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.8))
    for scene, marker in (("hall", "o"), ("partition", "s")):
        ls = "-" if scene == "hall" else "--"
        for cond, color in (("conform", "C2"), ("no-conform", "C3")):
            pts = sorted((r for r in rows if r["scene"] == scene and r["conditioning"] == cond),
                         key=lambda r: r["links"])
            lab = "%s, %s" % (scene, cond)
            axes[0].plot([r["links"] for r in pts], [r["L1_luminance"] for r in pts],
                         marker=marker, color=color, label=lab, ls=ls)
            axes[1].plot([r["seconds"] for r in pts], [r["L1_luminance"] for r in pts],
                         marker=marker, color=color, label=lab, ls=ls)
            # The same solves read at their leaves' constants, without the final gather.
            for ax, x in ((axes[0], "links"), (axes[1], "seconds")):
                ax.plot([r[x] for r in pts], [r["L1_leaves"] for r in pts], marker=marker,
                        color=color, ls=ls, lw=0.7, alpha=0.45, mfc="none",
                        label=lab + ", leaves' constants" if ax is axes[0] else None)
            axes[2].plot([r["links"] for r in pts],
                         [100 * (r["escaped"] - r["geometric_escape"]) for r in pts],
                         marker=marker, color=color, label=lab, ls=ls)
        noise = [r["L1_noise"] for r in rows if r["scene"] == scene]
        axes[0].axhline(max(noise), color="grey", lw=0.6, ls=":" if scene == "hall" else "-.")
    axes[0].set_xlabel("links")
    axes[1].set_xlabel("seconds (hrad's wall clock)")
    for ax in axes[:2]:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylabel("luminance L1 of B against Monte Carlo")
        ax.grid(True, which="both", alpha=0.3)
    axes[2].set_xscale("log")
    axes[2].set_xlabel("links")
    axes[2].set_ylabel("escaped - geometric escape (% of emission)")
    axes[2].axhline(1, color="grey", lw=0.6)
    axes[2].axhline(-1, color="grey", lw=0.6)
    axes[2].grid(True, which="both", alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8)
    axes[0].set_title("error against links (faint: the leaves' constants; grey: the\n"
                      "reference's noise, dotted hall, dash-dot partition)", fontsize=9)
    axes[1].set_title("error against time (B at the points by the final gather;\n"
                      "faint: the leaves' constants)", fontsize=9)
    axes[2].set_title("power lost (closed scenes: the geometry lets none escape)", fontsize=10)
    fig.suptitle("Contacts: a hall with 16 boxes and 4 lamp fixtures, and a partition on a floor, "
                 "solved hierarchically with and without conditioning (bf oracle)", fontsize=11)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, "contacts." + ext), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
