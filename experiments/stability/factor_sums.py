#!/usr/bin/python3
"""Stability study (g): the leaves' factor sums (issue 33). A leaf's gathering factor sum (the
factors of the links at it and its ancestors) is at most 1 with exact factors and visibility;
past 1 it is a factor or a visible fraction computed wrong for that leaf, which rho near 1 turns
into created light and a diverging iteration. hrad checks the sums every refinement round and
sends the links above a leaf past 1.05 back to refinement (HierarchicalSolver::check_factor_sums)
and keeps the iteration a contraction (the guard, GatherState::leaf_scale).

For each scene: a Monte Carlo reference (`hrad reference --kind montecarlo`, 4,096 paths a point,
one thread), then `hrad solve` at the defaults, one thread, with and without the check
(--no-factor-check): the largest leaf gathering sum, the leaves left above 1.05 and their area,
the guard's leaves, the luminance L1 of the gathered B and of the leaves' constants against the
reference, the energy departure (stats.energy_balance), links and CPU seconds. Scenes: the
Cornell Box, scenes/hall.obj, scenes/splash_room.obj, the two reproducers of tests/data, and
RenderPark's cube where ../shared/scenes/mgf/cube.mgf is present (left out, and said so, where
it is not). Numbers: factor_sums.json and a Markdown table on standard output.

Usage: experiments/stability/factor_sums.py --hrad PATH --out DIR [--samples N]
"""
import argparse
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import common  # noqa: E402  (experiments/common.py)

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
SHARED_CUBE = os.path.join(SOURCE, "..", "shared", "scenes", "mgf", "cube.mgf")
SCENES = [("cornell", "cornell"),
          ("hall", os.path.join(SOURCE, "scenes", "hall.obj")),
          ("splash_room", os.path.join(SOURCE, "scenes", "splash_room.obj")),
          ("vertex_divergence", os.path.join(SOURCE, "tests", "data", "reproducers",
                                             "vertex_divergence.obj")),
          ("factor_sum", os.path.join(SOURCE, "tests", "data", "reproducers", "factor_sum.obj")),
          ("cube.mgf", SHARED_CUBE)]
VARIANTS = [("check", []), ("no check", ["--no-factor-check"])]


def row(name, variant, j, cost):
    s = j["stats"]
    e = j.get("error", {})
    sums = s["leaf_factor_sums"]
    return {"scene": name, "variant": variant, "status": cost["returncode"],
            "trusted": j["trusted"], "max_sum": sums["gather"]["max"],
            "leaves_above": sums["leaves_above"], "area_above": sums["area_above_fraction"],
            "guarded_leaves": s["factor_sum_check"]["guarded_leaves"],
            "L1": common.lookup(e, "L1.luminance"),
            "leaves_L1": common.lookup(e, "leaves.L1.luminance"),
            "departure": s["energy_balance"]["departure"], "links": s["links"],
            "cpu_seconds": cost["cpu_seconds"], "converged": s["converged"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hrad", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--samples", type=int, default=4096)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for name, scene in SCENES:
        if scene != "cornell" and not os.path.exists(scene):
            print(f"{name}: {scene} is not here; left out", file=sys.stderr)
            continue
        ref = os.path.join(args.out, f"{name}.reference.json")
        common.make_reference(args.hrad, scene, "montecarlo", ref,
                              options=["--samples", args.samples], threads=1,
                              log=lambda m: print(m, file=sys.stderr))
        for variant, opts in VARIANTS:
            with tempfile.TemporaryDirectory() as tmp:
                out = os.path.join(tmp, "solve.json")
                cost = common.run_measured([args.hrad, "solve", scene, "--threads", "1",
                                            "--reference", ref, "--json", out] + opts,
                                           stderr_path=os.path.join(tmp, "stderr.txt"))
                if cost["returncode"] not in (0, 3):
                    with open(os.path.join(tmp, "stderr.txt")) as f:
                        common.fail(f"{name} {variant}: hrad solve failed: {f.read().strip()}")
                rows.append(row(name, variant, common.read_json(out), cost))
    common.write_json_atomic(os.path.join(args.out, "factor_sums.json"),
                             {"git": common.git_revision(), "samples": args.samples, "rows": rows})
    print("| scene | variant | exit | max sum | leaves > 1.05 (area) | guarded | L1 gathered | "
          "L1 leaves | departure | links | CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        pct = lambda x: "-" if x is None else f"{100 * x:.3f}%"  # noqa: E731
        print(f"| {r['scene']} | {r['variant']} | {r['status']} | {r['max_sum']:.4f} | "
              f"{r['leaves_above']} ({r['area_above']:.2g}) | {r['guarded_leaves']} | "
              f"{pct(r['L1'])} | {pct(r['leaves_L1'])} | {100 * r['departure']:+.2f}% | "
              f"{r['links']} | {r['cpu_seconds']:.2f} |")


if __name__ == "__main__":
    main()
