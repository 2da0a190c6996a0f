#!/usr/bin/env python3
"""Writes data/cornell_box/cornell_box.glb from data/cornell_box/cornell_box.obj + .mtl.

Python 3 standard library only (json + struct). Millimetres become metres; one node
(and one mesh) per OBJ `o`/`g` surface, with the same name; each polygon becomes a fan of
triangles (0, i, i+1) in its own vertex order, so the winding is kept; baseColorFactor = Kd;
emissiveFactor = Ke / max(Ke) with KHR_materials_emissive_strength = max(Ke) when
max(Ke) > 1 (glTF limits emissiveFactor to [0, 1]).

    python3 scripts/make-cornell-gltf.py [OBJ] [OUT.glb]
"""
import json
import os
import struct
import sys

MM_TO_M = 0.001


def read_mtl(path):
    materials, current = {}, None
    for line in open(path):
        t = line.split('#')[0].split()
        if not t:
            continue
        if t[0] == 'newmtl':
            current = materials.setdefault(' '.join(t[1:]), {'Kd': [0.5] * 3, 'Ke': [0.0] * 3})
        elif t[0] in ('Kd', 'Ke'):
            v = [float(x) for x in t[1:]]
            current[t[0]] = v * 3 if len(v) == 1 else v
    return materials


def read_obj(path):
    folder = os.path.dirname(path)
    positions, surfaces, materials = [], [], {}
    surface, material = None, None
    for line in open(path):
        t = line.split('#')[0].split()
        if not t:
            continue
        if t[0] == 'v':
            positions.append([float(x) for x in t[1:4]])
        elif t[0] in ('o', 'g'):
            surface = {'name': ' '.join(t[1:]), 'faces': []}
            surfaces.append(surface)
        elif t[0] == 'usemtl':
            material = ' '.join(t[1:])
        elif t[0] == 'mtllib':
            materials.update(read_mtl(os.path.join(folder, ' '.join(t[1:]))))
        elif t[0] == 'f':
            idx = [int(c.split('/')[0]) for c in t[1:]]
            idx = [i - 1 if i > 0 else len(positions) + i for i in idx]
            surface['faces'].append((material, idx))
    return positions, surfaces, materials


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
    obj = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, 'data/cornell_box/cornell_box.obj')
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, 'data/cornell_box/cornell_box.glb')
    positions, surfaces, mtl = read_obj(obj)

    gltf = {'asset': {'version': '2.0', 'generator': 'scripts/make-cornell-gltf.py'},
            'scene': 0, 'scenes': [{'nodes': []}], 'nodes': [], 'meshes': [],
            'materials': [], 'accessors': [], 'bufferViews': [], 'buffers': []}
    material_index = {}
    for name, m in mtl.items():
        material = {'name': name,
                    'pbrMetallicRoughness': {'baseColorFactor': m['Kd'] + [1.0],
                                             'metallicFactor': 0.0, 'roughnessFactor': 1.0}}
        peak = max(m['Ke'])
        if peak > 0:
            strength = peak if peak > 1 else 1.0
            material['emissiveFactor'] = [c / strength for c in m['Ke']]
            if strength != 1.0:
                material['extensions'] = {'KHR_materials_emissive_strength': {'emissiveStrength': strength}}
                gltf['extensionsUsed'] = ['KHR_materials_emissive_strength']
        material_index[name] = len(gltf['materials'])
        gltf['materials'].append(material)

    blob = bytearray()

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        gltf['bufferViews'].append({'buffer': 0, 'byteOffset': len(blob), 'byteLength': len(data),
                                    'target': target})
        blob.extend(data)
        return len(gltf['bufferViews']) - 1

    for s in surfaces:
        primitives = []
        by_material = {}
        for material, idx in s['faces']:
            by_material.setdefault(material, []).append(idx)
        for material, faces in by_material.items():
            used = sorted({i for f in faces for i in f})
            local = {g: k for k, g in enumerate(used)}
            pts = [[c * MM_TO_M for c in positions[g]] for g in used]
            tris = [local[f[k]] for f in faces for i in range(1, len(f) - 1) for k in (0, i, i + 1)]
            pos_view = add_view(b''.join(struct.pack('<3f', *p) for p in pts), 34962)
            idx_view = add_view(struct.pack('<%dH' % len(tris), *tris), 34963)
            gltf['accessors'].append({'bufferView': pos_view, 'componentType': 5126, 'count': len(pts),
                                      'type': 'VEC3',
                                      'min': [min(p[k] for p in pts) for k in range(3)],
                                      'max': [max(p[k] for p in pts) for k in range(3)]})
            gltf['accessors'].append({'bufferView': idx_view, 'componentType': 5123,
                                      'count': len(tris), 'type': 'SCALAR'})
            primitives.append({'attributes': {'POSITION': len(gltf['accessors']) - 2},
                               'indices': len(gltf['accessors']) - 1, 'mode': 4,
                               'material': material_index[material]})
        gltf['meshes'].append({'name': s['name'], 'primitives': primitives})
        gltf['nodes'].append({'name': s['name'], 'mesh': len(gltf['meshes']) - 1})
        gltf['scenes'][0]['nodes'].append(len(gltf['nodes']) - 1)

    while len(blob) % 4:
        blob.append(0)
    gltf['buffers'].append({'byteLength': len(blob)})
    text = json.dumps(gltf, separators=(',', ':')).encode()
    text += b' ' * (-len(text) % 4)
    glb = struct.pack('<4sII', b'glTF', 2, 12 + 8 + len(text) + 8 + len(blob))
    glb += struct.pack('<II', len(text), 0x4E4F534A) + text
    glb += struct.pack('<II', len(blob), 0x004E4942) + bytes(blob)
    with open(out + '.tmp', 'wb') as f:
        f.write(glb)
    os.replace(out + '.tmp', out)  # never a half-written file
    print('%s: %d nodes, %d bytes' % (out, len(gltf['nodes']), len(glb)))


if __name__ == '__main__':
    main()
