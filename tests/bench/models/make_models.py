#!/usr/bin/env python3
"""Writes the benchmark models of tests/bench/bench_models.sh: OBJ + MTL scenes of realistic
make-up, triangulated as exporters write them.

Every model goes into OUT/NAME/NAME.obj and OUT/NAME/NAME.mtl, and OUT/models.json lists them
with the number of faces each OBJ holds (lights included). y is up; faces are counter-clockwise
seen from their front (outside of a solid, inside of a room); the lights are squares or
rectangles facing down (counter-clockwise seen from below) and are the only faces left as quads
(a light split in two would be two lights); every other face is a triangle. Materials get
`Kd` at most --kd-max (default 0.8) in every channel and lights `Ke` = --radiance.

Models (faces written, lights included):

  spheres     UV spheres (16 x 8) and capped cylinders (16 sides) on a floor, one light: 1,019
  two-cubes   a rotated cube through the floor and a cube resting on one edge exactly on the
              floor plane (y = 0 in double), one light: 27
  room        walls, floor and ceiling as subdivided quads, a table, 4 chairs and shelves with
              chamfered edges, two ceiling lights: 2,126
  town        1,000 boxes of random sizes on a 32 x 32 grid (some filling their cell and so
              touching their neighbours) on a ground, two lights: 12,130
  terrain     a 200 x 200 height field and 1,666 buildings sunk into it, one light: 99,993
  spider, wuson, regr01, cylinder
              spider.obj, WusonOBJ.obj, regr01.obj and empty_mat.obj (a spool-shaped Blender
              cylinder) of the assimp test models (Debian package assimp-testmodels,
              installed in /usr/share/assimp/models; see README.md): scaled into a unit
              box, lowest point on a floor, one material (Kd 0.6 at the default --kd-max),
              under one light; skipped with a message when the folder is missing

Random choices use Python's `random.Random` seeded by --seed and the model's name, so the files
are the same on every run and machine. Coordinates of the generated boxes, grids and lights are
multiples of 1/64 or 1/256 (exact in binary); rotated and curved parts are written with 17
significant digits (they read back to the same doubles).

Usage: make_models.py [OUT] [--models a,b,...] [--seed N] [--kd-max F] [--radiance F]
                      [--assimp DIR] [--fan]
"""

import argparse
import json
import math
import os
import random
import sys

SCRIPT_DIR = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(SCRIPT_DIR, "..", "..", ".."))
DEFAULT_OUT = os.path.join(ROOT, "build", "bench-models")
# Debian's assimp-testmodels installs the collection's test/models folder here.
ASSIMP_DIRS = ["/usr/share/assimp/models", "/usr/share/assimp-testmodels"]

GENERATED = ["spheres", "two-cubes", "room", "town", "terrain"]
# name: (file in the collection, up axis of the file, what it is)
ASSIMP = {
    "spider": ("OBJ/spider.obj", "y", "a spider (MilkShape 3D export)"),
    "wuson": ("OBJ/WusonOBJ.obj", "y", "Wuson, a cartoon figure (MilkShape 3D export)"),
    "regr01": ("OBJ/regr01.obj", "z", "a small house with rafters and doors (Max2Obj export)"),
    "cylinder": ("OBJ/empty_mat.obj", "y", "a spool-shaped cylinder (Blender 2.61 export)"),
}
ALL = GENERATED + list(ASSIMP)


def snap(x, grid=64):
    """x rounded to a multiple of 1/grid (exact in binary)."""
    return round(x * grid) / grid


def fmt(x):
    """Shortest text that reads back to the double x ("3", "-0.015625", 17 digits at most)."""
    x = x + 0.0  # no "-0"
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


# --- geometry -------------------------------------------------------------------------------

def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def centroid(points):
    n = len(points)
    return tuple(sum(p[i] for p in points) / n for i in range(3))


def rot_x(p, a):
    c, s = math.cos(a), math.sin(a)
    return (p[0], p[1] * c - p[2] * s, p[1] * s + p[2] * c)


def rot_y(p, a):
    c, s = math.cos(a), math.sin(a)
    return (p[0] * c + p[2] * s, p[1], -p[0] * s + p[2] * c)


def rot_z(p, a):
    c, s = math.cos(a), math.sin(a)
    return (p[0] * c - p[1] * s, p[0] * s + p[1] * c, p[2])


