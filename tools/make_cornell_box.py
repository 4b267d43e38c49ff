#!/usr/bin/env python3
"""Writes scenes/cornell-box.gltf: the classic Cornell box, authored here so every number is visible.

Units: metres, linear radiometric RGB. The room is x in [-1, 1], y in [0, 2] (up), z in [-1, 1], open
towards +z where the camera stands. Walls are pure Lambert (KHR_materials_specular specularFactor 0,
metallic 0); the ceiling light is a one-sided emissive quad facing down.

    python3 tools/make_cornell_box.py [OUT.gltf]
"""
import base64
import json
import math
import struct
import sys

WHITE = [0.725, 0.71, 0.68]
RED = [0.63, 0.065, 0.05]
GREEN = [0.14, 0.45, 0.091]
LIGHT_RADIANCE = [17.0, 12.0, 4.0]  # emissiveFactor * emissiveStrength, as in the original measurements


def quad(a, b, c, d):
    """Two counter-clockwise triangles (seen from the front) for corners a b c d in order."""
    return [a, b, c, a, c, d]


def box(center_x, center_z, half_x, half_z, height, angle_deg):
    """An axis-aligned box standing on the floor, turned about y by angle_deg."""
    s, c = math.sin(math.radians(angle_deg)), math.cos(math.radians(angle_deg))

    def p(x, y, z):
        return [center_x + c * x + s * z, y, center_z - s * x + c * z]

    hx, hz, h = half_x, half_z, height
    v = {n: p(*xyz) for n, xyz in {
        "000": (-hx, 0, -hz), "100": (hx, 0, -hz), "110": (hx, h, -hz), "010": (-hx, h, -hz),
        "001": (-hx, 0, hz), "101": (hx, 0, hz), "111": (hx, h, hz), "011": (-hx, h, hz)}.items()}
    faces = [("001", "101", "111", "011"),  # +z
             ("100", "000", "010", "110"),  # -z
             ("101", "100", "110", "111"),  # +x
             ("000", "001", "011", "010"),  # -x
             ("011", "111", "110", "010"),  # top
             ("000", "100", "101", "001")]  # bottom
    tris = []
    for f in faces:
        tris += quad(*(v[k] for k in f))
    return tris


def flat_normals(positions):
    normals = []
    for i in range(0, len(positions), 3):
        a, b, c = positions[i:i + 3]
        e1 = [b[k] - a[k] for k in range(3)]
        e2 = [c[k] - a[k] for k in range(3)]
        n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
        length = math.sqrt(sum(x * x for x in n))
        normals += [[x / length for x in n]] * 3
    return normals


def build():
    objects = [  # (name, material, triangles)
        ("floor", "white", quad([-1, 0, 1], [1, 0, 1], [1, 0, -1], [-1, 0, -1])),
        ("ceiling", "white", quad([-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1])),
        ("back wall", "white", quad([-1, 0, -1], [1, 0, -1], [1, 2, -1], [-1, 2, -1])),
        ("left wall", "red", quad([-1, 0, 1], [-1, 0, -1], [-1, 2, -1], [-1, 2, 1])),
        ("right wall", "green", quad([1, 0, -1], [1, 0, 1], [1, 2, 1], [1, 2, -1])),
        ("light", "light", quad([-0.25, 1.99, -0.25], [0.25, 1.99, -0.25], [0.25, 1.99, 0.25], [-0.25, 1.99, 0.25])),
        ("short box", "white", box(0.33, 0.37, 0.3, 0.3, 0.6, -17)),
        ("tall box", "white", box(-0.33, -0.28, 0.3, 0.3, 1.2, 17)),
    ]
    materials = {
        "white": {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": WHITE + [1], "metallicFactor": 0.0}},
        "red": {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": RED + [1], "metallicFactor": 0.0}},
        "green": {"name": "green", "pbrMetallicRoughness": {"baseColorFactor": GREEN + [1], "metallicFactor": 0.0}},
        "light": {"name": "light", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0},
                  "emissiveFactor": [1.0, 12.0 / 17.0, 4.0 / 17.0],
                  "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": LIGHT_RADIANCE[0]}}},
    }
    for m in materials.values():  # specularFactor 0: how glTF asks for pure Lambert
        m.setdefault("extensions", {})["KHR_materials_specular"] = {"specularFactor": 0.0}
    material_index = {name: i for i, name in enumerate(materials)}

    blob = bytearray()
    accessors, views, meshes, nodes = [], [], [], []
    for name, material, positions in objects:
        normals = flat_normals(positions)
        for data, kind in ((positions, "POSITION"), (normals, "NORMAL")):
            offset = len(blob)
            for v in data:
                blob += struct.pack("<3f", *v)
            views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset})
            accessor = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(data), "type": "VEC3"}
            if kind == "POSITION":
                accessor["min"] = [min(v[k] for v in data) for k in range(3)]
                accessor["max"] = [max(v[k] for v in data) for k in range(3)]
            accessors.append(accessor)
        meshes.append({"name": name, "primitives": [{
            "attributes": {"POSITION": len(accessors) - 2, "NORMAL": len(accessors) - 1},
            "material": material_index[material]}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})
    nodes.append({"name": "camera", "camera": 0, "translation": [0, 1, 3.9]})

    return {
        "asset": {"version": "2.0", "generator": "manylight tools/make_cornell_box.py"},
        "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_materials_specular"],
        "scene": 0,
        "scenes": [{"name": "Cornell box", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.6911, "znear": 0.01}}],
        "meshes": meshes,
        "materials": list(materials.values()),
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes/cornell-box.gltf"
    with open(out, "w") as f:
        json.dump(build(), f, indent=1)
        f.write("\n")
