#!/usr/bin/env python3
"""Writes scenes/corner-light.gltf: the hard case for clamping. A white room lit only by a point light
3 cm from a top corner, so the first-bounce VPLs crowd the corner's three walls (r -> 0 between VPLs and
the surfaces beside them), plus a near-mirror metal box (roughness 0.05) and a glossy panel that
receive and re-emit glossy light. Clamping visibly removes energy around the corner.

    python3 tools/make_corner_light.py [OUT.gltf]
"""
import sys

from gltf_scene import box, document, lambert, quad, room, write


def build():
    walls = room([-2, 0, -2], [2, 3, 2])
    objects = [(name, "white", tris) for name, tris in walls.items()]
    objects += [
        ("mirror box", "mirror", box(0.9, -0.6, 0.45, 0.45, 0.9, 25)),
        ("glossy panel", "glossy", quad([-1.99, 0.3, 1.2], [-1.99, 0.3, -0.2], [-1.99, 1.7, -0.2], [-1.99, 1.7, 1.2])),
    ]
    materials = {
        "white": lambert("white", [0.8, 0.8, 0.8]),
        "mirror": {"name": "near mirror", "pbrMetallicRoughness": {
            "baseColorFactor": [0.95, 0.93, 0.88, 1], "metallicFactor": 1.0, "roughnessFactor": 0.05}},
        "glossy": {"name": "glossy blue", "pbrMetallicRoughness": {
            "baseColorFactor": [0.1, 0.2, 0.6, 1], "metallicFactor": 0.0, "roughnessFactor": 0.25}},
    }
    light = {"type": "point", "color": [1.0, 0.9, 0.75], "intensity": 6.0}
    # From the front-right, looking at the back-left corner where the light is.
    camera = {"translation": [1.7, 1.5, 1.9], "rotation": [-0.0611, 0.3131, 0.0202, 0.9475], "yfov": 1.2}
    return document(objects, materials, camera, lights=[(light, [-1.97, 2.97, -1.97])])


if __name__ == "__main__":
    write(build(), sys.argv[1] if len(sys.argv) > 1 else "scenes/corner-light.gltf")