class Mesh:
    """One object: vertices and faces (0-based indices into its own vertices)."""

    def __init__(self):
        self.verts = []
        self.faces = []

    def vertex(self, p):
        self.verts.append(tuple(float(c) for c in p))
        return len(self.verts) - 1

    def polygon(self, idx, outward=None, triangulate=True):
        """Adds the polygon idx (convex, in order around it). With outward (a direction or a
        point inside the solid given as ("inside", p)), the order is flipped if needed so that
        the polygon is counter-clockwise seen from outside. Triangulated as a fan from its first
        vertex unless triangulate is False."""
        if outward is not None:
            pts = [self.verts[i] for i in idx]
            n = (0.0, 0.0, 0.0)
            for k in range(1, len(pts) - 1):
                c = cross(sub(pts[k], pts[0]), sub(pts[k + 1], pts[0]))
                n = (n[0] + c[0], n[1] + c[1], n[2] + c[2])
            if isinstance(outward, tuple) and len(outward) == 2 and outward[0] == "inside":
                d = sub(centroid(pts), outward[1])
            else:
                d = outward
            if dot(n, d) < 0:
                idx = list(reversed(idx))
        if triangulate and len(idx) > 3:
            for k in range(1, len(idx) - 1):
                self.faces.append([idx[0], idx[k], idx[k + 1]])
        else:
            self.faces.append(list(idx))

    def transformed(self, f):
        m = Mesh()
        m.verts = [tuple(float(c) for c in f(p)) for p in self.verts]
        m.faces = [list(face) for face in self.faces]
        return m

    def min_y(self):
        return min(p[1] for p in self.verts)


def convex_solid(points, face_sets):
    """A convex solid from its corner points and the point sets of its faces (any order):
    each face is sorted around its centroid and oriented outward, then triangulated."""
    m = Mesh()
    for p in points:
        m.vertex(p)
    c = centroid(points)
    for fs in face_sets:
        pts = [points[i] for i in fs]
        fc = centroid(pts)
        nrm = sub(fc, c)
        # a basis of the face's plane
        a = sub(pts[0], fc)
        b = cross(nrm, a)
        order = sorted(fs, key=lambda i: math.atan2(dot(sub(points[i], fc), b),
                                                   dot(sub(points[i], fc), a)))
        m.polygon(order, outward=nrm)
    return m


