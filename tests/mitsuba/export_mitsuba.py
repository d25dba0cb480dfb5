#!/usr/bin/env python3
"""Build a Mitsuba 3 scene (a dict for ``mi.load_dict``) from a dmesh scene.

A dmesh scene is a Wavefront OBJ with an MTL file (``Kd`` diffuse reflectance,
``Ke`` emitted radiance; a face whose material has any ``Ke > 0`` is a light),
faces are polygons counter-clockwise seen from their front, lights emit from
the front only and receivers are lit on the front only. Its camera is a JSON
file ``{"eye", "target", "up", "fov" (vertical, degrees), "size": [w, h]}``.

The Mitsuba scene has one triangle mesh per material (polygons split into fans
from their first corner, which keeps the winding, so Mitsuba's geometric
normal, cross(p1 - p0, p2 - p0), is the polygon's front; no vertex normals, so
shading normals are the face normals), a ``diffuse`` BSDF with reflectance
``Kd`` and, for lights, an ``area`` emitter with radiance ``Ke``. Mitsuba's
``diffuse`` BSDF is black seen from the back and its ``area`` emitter emits
from the front only: the same one-sidedness as dmesh (checked by
``check_one_sidedness``). Every polygon blocks light from both sides in both
programs.

One deliberate change of geometry: each light is moved along its front normal
by ``LIGHT_OFFSET`` (1e-5) of the scene's diagonal. dmesh's scenes put lights
into ceilings (the Cornell box's light is coplanar with its ceiling, as
published); dmesh resolves the coplanar overlap exactly (the covered part of
the ceiling is hidden), while a ray tracer returns the ceiling or the light at
random there: without the offset (Cornell box, 512x512, 16 spp) only 105 of
the light's 1454 inner pixels were free of ceiling samples and the image's
mean direct light came out 15% too dark. Offsets from 1e-7 to 1e-4 all give the
same light pixels; at 1e-4 the lowered light made Mitsuba's back wall 0.15%
darker 64 mm below the ceiling (cos at the light ~ 1/height); at 1e-5 that is
~0.015%, and less everywhere else.

The sensor is a ``perspective`` camera with ``fov_axis`` "y" and a look-at
transform (Mitsuba's look-at and dmesh's camera both put +x of the image to the
right of the view direction with ``up`` up), an ``hdrfilm`` of the camera's
size with a ``box`` reconstruction filter (each sample counts in the one pixel
it falls in, as dmesh's box-filtered stratified supersampling), the
``ldsampler`` (low-discrepancy, randomised by the seed; spp a power of 4) and the
integrator is ``path`` with the given ``max_depth`` (2: emitted plus direct
light; -1: unlimited) and ``hide_emitters`` false.

Run as a script it renders the scene to an EXR:
    python export_mitsuba.py SCENE.obj [--camera CAMERA.json] [--max-depth N]
                             [--spp N] [--size WxH] -o OUT.exr
"""

import argparse
import json
import math
import os
import sys

#: How far lights are moved along their front normal, relative to the scene's diagonal.
LIGHT_OFFSET = 1e-5

#: dmesh's default material for a missing MTL or an unknown material name.
DEFAULT_KD = (0.5, 0.5, 0.5)


class SceneError(Exception):
    """A malformed scene or camera file: the message names the file and line."""


def _floats(tokens, where, n=3):
    try:
        vals = [float(t) for t in tokens[:n]]
    except ValueError:
        raise SceneError(f"{where}: expected {n} numbers")
    if len(vals) != n:
        raise SceneError(f"{where}: expected {n} numbers")
    return tuple(vals)


def load_mtl(path):
    """Materials of an MTL file: {name: {"Kd": (r, g, b), "Ke": (r, g, b)}}."""
    materials = {}
    current = None
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            tokens = line.split("#", 1)[0].split()
            if not tokens:
                continue
            where = f"{path}:{lineno}"
            if tokens[0] == "newmtl":
                current = " ".join(tokens[1:])
                materials[current] = {"Kd": DEFAULT_KD, "Ke": (0.0, 0.0, 0.0)}
            elif tokens[0] in ("Kd", "Ke"):
                if current is None:
                    raise SceneError(f"{where}: {tokens[0]} before newmtl")
                materials[current][tokens[0]] = _floats(tokens[1:], where)
    return materials


