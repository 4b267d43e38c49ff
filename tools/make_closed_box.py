#!/usr/bin/env python3
"""Writes scenes/closed-box.gltf: a camera inside a closed 0.6 m box (a double wall: white outside, red
inside) floating in a 4 m room lit by a point light outside the box. Nothing may light the inside:
shadow rays give 0, shadow maps leak (docs/methods/vpl.md, "What shadow maps cannot see").

    python3 tools/make_closed_box.py [OUT.gltf]
"""
import sys

from gltf_scene import box, document, lambert, room, write


def build():
    objects = [(name, "white", tris) for name, tris in room([-2, 0, -2], [2, 3, 2]).items()]
    outside = box(0.0, 0.0, 0.3, 0.3, 0.6, 20, base_y=0.5)
    inside = []  # the same faces wound the other way: they face into the box
    for i in range(0, len(outside), 3):
        inside += [outside[i], outside[i + 2], outside[i + 1]]
    objects += [("box outside", "white", outside), ("box inside", "red", inside)]
    materials = {"white": lambert("white", [0.8, 0.8, 0.8]), "red": lambert("red", [0.8, 0.3, 0.2])}
    light = {"type": "point", "color": [1, 1, 1], "intensity": 20.0}
    camera = {"translation": [0.0, 0.8, 0.15], "yfov": 1.5}
    return document(objects, materials, camera, lights=[(light, [1.0, 2.5, 1.0])])


if __name__ == "__main__":
    write(build(), sys.argv[1] if len(sys.argv) > 1 else "scenes/closed-box.gltf")
