#!/usr/bin/env python3
"""Writes scenes/colored-corner.gltf: a closed 2 m room, white walls (albedo 0.8) and one wall of
(0.2, 0.3, 0.8), lit by a point light 5 cm from the corner that the coloured wall forms with two white
ones; the camera looks into that corner. The case an outside review reported as a colour-dependent VPL bias
(docs/methods/vpl.md).

    python3 tools/make_colored_corner.py [OUT.gltf]
"""
import sys

from gltf_scene import document, lambert, room, write


def build():
    walls = room([-1, 0, -1], [1, 2, 1])
    objects = [(name, "blue" if name == "left wall" else "white", tris) for name, tris in walls.items()]
    materials = {"white": lambert("white", [0.8, 0.8, 0.8]), "blue": lambert("blue", [0.2, 0.3, 0.8])}
    light = {"type": "point", "color": [1, 1, 1], "intensity": 2.0}
    camera = {"translation": [0.8, 1.0, 0.8], "rotation": [0.17190, 0.37600, -0.07120, 0.90775], "yfov": 1.2}
    return document(objects, materials, camera, lights=[(light, [-0.95, 1.95, -0.95])])


if __name__ == "__main__":
    write(build(), sys.argv[1] if len(sys.argv) > 1 else "scenes/colored-corner.gltf")