def load_obj(path):
    """Reads a dmesh scene.

    Returns {"vertices": [(x, y, z)], "faces": [([i0, i1, ...], material)],
    "materials": {name: {"Kd", "Ke"}}}: vertex indices are 0-based, faces keep
    the file's corner order (counter-clockwise from the front).
    """
    vertices = []
    faces = []
    materials = {}
    material = None
    base = os.path.dirname(os.path.abspath(path))
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            tokens = line.split("#", 1)[0].split()
            if not tokens:
                continue
            where = f"{path}:{lineno}"
            key = tokens[0]
            if key == "v":
                vertices.append(_floats(tokens[1:], where))
            elif key == "f":
                idx = []
                for t in tokens[1:]:
                    try:
                        i = int(t.split("/")[0])
                    except ValueError:
                        raise SceneError(f"{where}: bad vertex index '{t}'")
                    i = i - 1 if i > 0 else len(vertices) + i
                    if not 0 <= i < len(vertices):
                        raise SceneError(f"{where}: vertex index '{t}' out of range")
                    idx.append(i)
                if len(idx) < 3:
                    raise SceneError(f"{where}: a face needs at least 3 corners")
                faces.append((idx, material))
            elif key == "usemtl":
                material = " ".join(tokens[1:])
            elif key == "mtllib":
                mtl = os.path.join(base, " ".join(tokens[1:]))
                if os.path.exists(mtl):
                    materials.update(load_mtl(mtl))
                else:
                    print(f"{where}: warning: material library {mtl} not found", file=sys.stderr)
    if not faces:
        raise SceneError(f"{path}: no faces")
    return {"vertices": vertices, "faces": faces, "materials": materials}


def load_camera(path):
    """A dmesh camera file as a dict with eye, target, up, fov, size."""
    with open(path, encoding="utf-8") as f:
        cam = json.load(f)
    cam.setdefault("up", [0, 1, 0])
    cam.setdefault("size", [512, 512])
    for k in ("eye", "target", "fov"):
        if k not in cam:
            raise SceneError(f"{path}: camera has no \"{k}\"")
    return cam


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def newell_normal(points):
    """Unnormalised polygon normal (Newell's method): points to the front of a CCW polygon."""
    n = [0.0, 0.0, 0.0]
    for i, p in enumerate(points):
        q = points[(i + 1) % len(points)]
        n[0] += (p[1] - q[1]) * (p[2] + q[2])
        n[1] += (p[2] - q[2]) * (p[0] + q[0])
        n[2] += (p[0] - q[0]) * (p[1] + q[1])
    return tuple(n)


def is_light(mat):
    return any(c > 0 for c in mat["Ke"])


def material_meshes(scene):
    """Triangles per material: {name: {"Kd", "Ke", "positions": [(x,y,z)], "triangles": [(a,b,c)]}}.

    Polygons are split into fans from their first corner (the winding, and so the
    front, is kept); lights are moved along their front normal by LIGHT_OFFSET of
    the scene's diagonal (see the module's documentation).
    """
    verts = scene["vertices"]
    lo = [min(v[k] for v in verts) for k in range(3)]
    hi = [max(v[k] for v in verts) for k in range(3)]
    offset = LIGHT_OFFSET * _norm(_sub(hi, lo))
    meshes = {}
    for idx, name in scene["faces"]:
        mat = scene["materials"].get(name)
        if mat is None:
            mat = {"Kd": DEFAULT_KD, "Ke": (0.0, 0.0, 0.0)}
        key = name if name is not None else "__default__"
        m = meshes.setdefault(key, {"Kd": mat["Kd"], "Ke": mat["Ke"], "positions": [],
                                    "triangles": []})
        pts = [verts[i] for i in idx]
        shift = (0.0, 0.0, 0.0)
        if is_light(mat):
            n = newell_normal(pts)
            ln = _norm(n)
            if ln == 0:
                continue
            shift = tuple(offset * c / ln for c in n)
        base = len(m["positions"])
        m["positions"].extend((p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]) for p in pts)
        for i in range(1, len(pts) - 1):
            a, b, c = pts[0], pts[i], pts[i + 1]
            if _norm(_cross(_sub(b, a), _sub(c, a))) == 0:
                continue  # a collinear fan triangle covers nothing (as in dmesh)
            m["triangles"].append((base, base + i, base + i + 1))
    return {k: v for k, v in meshes.items() if v["triangles"]}


def _rgb(c):
    return {"type": "rgb", "value": [float(c[0]), float(c[1]), float(c[2])]}


def make_mesh(mi, name, m):
    """A Mitsuba triangle mesh (no vertex normals: shading uses the face normals)."""
    props = mi.Properties()
    props["bsdf"] = mi.load_dict({"type": "diffuse", "reflectance": _rgb(m["Kd"])})
    if is_light(m):
        props["emitter"] = mi.load_dict({"type": "area", "radiance": _rgb(m["Ke"])})
    mesh = mi.Mesh(name, len(m["positions"]), len(m["triangles"]), props=props,
                   has_vertex_normals=False, has_vertex_texcoords=False)
    params = mi.traverse(mesh)
    params["vertex_positions"] = [float(c) for p in m["positions"] for c in p]
    params["faces"] = [int(i) for t in m["triangles"] for i in t]
    params.update()
    return mesh


