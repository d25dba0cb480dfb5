#!/usr/bin/env python3
"""Writes the scenes of the event benchmark (bench_events.sh) into a folder.

Each scene is one model standing on a 10 x 10 floor (y up, floor at y = 0) under a 1 x 1
square light at y = 4 facing down (Ke 10 10 10): the model is scaled so that its largest
extent is 2 and centred over the origin. Models:

- eight-cubes: eight cubes of different sizes, turned about y, triangulated (100 triangles);
- sphere: a UV sphere of about 1,000 triangles, resting on the floor;
- the OBJ models given with --model NAME=PATH[:UP] (UP the model's up axis, x, y or z;
  default y): their faces and vertices only (texture coordinates, normals, groups and
  materials are dropped; one material of our own).

Usage: make_event_scenes.py OUTDIR [--model NAME=PATH[:UP]]...
"""
import math
import os
import sys


def read_obj(path, up):
    verts, faces = [], []
    with open(path, "rb") as f:
        for raw in f:
            line = raw.decode("latin-1").strip()
            if line.startswith("v "):
                verts.append([float(c) for c in line.split()[1:4]])
            elif line.startswith("f "):
                ids = []
                for tok in line.split()[1:]:
                    i = int(tok.split("/")[0])
                    ids.append(i - 1 if i > 0 else len(verts) + i)
                if len(ids) >= 3:
                    faces.append(ids)
    axis = "xyz".index(up)
    if axis != 1:  # rotate so that `up` becomes y (a cyclic permutation keeps handedness)
        perm = [2, 0, 1] if axis == 2 else [1, 2, 0]
        verts = [[v[perm[0]], v[perm[1]], v[perm[2]]] for v in verts]
    return verts, faces


def normalise(verts):
    lo = [min(v[k] for v in verts) for k in range(3)]
    hi = [max(v[k] for v in verts) for k in range(3)]
    s = 2.0 / max(hi[k] - lo[k] for k in range(3))
    cx, cz = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[2] + hi[2])
    # Lifted by a little so that the model does not touch the floor along whole faces.
    return [[(v[0] - cx) * s, (v[1] - lo[1]) * s + 0.01, (v[2] - cz) * s] for v in verts]


def cube(cx, cz, size, height, angle):
    c, s = math.cos(angle), math.sin(angle)
    pts = []
    for y in (0.0, height):
        for (x, z) in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            x, z = 0.5 * size * x, 0.5 * size * z
            pts.append([cx + c * x - s * z, y, cz + s * x + c * z])
    quads = [(0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)]
    tris = []
    for a, b, cc, d in quads:
        tris += [(a, b, cc), (a, cc, d)]
    return pts, tris


def eight_cubes():
    verts, faces = [], []
    for i in range(8):
        cx = -1.95 + (i % 4) * 1.3
        cz = -0.65 + (i // 4) * 1.3
        pts, tris = cube(cx, cz, 0.5 + 0.05 * i, 0.4 + 0.1 * i, 0.2 * i)
        base = len(verts)
        verts += pts
        faces += [[base + a for a in t] for t in tris]
    return verts, faces


def sphere(stacks=20, slices=26):
    verts = [[0.0, 0.01, 0.0]]
    for i in range(1, stacks):
        th = math.pi * i / stacks
        for j in range(slices):
            ph = 2 * math.pi * j / slices
            verts.append([math.sin(th) * math.cos(ph), 1.01 - math.cos(th), math.sin(th) * math.sin(ph)])
    verts.append([0.0, 2.01, 0.0])
    top = len(verts) - 1
    faces = []
    ring = lambda i, j: 1 + (i - 1) * slices + (j % slices)
    for j in range(slices):
        faces.append([0, ring(1, j), ring(1, j + 1)])
        faces.append([top, ring(stacks - 1, j + 1), ring(stacks - 1, j)])
    for i in range(1, stacks - 1):
        for j in range(slices):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)
            faces += [[a, d, c], [a, c, b]]
    return verts, faces


def write_scene(outdir, name, verts, faces):
    os.makedirs(outdir, exist_ok=True)
    with open(os.path.join(outdir, name + ".mtl"), "w") as f:
        f.write("newmtl floor\nKd 0.8 0.8 0.8\nKe 0 0 0\n\n")
        f.write("newmtl model\nKd 0.8 0.8 0.8\nKe 0 0 0\n\n")
        f.write("newmtl light\nKd 0 0 0\nKe 10 10 10\n")
    with open(os.path.join(outdir, name + ".obj"), "w") as f:
        f.write("mtllib %s.mtl\n" % name)
        f.write("g floor\nusemtl floor\nv -5 0 -5\nv -5 0 5\nv 5 0 5\nv 5 0 -5\nf 1 2 3 4\n")
        f.write("g light\nusemtl light\nv 0.25 4 -0.25\nv 1.25 4 -0.25\nv 1.25 4 0.75\n"
                "v 0.25 4 0.75\nf 5 6 7 8\n")
        f.write("g model\nusemtl model\n")
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % tuple(v))
        for face in faces:
            f.write("f " + " ".join(str(i + 9) for i in face) + "\n")


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    outdir = argv[1]
    write_scene(outdir, "eight-cubes", *eight_cubes())
    write_scene(outdir, "sphere", *sphere())
    args = argv[2:]
    while args:
        if args[0] != "--model" or len(args) < 2:
            print("make_event_scenes.py: expected --model NAME=PATH[:UP], got %r" % args[0],
                  file=sys.stderr)
            return 2
        name, spec = args[1].split("=", 1)
        path, up = (spec.rsplit(":", 1) + ["y"])[:2] if spec[-2:] in (":x", ":y", ":z") else (spec, "y")
        verts, faces = read_obj(path, up)
        write_scene(outdir, name, normalise(verts), faces)
        args = args[2:]
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
