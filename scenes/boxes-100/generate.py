#!/usr/bin/env python3
"""Writes boxes-100.obj and boxes-100.mtl: 100 random axis-aligned boxes on a 20 x 20 floor.

The boxes stand on the floor (y = 0, y is up), with widths and depths uniform in [0.3, 1.2],
heights uniform in [0.3, 2.5], and positions uniform so that each box stays on the floor.
Boxes may overlap each other; that is intended (it makes intersection curves). A square light
of side 4, centred at (0, 10, 0), faces down. Every coordinate is a multiple of 1/64, so the
OBJ holds exact binary fractions. The seed is fixed: the output is the same on every run.

Usage: generate.py [--seed N] [--count N] [--out DIR]
"""

import argparse
import math
import os
import random

GRID = 64  # coordinates are multiples of 1/GRID
FLOOR_HALF = 10.0
LIGHT_HALF = 2.0
LIGHT_Y = 10.0


def uniform_snapped(rng, lo, hi):
    """Uniform in [lo, hi], snapped to a multiple of 1/GRID that stays inside [lo, hi]."""
    k = round(rng.uniform(lo, hi) * GRID)
    return min(max(k, math.ceil(lo * GRID)), math.floor(hi * GRID)) / GRID


def fmt(x):
    """Shortest exact text for a multiple of 1/GRID ("3", "-0.015625")."""
    return str(int(x)) if x == int(x) else repr(x)


def box_faces(x0, x1, y1, z0, z1):
    """The 6 faces of [x0,x1] x [0,y1] x [z0,z1], counter-clockwise seen from outside."""
    c = {(i, j, k): (x, y, z)
         for i, x in enumerate((x0, x1))
         for j, y in enumerate((0.0, y1))
         for k, z in enumerate((z0, z1))}
    quads = [
        [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],  # bottom, -y
        [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],  # top, +y
        [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],  # -z
        [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],  # +z
        [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],  # -x
        [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],  # +x
    ]
    return [[c[v] for v in q] for q in quads]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=100, help="random seed (default 100)")
    parser.add_argument("--count", type=int, default=100, help="number of boxes (default 100)")
    parser.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)),
                        help="output folder (default: this script's folder)")
    args = parser.parse_args()

    rng = random.Random(args.seed)
    name = "boxes-100"
    lines = [
        f"# {args.count} random boxes on a floor; written by generate.py --seed {args.seed}.",
        "# y is up; faces are counter-clockwise seen from their front. Do not edit by hand.",
        f"mtllib {name}.mtl",
        "",
    ]

    def emit(obj, material, polygons):
        lines.extend([f"o {obj}", f"g {obj}", f"usemtl {material}"])
        for polygon in polygons:
            for v in polygon:
                lines.append("v " + " ".join(fmt(c) for c in v))
            lines.append("f " + " ".join(str(i - len(polygon)) for i in range(len(polygon))))
        lines.append("")

    f = FLOOR_HALF
    emit("floor", "floor", [[(-f, 0.0, -f), (-f, 0.0, f), (f, 0.0, f), (f, 0.0, -f)]])
    for b in range(args.count):
        w = uniform_snapped(rng, 0.3, 1.2)
        d = uniform_snapped(rng, 0.3, 1.2)
        h = uniform_snapped(rng, 0.3, 2.5)
        x0 = uniform_snapped(rng, -f, f - w)  # the box stays within the floor
        z0 = uniform_snapped(rng, -f, f - d)
        emit(f"box_{b:03d}", "box", box_faces(x0, x0 + w, h, z0, z0 + d))
    s, y = LIGHT_HALF, LIGHT_Y
    emit("light", "light", [[(-s, y, -s), (s, y, -s), (s, y, s), (-s, y, s)]])

    with open(os.path.join(args.out, f"{name}.obj"), "w") as out:
        out.write("\n".join(lines).rstrip() + "\n")
    with open(os.path.join(args.out, f"{name}.mtl"), "w") as out:
        out.write("# Kd: diffuse reflectance in [0, 1); Ke: emitted radiance (W sr^-1 m^-2).\n"
                  "newmtl floor\nKd 0.6 0.6 0.6\nKe 0 0 0\n\n"
                  "newmtl box\nKd 0.5 0.5 0.5\nKe 0 0 0\n\n"
                  "newmtl light\nKd 0 0 0\nKe 5 5 5\n")


if __name__ == "__main__":
    main()
