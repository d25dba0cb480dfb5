"""Checks a baked glTF of a `dmesh run` folder (its scene.glb, or `dmesh export` of its
solved.ply) against solved.ply, solved.obj and report.json: node names, one vertex per solution
node, COLOR_0 = clamp(2^k B / pi, 0, 1) with k the shaded PNG's exposure, _RADIOSITY = B.
Usage: check_glb.py RUNDIR FILE.glb"""
import json
import math
import struct
import sys


def read_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and length == len(data), (magic, version, length)
    jlen, jtype = struct.unpack_from("<II", data, 12)
    assert jtype == 0x4E4F534A
    doc = json.loads(data[20:20 + jlen])
    blen, btype = struct.unpack_from("<II", data, 20 + jlen)
    assert btype == 0x004E4942
    return doc, data[28 + jlen:28 + jlen + blen]


def accessor(doc, binary, index):
    a = doc["accessors"][index]
    v = doc["bufferViews"][a["bufferView"]]
    n = {"SCALAR": 1, "VEC3": 3}[a["type"]]
    fmt = {5126: "f", 5125: "I"}[a["componentType"]]
    stride = v.get("byteStride", 4 * n)
    base = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    return [struct.unpack_from("<%d%s" % (n, fmt), binary, base + i * stride)
            for i in range(a["count"])]


def read_ply(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    nv = next(int(l.split()[2]) for l in header if l.startswith("element vertex"))
    props = [l for l in header if l.startswith("property float")]
    assert len(props) == 9, props
    return [struct.unpack_from("<9f", data, end + 36 * i) for i in range(nv)]


def main(run, glb):
    doc, binary = read_glb(glb)
    nodes = read_ply(run + "/solved.ply")
    groups = [l.split(None, 1)[1].strip() for l in open(run + "/solved.obj") if l.startswith("g ")]
    stops = json.load(open(run + "/report.json"))["view"]["modes"]["shaded"]["exposure_stops"]
    # The export finds the exposure again from the PLY's floats: equal but for rounding.
    assert abs(doc["asset"]["extras"]["dmesh_exposure_stops"] - stops) < 1e-5
    stops = doc["asset"]["extras"]["dmesh_exposure_stops"]
    assert doc["extensionsUsed"] == ["KHR_materials_unlit"]
    names = [n.get("name", "") for n in doc["nodes"]]
    assert names[-4:] == ["d0", "ev", "ve", "eee"], names[-4:]
    assert [n.replace(" ", "_") for n in names[:-4]] == groups, (names, groups)
    print("nodes:", len(names), "of which polygons", len(groups), ":", ", ".join(names[:8]), "...")
    # One vertex per solution node, in node order.
    pos, col, rad = [], [], []
    for n in doc["nodes"][:-4]:
        if "mesh" not in n:
            continue
        for p in doc["meshes"][n["mesh"]]["primitives"]:
            assert p.get("mode", 4) == 4
            assert doc["materials"][p["material"]]["extensions"] == {"KHR_materials_unlit": {}}
            pos += accessor(doc, binary, p["attributes"]["POSITION"])
            col += accessor(doc, binary, p["attributes"]["COLOR_0"])
            rad += accessor(doc, binary, p["attributes"]["_RADIOSITY"])
    assert len(pos) == len(nodes), (len(pos), len(nodes))
    print("vertices:", len(pos), "= solution nodes:", len(nodes))
    for i, v in enumerate(nodes):
        assert pos[i] == v[0:3] and rad[i] == v[3:6], (i, pos[i], rad[i], v)
    # The curves are lines.
    for n in doc["nodes"][-4:]:
        if "mesh" in n:
            (p,) = doc["meshes"][n["mesh"]]["primitives"]
            assert p["mode"] == 1 and len(accessor(doc, binary, p["indices"])) % 2 == 0
    assert "mesh" in doc["nodes"][-4] and "mesh" in doc["nodes"][-3], "no D0 or EV curves"
    # COLOR_0 at a few nodes: the brightest, and spread through the list.
    k = 2.0 ** stops / math.pi
    bright = max(range(len(nodes)), key=lambda i: max(nodes[i][3:6]))
    picks = sorted({0, len(nodes) // 3, len(nodes) // 2, 2 * len(nodes) // 3, len(nodes) - 1,
                    bright})
    print("exposure %.6f stops" % stops)
    for i in picks:
        want = [min(max(k * b, 0.0), 1.0) for b in nodes[i][3:6]]
        got = col[i]
        print("node %d: B %s -> COLOR_0 %s" % (i, ["%.6g" % b for b in nodes[i][3:6]],
                                              ["%.6f" % c for c in got]))
        for g, w in zip(got, want):
            assert abs(g - w) <= 2e-6, (i, got, want)
    assert max(col[bright]) == 1.0, "the brightest node is not saturated"
    # The floor node nearest (245, 0, 281.4), between the blocks, as solved and exposed today
    # (with the near-field gather and the refined mesh of the default run, its indirect rounds
    # included); the tolerance allows for the indirect light of a slightly different mesh.
    at = min(range(len(nodes)),
             key=lambda i: sum((a - b) ** 2 for a, b in zip(nodes[i][0:3], (245, 0, 281.4))))
    assert sum((a - b) ** 2 for a, b in zip(nodes[at][0:3], (245, 0, 281.4))) < 1.0, nodes[at]
    for g, w in zip(col[at], (0.6229, 0.4363, 0.1219)):
        assert abs(g - w) < 5e-3, (col[at], "floor node", at)
    print("ok")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
