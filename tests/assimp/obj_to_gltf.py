#!/usr/bin/env python3
"""Writes a glTF 2.0 copy of an OBJ/MTL scene, for the tests of the Assimp scene reader.

Usage: obj_to_gltf.py SCENE.obj OUT.gltf|OUT.glb [--texture MATERIAL] [--mirror]

Every OBJ group becomes a mesh (one primitive per material, faces split into triangle fans)
under a child node of one root node whose matrix is not the identity: a 90 degree rotation about
y and a translation. The vertex data holds the positions that this matrix takes back to the
OBJ's, so the world positions are the OBJ's (rounded to float). Kd becomes baseColorFactor; Ke
becomes emissiveFactor (scaled into [0, 1], as glTF requires) times
KHR_materials_emissive_strength. With --texture, MATERIAL's base colour is a 2x2 PNG texture
(the texels 255 128 0, 0 255 0, 64 0 255, 255 255 255) and no factor. With --mirror, the root
matrix also mirrors (x -> -x before the rotation) and the triangles are written clockwise, as
glTF asks under a transform of negative determinant, so that their fronts stay the OBJ's. Only
the standard library is used.
"""
import base64
import json
import os
import struct
import sys
import zlib

# world = R * local + T; R turns 90 degrees about y: world.x = local.z, world.z = -local.x.
T = (100.0, -50.0, 25.0)
MATRIX = [0, 0, -1, 0,  0, 1, 0, 0,  1, 0, 0, 0,  T[0], T[1], T[2], 1]  # column-major
TEXELS = [(255, 128, 0), (0, 255, 0), (64, 0, 255), (255, 255, 255)]


MIRROR = [0, 0, 1, 0,  0, 1, 0, 0,  1, 0, 0, 0,  T[0], T[1], T[2], 1]  # world.z = local.x


def to_local(p, mirror=False):
    x, y, z = p[0] - T[0], p[1] - T[1], p[2] - T[2]
    # the inverse rotation: local.x = -world.z', local.z = world.x' (mirrored: local.x = z')
    return (z if mirror else -z, y, x)


def read_mtl(path):
    mats, cur = {}, None
    for line in open(path):
        t = line.split()
        if not t or t[0].startswith('#'):
            continue
        if t[0] == 'newmtl':
            cur = ' '.join(t[1:])
            mats[cur] = {'Kd': [0.5] * 3, 'Ke': [0.0] * 3}
        elif t[0] in ('Kd', 'Ke') and cur:
            v = [float(x) for x in t[1:4]]
            mats[cur][t[0]] = v if len(v) == 3 else v * 3
    return mats


def read_obj(path):
    verts, groups, order, mats = [], {}, [], {}
    group, mtl = 'default', None
    for line in open(path):
        t = line.split()
        if not t or t[0].startswith('#'):
            continue
        if t[0] == 'v':
            verts.append(tuple(float(x) for x in t[1:4]))
        elif t[0] in ('g', 'o'):
            group = ' '.join(t[1:])
        elif t[0] == 'usemtl':
            mtl = ' '.join(t[1:])
        elif t[0] == 'mtllib':
            mats.update(read_mtl(os.path.join(os.path.dirname(path), ' '.join(t[1:]))))
        elif t[0] == 'f':
            idx = []
            for c in t[1:]:
                i = int(c.split('/')[0])
                idx.append(i - 1 if i > 0 else len(verts) + i)
            if group not in groups:
                groups[group] = {}
                order.append(group)
            groups[group].setdefault(mtl, []).append(idx)
    return verts, groups, order, mats


def png(width, height, texels):
    raw = b''.join(b'\0' + bytes(c for px in texels[r * width:(r + 1) * width] for c in px)
                   for r in range(height))

    def chunk(kind, data):
        return (struct.pack('>I', len(data)) + kind + data +
                struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0))
            + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))


