#!/usr/bin/python3
"""Per-face luminance L1 of a solve's `radiosity` and `radiosity_gathered` against a reference's
own per-face averages (the weighted mean of its points on each face), area-weighted over the
faces (experiments/results/view_gather.md).

    PYTHONPATH=build/python experiments/view_gather_faces.py SCENE REFERENCE.json SOLVE.json

SOLVE.json from `hrad solve SCENE --view-gather vertices --json SOLVE.json`; the patch-to-face
map comes from the Python module's leaves of a quick solve of SCENE (conditioned as hrad solve).
"""

import json, sys
import hrad
scene_arg, ref_path, solve_path = sys.argv[1], sys.argv[2], sys.argv[3]
scene = hrad.load(scene_arg)
res = hrad.solve(scene, max_refinements=0, balance_rays=0)
face_of = {}
for p, f in zip(res.leaves.patch, res.leaves.face):
    face_of[int(p)] = int(f)
ref = json.load(open(ref_path)); sol = json.load(open(solve_path))
lum = lambda c: 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
sw, swb = {}, {}
for p, w, b in zip(ref["points"]["patch"], ref["points"]["weight"], ref["B"]):
    f = face_of[p]; sw[f] = sw.get(f, 0) + w; swb[f] = swb.get(f, 0) + w * lum(b)
num = {"radiosity": 0, "radiosity_gathered": 0}; den = 0
for f in sw:
    pf = sol["patches"][f]; a = pf["area"]; r = swb[f] / sw[f]
    den += a * abs(r)
    for k in num: num[k] += a * abs(lum(pf[k]) - r)
print({k: round(100 * v / den, 3) for k, v in num.items()}, "faces", len(sw))