def sensor_dict(mi, camera, size=None, sampler="ldsampler", crop=None):
    w, h = size if size else camera["size"]
    film = {
        "type": "hdrfilm",
        "width": int(w),
        "height": int(h),
        "pixel_format": "rgb",
        "component_format": "float32",
        "rfilter": {"type": "box"},
    }
    if crop:
        # Only the pixels x0..x0+cw-1, y0..y0+ch-1 of the w x h image (the same pixels and
        # rays as in the whole image).
        x0, y0, cw, ch = (int(c) for c in crop)
        film.update(crop_offset_x=x0, crop_offset_y=y0, crop_width=cw, crop_height=ch)
    return {
        "type": "perspective",
        "fov": float(camera["fov"]),
        "fov_axis": "y",
        "near_clip": 1e-3,
        "far_clip": 1e7,
        "to_world": mi.ScalarTransform4f().look_at(
            origin=[float(c) for c in camera["eye"]],
            target=[float(c) for c in camera["target"]],
            up=[float(c) for c in camera["up"]]),
        "film": film,
        # Default: Mitsuba's low-discrepancy sampler (randomised by the seed; spp a
        # power of 4): at the same spp its noise is 2-10x lower than the independent
        # sampler's on these scenes.
        "sampler": {"type": sampler},
    }


def path_integrator(max_depth):
    return {"type": "path", "max_depth": int(max_depth), "hide_emitters": False}


def scene_dict(mi, scene, camera, max_depth=2, size=None, integrator=None, sampler="ldsampler",
               crop=None):
    """The Mitsuba scene of a loaded dmesh scene, as a dict for mi.load_dict.

    scene: from load_obj; camera: from load_camera; size: (w, h) overriding the
    camera's; integrator: a dict replacing the path integrator (e.g. an aov);
    sampler: the sensor's sampler plugin ("ldsampler": spp must be a power of 4); crop:
    (x0, y0, w, h) renders only those pixels of the image (hdrfilm's crop window).
    """
    d = {"type": "scene",
         "integrator": integrator if integrator else path_integrator(max_depth),
         "sensor": sensor_dict(mi, camera, size, sampler, crop)}
    for i, (name, m) in enumerate(sorted(material_meshes(scene).items())):
        d[f"mesh_{i}_{name}"] = make_mesh(mi, name, m)
    return d


def check_one_sidedness(mi):
    """Asserts that Mitsuba's diffuse BSDF and area emitter are one-sided like dmesh's.

    Returns the four values checked (front and back of each).
    """
    bsdf = mi.load_dict({"type": "diffuse", "reflectance": _rgb((0.5, 0.5, 0.5))})
    ctx = mi.BSDFContext()
    si = mi.SurfaceInteraction3f()
    si.p = mi.Point3f(0, 0, 0)
    si.n = mi.Normal3f(0, 0, 1)
    si.sh_frame = mi.Frame3f(si.n)
    up = mi.Vector3f(0, 0.6, 0.8)
    down = mi.Vector3f(0, 0.6, -0.8)
    si.wi = up
    front = float(bsdf.eval(ctx, si, mi.Vector3f(0, -0.6, 0.8))[0])
    si.wi = down
    back = float(bsdf.eval(ctx, si, mi.Vector3f(0, -0.6, -0.8))[0])
    light = mi.load_dict({"type": "scene", "s": {
        "type": "rectangle", "emitter": {"type": "area", "radiance": _rgb((1, 1, 1))}}})
    emitter = light.shapes()[0].emitter()
    si.wi = up
    e_front = float(emitter.eval(si)[0])
    si.wi = down
    e_back = float(emitter.eval(si)[0])
    assert abs(front - 0.5 * 0.8 / math.pi) < 1e-5 and back == 0.0, (front, back)
    assert e_front == 1.0 and e_back == 0.0, (e_front, e_back)
    return {"bsdf_front": front, "bsdf_back": back, "emitter_front": e_front,
            "emitter_back": e_back}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--camera", help="camera JSON (default: camera.json beside the scene)")
    ap.add_argument("--max-depth", type=int, default=2)
    ap.add_argument("--spp", type=int, default=256, help="a power of 4 for the ldsampler")
    ap.add_argument("--sampler", default="ldsampler")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--size", help="WxH, overriding the camera's")
    ap.add_argument("-o", "--output", required=True, help="EXR file")
    args = ap.parse_args(argv)
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    check_one_sidedness(mi)
    cam_path = args.camera or os.path.join(os.path.dirname(args.scene), "camera.json")
    size = tuple(int(s) for s in args.size.split("x")) if args.size else None
    d = scene_dict(mi, load_obj(args.scene), load_camera(cam_path), args.max_depth, size,
                   sampler=args.sampler)
    img = mi.render(mi.load_dict(d), spp=args.spp, seed=args.seed)
    mi.Bitmap(img).write(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
