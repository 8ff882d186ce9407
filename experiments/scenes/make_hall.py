#!/usr/bin/python3
"""A furnished hall: the test scene of scene conditioning (issue 11).

A closed hall 100 x 100 x 30 (floor, ceiling and the four walls each one face, facing in),
16 open-bottomed boxes with a 15 x 15 footprint on a 4 x 4 grid standing on the floor (heights
from a seeded generator, 4 to 20), and four ceiling lamps: closed fixtures 12 x 1 x 12 fixed
to the ceiling, their undersides emitting. The boxes touch the floor and the fixtures the
ceiling only along their outlines (the fixtures' tops lie back to back on it), so without
conditioning the floor's and the ceiling's elements straddle the contact lines. With
--boxes k: k x k boxes in a hall 25 k x 25 k x 30 (a scale series for conditioning's cost).

Usage: experiments/scenes/make_hall.py [--seed S] [--boxes K] [--out scenes/hall.obj]
(writes the OBJ and its MTL beside it)
"""
import argparse
import os
import random

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

MTL = """# hall.mtl: materials of scenes/hall.obj (Kd reflectance, Ke emitted radiance)
newmtl floor
Kd 0.5 0.45 0.4
newmtl wall
Kd 0.6 0.6 0.6
newmtl ceiling
Kd 0.7 0.7 0.7
newmtl box
Kd 0.4 0.5 0.6
newmtl lamp
Kd 0 0 0
Ke 10 10 10
newmtl fixture
Kd 0.3 0.3 0.3
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--boxes", type=int, default=4, help="boxes a side (the hall grows with them)")
    ap.add_argument("--out", default=os.path.join(SOURCE, "scenes", "hall.obj"))
    args = ap.parse_args()
    if args.boxes < 4:
        ap.error("--boxes must be at least 4: the four lamp fixtures stand at x, z = 24 ... 76")
    rng = random.Random(args.seed)
    verts, faces = [], []

    def quad(material, name, *corners):
        base = len(verts)
        verts.extend(corners)
        faces.append((material, name, [base + 1, base + 2, base + 3, base + 4]))

    k = args.boxes
    W, D, H = 25.0 * k, 25.0 * k, 30.0
    # Counter-clockwise seen from inside the hall.
    quad("floor", "floor", (0, 0, 0), (0, 0, D), (W, 0, D), (W, 0, 0))
    quad("ceiling", "ceiling", (0, H, 0), (W, H, 0), (W, H, D), (0, H, D))
    quad("wall", "wall z=0", (0, 0, 0), (W, 0, 0), (W, H, 0), (0, H, 0))
    quad("wall", "wall z=D", (0, 0, D), (0, H, D), (W, H, D), (W, 0, D))
    quad("wall", "wall x=0", (0, 0, 0), (0, H, 0), (0, H, D), (0, 0, D))
    quad("wall", "wall x=W", (W, 0, 0), (W, 0, D), (W, H, D), (W, H, 0))
    for i in range(k):
        for j in range(k):
            x0, z0 = 8.0 + 23.0 * i, 8.0 + 23.0 * j
            x1, z1 = x0 + 15.0, z0 + 15.0
            h = float(rng.randint(4, 20))
            n = "box %d,%d" % (i, j)
            # Facing out of the box.
            quad("box", n + " -z", (x0, 0, z0), (x0, h, z0), (x1, h, z0), (x1, 0, z0))
            quad("box", n + " +z", (x0, 0, z1), (x1, 0, z1), (x1, h, z1), (x0, h, z1))
            quad("box", n + " -x", (x0, 0, z0), (x0, 0, z1), (x0, h, z1), (x0, h, z0))
            quad("box", n + " +x", (x1, 0, z0), (x1, h, z0), (x1, h, z1), (x1, 0, z1))
            quad("box", n + " top", (x0, h, z0), (x0, h, z1), (x1, h, z1), (x1, h, z0))
    for cx in (30.0, 70.0):
        for cz in (30.0, 70.0):
            # A closed fixture 12 x 1 x 12 fixed to the ceiling, its underside the lamp.
            x0, x1, z0, z1, y0, y1 = cx - 6, cx + 6, cz - 6, cz + 6, H - 1, H
            n = "lamp %g,%g" % (cx, cz)
            quad("lamp", n, (x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1))
            quad("fixture", n + " -z", (x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0))
            quad("fixture", n + " +z", (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1))
            quad("fixture", n + " -x", (x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0))
            quad("fixture", n + " +x", (x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1))
            quad("fixture", n + " top", (x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0))

    mtl = os.path.splitext(args.out)[0] + ".mtl"
    with open(mtl, "w") as f:
        f.write(MTL)
    with open(args.out, "w") as f:
        f.write("# %s: made by experiments/scenes/make_hall.py --seed %d%s\n"
                % (os.path.basename(args.out), args.seed, "" if k == 4 else " --boxes %d" % k))
        f.write("# A closed hall %g x %g x %g, %d open boxes on the floor, 4 ceiling lamp "
                "fixtures.\n" % (W, D, H, k * k))
        f.write("mtllib %s\n" % os.path.basename(mtl))
        for v in verts:
            f.write("v %g %g %g\n" % v)
        for material, name, idx in faces:
            f.write("# %s\nusemtl %s\nf %s\n" % (name, material, " ".join(map(str, idx))))
    print("%s: %d faces" % (args.out, len(faces)))


if __name__ == "__main__":
    main()