def main():
    args = sys.argv[1:]
    textured = None
    mirror = '--mirror' in args
    if mirror:
        args.remove('--mirror')
    if '--texture' in args:
        k = args.index('--texture')
        textured = args[k + 1]
        del args[k:k + 2]
    src, out = args
    verts, groups, order, mats = read_obj(src)
    positions = [to_local(p, mirror) for p in verts]
    binary = out.lower().endswith('.glb')
    blob = bytearray(b''.join(struct.pack('<3f', *p) for p in positions))
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    gltf = {'asset': {'version': '2.0', 'generator': 'dmesh tests obj_to_gltf.py'},
            'extensionsUsed': ['KHR_materials_emissive_strength'],
            'scene': 0, 'scenes': [{'nodes': [0]}],
            'nodes': [{'name': 'scene', 'matrix': MIRROR if mirror else MATRIX, 'children': []}],
            'meshes': [], 'materials': [], 'accessors': [], 'bufferViews': [], 'buffers': []}
    gltf['bufferViews'].append({'buffer': 0, 'byteOffset': 0, 'byteLength': len(blob),
                                'target': 34962})
    gltf['accessors'].append({'bufferView': 0, 'componentType': 5126, 'count': len(positions),
                              'type': 'VEC3', 'min': lo, 'max': hi})
    material_index = {}
    for name, m in mats.items():
        material_index[name] = len(gltf['materials'])
        peak = max(m['Ke'])
        mat = {'name': name,
               'pbrMetallicRoughness': {'baseColorFactor': m['Kd'] + [1.0], 'metallicFactor': 0.0,
                                        'roughnessFactor': 1.0}}
        if peak > 0:
            mat['emissiveFactor'] = [v / peak for v in m['Ke']]
            if peak != 1:
                mat['extensions'] = {'KHR_materials_emissive_strength': {'emissiveStrength': peak}}
        if name == textured:
            mat['pbrMetallicRoughness'] = {'baseColorTexture': {'index': 0}, 'metallicFactor': 0.0}
        gltf['materials'].append(mat)
    if textured:
        image = png(2, 2, TEXELS)
        if binary:
            while len(blob) % 4:
                blob.append(0)
            gltf['bufferViews'].append({'buffer': 0, 'byteOffset': len(blob),
                                        'byteLength': len(image)})
            blob += image
            gltf['images'] = [{'bufferView': len(gltf['bufferViews']) - 1,
                               'mimeType': 'image/png'}]
        else:
            name = os.path.splitext(os.path.basename(out))[0] + '.png'
            with open(os.path.join(os.path.dirname(out) or '.', name), 'wb') as f:
                f.write(image)
            gltf['images'] = [{'uri': name}]
        gltf['textures'] = [{'source': 0}]
    for g in order:
        prims = []
        for mtl, faces in groups[g].items():
            tris = [i for f in faces for k in range(1, len(f) - 1)
                    for i in ((f[0], f[k + 1], f[k]) if mirror else (f[0], f[k], f[k + 1]))]
            while len(blob) % 4:
                blob.append(0)
            gltf['bufferViews'].append({'buffer': 0, 'byteOffset': len(blob),
                                        'byteLength': 4 * len(tris), 'target': 34963})
            blob += struct.pack('<%dI' % len(tris), *tris)
            gltf['accessors'].append({'bufferView': len(gltf['bufferViews']) - 1,
                                      'componentType': 5125, 'count': len(tris), 'type': 'SCALAR'})
            prim = {'attributes': {'POSITION': 0}, 'indices': len(gltf['accessors']) - 1,
                    'mode': 4}
            if mtl in material_index:
                prim['material'] = material_index[mtl]
            prims.append(prim)
        gltf['meshes'].append({'name': g, 'primitives': prims})
        gltf['nodes'][0]['children'].append(len(gltf['nodes']))
        gltf['nodes'].append({'name': g, 'mesh': len(gltf['meshes']) - 1})
    while len(blob) % 4:
        blob.append(0)
    if binary:
        gltf['buffers'].append({'byteLength': len(blob)})
        text = json.dumps(gltf).encode()
        text += b' ' * (-len(text) % 4)
        body = (struct.pack('<I4s', len(text), b'JSON') + text +
                struct.pack('<I4s', len(blob), b'BIN\0') + bytes(blob))
        with open(out, 'wb') as f:
            f.write(struct.pack('<4sII', b'glTF', 2, 12 + len(body)) + body)
    else:
        bin_name = os.path.splitext(os.path.basename(out))[0] + '.bin'
        with open(os.path.join(os.path.dirname(out) or '.', bin_name), 'wb') as f:
            f.write(blob)
        gltf['buffers'].append({'byteLength': len(blob), 'uri': bin_name})
        with open(out, 'w') as f:
            json.dump(gltf, f, indent=1)


if __name__ == '__main__':
    main()