def box(x0, x1, y0, y1, z0, z1):
    """An axis-aligned box, 12 triangles."""
    pts = [(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    faces = []
    for axis in range(3):
        for side in (0, 1):
            faces.append([i for i in range(8) if (i >> (2 - axis)) & 1 == side])
    return convex_solid(pts, faces)


def chamfered_box(x0, x1, y0, y1, z0, z1, b):
    """An axis-aligned box whose 12 edges are chamfered by b: 6 faces, 12 chamfers and 8 corner
    triangles, 44 triangles."""
    lo, hi = (x0, y0, z0), (x1, y1, z1)
    pts, index = [], {}
    for sx in (0, 1):
        for sy in (0, 1):
            for sz in (0, 1):
                s = (sx, sy, sz)
                for axis in range(3):
                    p = []
                    for k in range(3):
                        if k == axis:
                            p.append(hi[k] if s[k] else lo[k])
                        else:
                            p.append(hi[k] - b if s[k] else lo[k] + b)
                    index[(s, axis)] = len(pts)
                    pts.append(tuple(p))
    corners = [(sx, sy, sz) for sx in (0, 1) for sy in (0, 1) for sz in (0, 1)]
    faces = []
    for axis in range(3):  # main faces
        for side in (0, 1):
            faces.append([index[(s, axis)] for s in corners if s[axis] == side])
    for c in range(3):  # chamfers along axis c
        a, bb = [k for k in range(3) if k != c]
        for sa in (0, 1):
            for sb in (0, 1):
                faces.append([index[(s, k)] for s in corners if s[a] == sa and s[bb] == sb
                              for k in (a, bb)])
    for s in corners:  # corner triangles
        faces.append([index[(s, k)] for k in range(3)])
    return convex_solid(pts, faces)


def uv_sphere(center, r, segments=16, rings=8):
    """A UV sphere: triangle fans at the poles, the other quads split in two."""
    m = Mesh()
    cx, cy, cz = center
    top = m.vertex((cx, cy + r, cz))
    ring_idx = []
    for i in range(1, rings):
        th = math.pi * i / rings
        ring = []
        for j in range(segments):
            ph = 2 * math.pi * j / segments
            ring.append(m.vertex((cx + r * math.sin(th) * math.cos(ph), cy + r * math.cos(th),
                                  cz + r * math.sin(th) * math.sin(ph))))
        ring_idx.append(ring)
    bottom = m.vertex((cx, cy - r, cz))
    inside = ("inside", center)
    for j in range(segments):
        k = (j + 1) % segments
        m.polygon([top, ring_idx[0][j], ring_idx[0][k]], inside)
        for i in range(rings - 2):
            m.polygon([ring_idx[i][j], ring_idx[i + 1][j], ring_idx[i + 1][k], ring_idx[i][k]],
                      inside)
        m.polygon([bottom, ring_idx[-1][k], ring_idx[-1][j]], inside)
    return m


def cylinder(r, h, segments=16):
    """A capped cylinder along y from 0 to h, centred on the y axis: sides split in two, caps
    fan-triangulated from their first vertex (as exporters triangulate n-gons)."""
    m = Mesh()
    bot = [m.vertex((r * math.cos(2 * math.pi * j / segments), 0.0,
                     r * math.sin(2 * math.pi * j / segments))) for j in range(segments)]
    top = [m.vertex((r * math.cos(2 * math.pi * j / segments), h,
                     r * math.sin(2 * math.pi * j / segments))) for j in range(segments)]
    inside = ("inside", (0.0, h / 2, 0.0))
    for j in range(segments):
        k = (j + 1) % segments
        m.polygon([bot[j], bot[k], top[k], top[j]], inside)
    m.polygon(bot, (0.0, -1.0, 0.0))
    m.polygon(top, (0.0, 1.0, 0.0))
    return m


def grid_quad(origin, u, v, nu, nv, normal):
    """A planar rectangle origin + [0,1]u + [0,1]v as nu x nv quads, each split in two, facing
    normal."""
    m = Mesh()
    idx = [[m.vertex(tuple(origin[k] + u[k] * i / nu + v[k] * j / nv for k in range(3)))
            for j in range(nv + 1)] for i in range(nu + 1)]
    for i in range(nu):
        for j in range(nv):
            m.polygon([idx[i][j], idx[i + 1][j], idx[i + 1][j + 1], idx[i][j + 1]], normal)
    return m


def floor(half, cx=0.0, cz=0.0, n=1):
    """A square floor at y = 0 facing up, n x n quads (2n^2 triangles)."""
    return grid_quad((cx - half, 0.0, cz - half), (2 * half, 0.0, 0.0), (0.0, 0.0, 2 * half),
                     n, n, (0.0, 1.0, 0.0))


def light_quad(cx, y, cz, wx, wz):
    """A wx x wz rectangle at height y facing down (counter-clockwise seen from below); one
    quad."""
    m = Mesh()
    a = m.vertex((cx - wx / 2, y, cz - wz / 2))
    b = m.vertex((cx + wx / 2, y, cz - wz / 2))
    c = m.vertex((cx + wx / 2, y, cz + wz / 2))
    d = m.vertex((cx - wx / 2, y, cz + wz / 2))
    m.polygon([a, b, c, d], (0.0, -1.0, 0.0), triangulate=False)
    return m


# --- scene ----------------------------------------------------------------------------------

class Scene:
    def __init__(self, name, description, kd_max, radiance):
        self.name = name
        self.description = description
        self.kd_max = kd_max
        self.radiance = radiance
        self.materials = {}  # name -> (kd, ke)
        self.objects = []  # (name, material, Mesh)

    def material(self, name, rel):
        """A diffuse material of reflectance rel * kd-max (rel in [0, 1] per channel)."""
        self.materials[name] = (tuple(c * self.kd_max for c in rel), (0.0, 0.0, 0.0))
        return name

    def light_material(self, name="light"):
        self.materials[name] = ((0.0, 0.0, 0.0), (self.radiance,) * 3)
        return name

    def add(self, name, material, mesh):
        self.objects.append((name, material, mesh))

    def counts(self):
        faces = sum(len(m.faces) for _, _, m in self.objects)
        lights = sum(len(m.faces) for _, mat, m in self.objects
                     if max(self.materials[mat][1]) > 0)
        triangles = sum(1 for _, _, m in self.objects for f in m.faces if len(f) == 3)
        verts = sum(len(m.verts) for _, _, m in self.objects)
        return faces, lights, triangles, verts

    def write(self, out_dir, header_lines):
        d = os.path.join(out_dir, self.name)
        os.makedirs(d, exist_ok=True)
        obj_path = os.path.join(d, self.name + ".obj")
        mtl_path = os.path.join(d, self.name + ".mtl")
        faces, lights, triangles, verts = self.counts()
        lines = ["# " + l if l else "#" for l in header_lines]
        lines.append("# %d vertices, %d faces (%d triangles), %d light faces." %
                     (verts, faces, triangles, lights))
        lines.append("# y is up; faces are counter-clockwise seen from their front.")
        lines.append("mtllib %s.mtl" % self.name)
        base = 1
        for name, mat, mesh in self.objects:
            lines.append("")
            lines.append("o " + name)
            lines.append("g " + name)
            lines.append("usemtl " + mat)
            for p in mesh.verts:
                lines.append("v %s %s %s" % tuple(fmt(c) for c in p))
            for f in mesh.faces:
                lines.append("f " + " ".join(str(base + i) for i in f))
            base += len(mesh.verts)
        tmp = obj_path + ".tmp"
        with open(tmp, "w", newline="\n") as fh:
            fh.write("\n".join(lines) + "\n")
        os.replace(tmp, obj_path)
        mlines = ["# Kd: diffuse reflectance; Ke: emitted radiance (W sr^-1 m^-2)."]
        for name, (kd, ke) in self.materials.items():
            mlines += ["", "newmtl " + name,
                       "Kd %s %s %s" % tuple(repr(round(c, 6)) for c in kd),
                       "Ke %s %s %s" % tuple(repr(round(c, 6)) for c in ke)]
        tmp = mtl_path + ".tmp"
        with open(tmp, "w", newline="\n") as fh:
            fh.write("\n".join(mlines) + "\n")
        os.replace(tmp, mtl_path)
        return obj_path, faces, lights, triangles, verts


# --- the generated models -------------------------------------------------------------------

def make_spheres(sc, rng):
    floor_m = sc.material("floor", (0.75, 0.75, 0.75))
    obj_m = sc.material("objects", (0.9, 0.7, 0.5))
    sc.add("floor", floor_m, floor(4.0))
    # (centre, radius): two resting on their bottom pole (y = 0 exactly), one floating, one
    # sunk a quarter of its radius into the floor
    for k, (c, r) in enumerate([((-1.5, 0.75, -1.0), 0.75), ((1.25, 0.5, 1.0), 0.5),
                                ((0.25, 1.625, -0.25), 0.625), ((-0.5, 0.3, 1.75), 0.4)]):
        sc.add("sphere%d" % (k + 1), obj_m, uv_sphere(c, r))
    stand = cylinder(0.375, 1.25).transformed(lambda p: (p[0] + 1.875, p[1], p[2] - 1.25))
    sc.add("cylinder_standing", obj_m, stand)
    # lying on its side: turned 90 degrees about z (exactly: (x, y) -> (-y, x)), so its axis
    # runs along x, then 30 degrees about y (which keeps y); the side edge through the ring
    # vertices at angle 180 degrees is the lowest and is shifted to y = 0 exactly
    lying = cylinder(0.3125, 1.5).transformed(
        lambda p: rot_y((0.75 - p[1], p[0], p[2]), math.radians(30)))
    lo = lying.min_y()
    assert sum(1 for p in lying.verts if p[1] == lo) == 2
    sc.add("cylinder_lying", obj_m, lying.transformed(lambda p: (p[0] + 0.25, p[1] - lo,
                                                                 p[2] - 2.5)))
    sc.add("light", sc.light_material(), light_quad(0.5, 4.0, 0.25, 1.5, 1.5))


def make_two_cubes(sc, rng):
    floor_m = sc.material("floor", (0.75, 0.75, 0.75))
    cube_m = sc.material("cubes", (0.6, 0.8, 1.0))
    sc.add("floor", floor_m, floor(3.0))
    unit = box(-0.5, 0.5, -0.5, 0.5, -0.5, 0.5)
    # cube 1: turned about three axes, centre at y = 0.3125: a corner region below the floor
    c1 = unit.transformed(lambda p: rot_y(rot_x(rot_z(p, math.radians(15)), math.radians(20)),
                                          math.radians(30)))
    sc.add("cube_through_floor", cube_m,
           c1.transformed(lambda p: (p[0] - 1.0, p[1] + 0.3125, p[2])))
    # cube 2: 45 degrees about x (a horizontal axis), then 25 about y (which keeps its lowest
    # edge horizontal); shifted so that the two vertices of that edge have y = 0 exactly
    c2 = unit.transformed(lambda p: rot_y(rot_x(p, math.pi / 4), math.radians(25)))
    lo = c2.min_y()
    c2 = c2.transformed(lambda p: (p[0] + 1.0, p[1] - lo, p[2] + 0.25))
    assert sum(1 for p in c2.verts if p[1] == 0.0) == 2
    sc.add("cube_on_edge", cube_m, c2)
    sc.add("light", sc.light_material(), light_quad(0.0, 3.5, 0.5, 1.0, 1.0))


def make_room(sc, rng):
    W, H, D = 6.0, 3.0, 5.0  # x, y, z
    wall_m = sc.material("walls", (1.0, 1.0, 0.95))
    floor_m = sc.material("floor", (0.7, 0.55, 0.4))
    ceil_m = sc.material("ceiling", (1.0, 1.0, 1.0))
    wood_m = sc.material("wood", (0.75, 0.5, 0.3))
    chair_m = sc.material("chairs", (0.4, 0.5, 0.7))
    shelf_m = sc.material("shelves", (0.9, 0.85, 0.7))
    # the room's surfaces face inwards, as 0.5 x 0.5 quads
    sc.add("floor", floor_m, grid_quad((0, 0, 0), (W, 0, 0), (0, 0, D), 12, 10, (0, 1, 0)))
    sc.add("ceiling", ceil_m, grid_quad((0, H, 0), (W, 0, 0), (0, 0, D), 12, 10, (0, -1, 0)))
    sc.add("wall_x0", wall_m, grid_quad((0, 0, 0), (0, H, 0), (0, 0, D), 6, 10, (1, 0, 0)))
    sc.add("wall_x1", wall_m, grid_quad((W, 0, 0), (0, H, 0), (0, 0, D), 6, 10, (-1, 0, 0)))
    sc.add("wall_z0", wall_m, grid_quad((0, 0, 0), (W, 0, 0), (0, H, 0), 12, 6, (0, 0, 1)))
    sc.add("wall_z1", wall_m, grid_quad((0, 0, D), (W, 0, 0), (0, H, 0), 12, 6, (0, 0, -1)))
    # table: a chamfered top on four chamfered legs, centred at (3, 2.5)
    tx, tz = 3.0, 2.5
    sc.add("table_top", wood_m, chamfered_box(tx - 0.8, tx + 0.8, 0.71875, 0.765625,
                                              tz - 0.453125, tz + 0.453125, 1 / 64))
    for k, (sx, sz) in enumerate([(-1, -1), (1, -1), (1, 1), (-1, 1)]):
        lx, lz = tx + sx * 0.71875, tz + sz * 0.375
        sc.add("table_leg%d" % (k + 1), wood_m,
               chamfered_box(lx - 0.03125, lx + 0.03125, 0.0, 0.71875, lz - 0.03125,
                             lz + 0.03125, 1 / 128))

    def chair(cx, cz, turn):
        """Seat, four legs, two back posts and a back rest; the back on the -z side before
        turning by turn (0 or 180 degrees) about the vertical axis through (cx, cz)."""
        parts = [chamfered_box(-0.21875, 0.21875, 0.4375, 0.46875, -0.21875, 0.21875, 1 / 128)]
        for sx in (-1, 1):
            for sz in (-1, 1):
                x, z = sx * 0.1875, sz * 0.1875
                parts.append(box(x - 0.015625, x + 0.015625, 0.0, 0.4375, z - 0.015625,
                                 z + 0.015625))
        for sx in (-1, 1):
            x = sx * 0.1875
            parts.append(box(x - 0.015625, x + 0.015625, 0.46875, 0.921875, -0.203125,
                             -0.171875))
        parts.append(chamfered_box(-0.21875, 0.21875, 0.703125, 0.90625, -0.234375,
                                   -0.203125, 1 / 128))
        c = 1.0 if turn == 0 else -1.0  # 180 degrees: (x, z) -> (-x, -z), exact
        return [p.transformed(lambda q: (cx + c * q[0], q[1], cz + c * q[2])) for p in parts]

    for k, (cx, cz, turn) in enumerate([(2.5, 1.75, 0), (3.5, 1.75, 0), (2.5, 3.25, 180),
                                        (3.5, 3.25, 180)]):
        for j, part in enumerate(chair(cx, cz, turn)):
            sc.add("chair%d_part%d" % (k + 1, j + 1), chair_m, part)
    # shelves against the wall z = 0, from x = 0.5 to 1.75, 0.375 deep, 1.8125 high
    x0, x1, dz, top = 0.5, 1.75, 0.375, 1.8125
    t = 0.03125
    sc.add("shelf_side1", shelf_m, box(x0, x0 + t, 0.0, top, 0.0, dz))
    sc.add("shelf_side2", shelf_m, box(x1 - t, x1, 0.0, top, 0.0, dz))
    sc.add("shelf_back", shelf_m, box(x0 + t, x1 - t, 0.0, top, 0.0, 0.015625))
    for k in range(5):
        y = 0.0625 + k * 0.4375
        sc.add("shelf_board%d" % (k + 1), shelf_m,
               chamfered_box(x0 + t, x1 - t, y, y + t, 0.015625, dz, 1 / 256))
    lm = sc.light_material()
    for k, lx in enumerate((2.0, 4.0)):
        sc.add("light%d" % (k + 1), lm, light_quad(lx, H - 1 / 64, 2.5, 0.75, 0.375))


def make_town(sc, rng, boxes=1000):
    """`boxes` buildings on an n x n grid of unit cells with n = 32 sqrt(boxes / 1000) rounded
    (32 for the default 1,000), the ground and the lights scaled with the grid."""
    ground_m = sc.material("ground", (0.6, 0.6, 0.55))
    house_m = sc.material("buildings", (0.85, 0.8, 0.75))
    n = max(2, int(round(32 * math.sqrt(boxes / 1000.0))))  # cells of 1 x 1, -n/2 to n/2
    while n * n < boxes:
        n += 1
    h0 = n // 2
    f = n / 32.0  # scale of the light positions (1 for the default town)
    sc.add("ground", ground_m, floor(h0 + 1.0, n=8))
    cells = [(i, j) for i in range(n) for j in range(n)]
    rng.shuffle(cells)
    keep = sorted(cells[:boxes])
    for k, (i, j) in enumerate(keep):
        x0c, z0c = float(-h0 + i), float(-h0 + j)
        spans = []
        for c0 in (x0c, z0c):
            if rng.random() < 0.25:  # fills its cell: touches a neighbour filling its own
                spans.append((c0, c0 + 1.0))
            else:
                w = snap(0.4 + 0.5 * rng.random())
                off = snap((1.0 - w) * rng.random())
                spans.append((c0 + off, c0 + off + w))
        h = snap(0.5 + 2.5 * rng.random()) if rng.random() > 0.05 else snap(3 + 3 * rng.random())
        sc.add("building%d" % (k + 1), house_m,
               box(spans[0][0], spans[0][1], 0.0, h, spans[1][0], spans[1][1]))
    lm = sc.light_material()
    sc.add("light1", lm, light_quad(snap(-6.0 * f), 20.0, snap(-4.0 * f), 3.0, 3.0))
    sc.add("light2", lm, light_quad(snap(7.0 * f), 20.0, snap(5.0 * f), 3.0, 3.0))


def make_terrain(sc, rng):
    ground_m = sc.material("terrain", (0.5, 0.65, 0.4))
    house_m = sc.material("buildings", (0.85, 0.8, 0.75))
    n, half = 200, 25.0
    step = 2 * half / n  # 0.25
    waves = []
    for _ in range(5):
        a = 2 * math.pi * rng.random()
        k = 2 * math.pi / (8.0 + 30.0 * rng.random())
        waves.append((math.cos(a) * k, math.sin(a) * k, 2 * math.pi * rng.random(),
                      0.2 + 0.6 * rng.random()))
    hgt = [[0.0] * (n + 1) for _ in range(n + 1)]
    for i in range(n + 1):
        for j in range(n + 1):
            x, z = -half + i * step, -half + j * step
            y = 1.5 + sum(amp * math.sin(kx * x + kz * z + ph) for kx, kz, ph, amp in waves)
            y += 0.05 * (rng.random() - 0.5)
            hgt[i][j] = snap(y, 256)
    t = Mesh()
    idx = [[t.vertex((-half + i * step, hgt[i][j], -half + j * step)) for j in range(n + 1)]
           for i in range(n + 1)]
    for i in range(n):
        for j in range(n):
            t.polygon([idx[i][j], idx[i][j + 1], idx[i + 1][j + 1], idx[i + 1][j]],
                      (0.0, 1.0, 0.0))
    sc.add("terrain", ground_m, t)
    for k in range(1666):
        w, d = snap(0.25 + 0.65 * rng.random()), snap(0.25 + 0.65 * rng.random())
        x0 = snap(-half + 1 + (2 * half - 2 - w) * rng.random())
        z0 = snap(-half + 1 + (2 * half - 2 - d) * rng.random())
        i0, i1 = int(math.floor((x0 + half) / step)), int(math.ceil((x0 + w + half) / step))
        j0, j1 = int(math.floor((z0 + half) / step)), int(math.ceil((z0 + d + half) / step))
        low = min(hgt[i][j] for i in range(i0, i1 + 1) for j in range(j0, j1 + 1))
        high = max(hgt[i][j] for i in range(i0, i1 + 1) for j in range(j0, j1 + 1))
        y0 = low - 0.125  # sunk into the ground below its lowest point
        y1 = snap(high + 0.375 + 1.5 * rng.random())
        sc.add("building%d" % (k + 1), house_m, box(x0, x0 + w, y0, y1, z0, z0 + d))
    sc.add("light", sc.light_material(), light_quad(0.0, 30.0, 0.0, 6.0, 6.0))


# --- the assimp test models -----------------------------------------------------------------

def read_obj(path):
    """The v and f records of an OBJ: positions and faces (0-based position indices). Handles
    v/vt/vn, v//vn, negative (relative) indices, n-gons and line continuations; ignores
    everything else (materials, groups, normals, texture coordinates, lines, points)."""
    verts, faces = [], []
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        text = fh.read().replace("\\\r\n", " ").replace("\\\n", " ")
    for lineno, line in enumerate(text.splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append(tuple(float(c) for c in parts[1:4]))
        elif parts[0] == "f":
            face = []
            for tok in parts[1:]:
                i = int(tok.split("/")[0])
                i = i - 1 if i > 0 else len(verts) + i
                if not 0 <= i < len(verts):
                    raise ValueError("%s:%d: vertex index %s out of range" % (path, lineno, tok))
                face.append(i)
            if len(face) >= 3:
                faces.append(face)
    return verts, faces


def make_assimp(sc, src, up, fan):
    verts, faces = read_obj(src)
    used = sorted({i for f in faces for i in f})
    if up == "z":  # z-up to y-up: a rotation of -90 degrees about x
        verts = [(x, z, -y) for x, y, z in verts]
    lo = [min(verts[i][k] for i in used) for k in range(3)]
    hi = [max(verts[i][k] for i in used) for k in range(3)]
    s = 1.0 / max(hi[k] - lo[k] for k in range(3))
    cx, cz = (lo[0] + hi[0]) / 2, (lo[2] + hi[2]) / 2
    m = Mesh()
    remap = {}
    for i in used:
        x, y, z = verts[i]
        # (y - lo) * s is 0 exactly for the lowest points: they lie on the floor
        remap[i] = m.vertex(((x - cx) * s, (y - lo[1]) * s, (z - cz) * s))
    for f in faces:
        idx = [remap[i] for i in f]
        if fan and len(idx) > 3:
            for k in range(1, len(idx) - 1):
                m.faces.append([idx[0], idx[k], idx[k + 1]])
        else:
            m.faces.append(idx)
    floor_m = sc.material("floor", (0.75, 0.75, 0.75))
    model_m = sc.material("model", (0.75, 0.75, 0.75))  # Kd 0.6 at kd-max 0.8
    sc.add("floor", floor_m, floor(2.0))
    sc.add(sc.name, model_m, m)
    sc.add("light", sc.light_material(), light_quad(0.375, 2.0, 0.25, 0.5, 0.5))
    return len(faces)


# --- main -----------------------------------------------------------------------------------

DESCRIPTIONS = {
    "spheres": "UV spheres and capped cylinders on a floor, one light",
    "two-cubes": "a rotated cube through the floor and a cube resting on an edge, one light",
    "room": "a furnished room (table, 4 chairs, shelves), two ceiling lights",
    "town": "1,000 boxes on a grid on a ground, two lights",
    "terrain": "a 200 x 200 height field with 1,666 buildings, one light",
}
MAKERS = {"spheres": make_spheres, "two-cubes": make_two_cubes, "room": make_room,
          "town": make_town, "terrain": make_terrain}


def main(argv):
    ap = argparse.ArgumentParser(
        description="Writes the benchmark models (OBJ + MTL) and models.json into OUT.")
    ap.add_argument("out", nargs="?", default=DEFAULT_OUT,
                    help="output folder (default: build/bench-models in the repository)")
    ap.add_argument("--models", default=",".join(ALL),
                    help="comma-separated models to write (default: all): " + ",".join(ALL))
    ap.add_argument("--seed", type=int, default=12, help="random seed (default 12)")
    ap.add_argument("--kd-max", type=float, default=0.8,
                    help="largest diffuse reflectance of any material (default 0.8)")
    ap.add_argument("--radiance", type=float, default=10.0,
                    help="emitted radiance Ke of the lights (default 10)")
    ap.add_argument("--assimp", default=None,
                    help="folder of the assimp test models (default: the first of %s that "
                         "exists)" % ", ".join(ASSIMP_DIRS))
    ap.add_argument("--town-boxes", type=int, default=1000,
                    help="buildings of the town (default 1000; fewer make a smaller town on a "
                         "smaller grid, for measuring how the time grows)")
    ap.add_argument("--fan", action="store_true",
                    help="fan-triangulate the n-gons of the assimp models (default: keep them)")
    a = ap.parse_args(argv)

    if not 0.0 < a.kd_max < 1.0:
        ap.error("--kd-max must be in (0, 1)")
    if a.town_boxes < 1:
        ap.error("--town-boxes must be at least 1")
    if not a.radiance > 0:
        ap.error("--radiance must be positive")
    names = [n.strip() for n in a.models.split(",") if n.strip()]
    for n in names:
        if n not in ALL:
            ap.error("unknown model '%s' (known: %s)" % (n, ", ".join(ALL)))
    assimp_dir = a.assimp
    if assimp_dir is None:
        assimp_dir = next((d for d in ASSIMP_DIRS if os.path.isdir(d)), ASSIMP_DIRS[0])

    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    manifest_path = os.path.join(out, "models.json")
    manifest = {"generator": "tests/bench/models/make_models.py", "seed": a.seed,
                "kd_max": a.kd_max, "radiance": a.radiance, "models": []}
    for name in names:
        header = ["%s: written by tests/bench/models/make_models.py (seed %d, kd-max %g)."
                  % (name, a.seed, a.kd_max)]
        if name in MAKERS:
            sc = Scene(name, DESCRIPTIONS[name], a.kd_max, a.radiance)
            if name == "town":
                make_town(sc, random.Random("%d-%s" % (a.seed, name)), a.town_boxes)
            else:
                MAKERS[name](sc, random.Random("%d-%s" % (a.seed, name)))
            header.append(DESCRIPTIONS[name] + ".")
            source = "generated"
        else:
            rel, up, what = ASSIMP[name]
            src = os.path.join(assimp_dir, rel)
            if not os.path.isfile(src):
                print("make_models.py: skipping %s: %s not found (Debian package "
                      "assimp-testmodels, or --assimp DIR)" % (name, src), file=sys.stderr)
                continue
            sc = Scene(name, what, a.kd_max, a.radiance)
            make_assimp(sc, src, up, a.fan)
            header += ["%s from the assimp test models (%s, BSD-3-clause, see" % (what, rel),
                       "tests/bench/models/README.md), scaled into a unit box on a floor, under "
                       "one light."]
            source = "assimp test models: " + rel
            sc.description = what + ", on a floor under one light"
        path, faces, lights, triangles, verts = sc.write(out, header)
        manifest["models"].append({
            "name": name, "obj": os.path.relpath(path, out), "faces": faces,
            "light_faces": lights, "triangles": triangles, "vertices": verts,
            "source": source, "description": sc.description})
        print("%-10s %7d faces (%d light%s), %7d vertices  %s"
              % (name, faces, lights, "" if lights == 1 else "s", verts, path))
    # keep the entries of models written earlier and not rewritten now
    if os.path.isfile(manifest_path):
        try:
            with open(manifest_path) as fh:
                old = json.load(fh)
            done = {m["name"] for m in manifest["models"]}
            if (old.get("seed"), old.get("kd_max"), old.get("radiance")) == \
                    (a.seed, a.kd_max, a.radiance):
                manifest["models"] += [m for m in old.get("models", []) if m["name"] not in done
                                       and os.path.isfile(os.path.join(out, m["obj"]))]
        except (OSError, ValueError, KeyError, TypeError):
            pass
    order = {n: k for k, n in enumerate(ALL)}
    manifest["models"].sort(key=lambda m: order.get(m["name"], len(ALL)))
    tmp = manifest_path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(manifest, fh, indent=2)
        fh.write("\n")
    os.replace(tmp, manifest_path)
    print("manifest: " + manifest_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
