#!/usr/bin/env python3
"""Writes scenes/cornell-box.gltf: the classic Cornell box, authored here so every number is visible.

The room is x in [-1, 1], y in [0, 2] (up), z in [-1, 1], open towards +z where the camera stands. Walls
are pure Lambert; the ceiling light is a one-sided emissive quad facing down, 1 cm below the ceiling.
Camera 0 is the classic view; camera 1 looks at the boxes with the light out of view.

    python3 tools/make_cornell_box.py [OUT.gltf]
"""
import sys

from gltf_scene import box, document, lambert, quad, room, write

WHITE = [0.725, 0.71, 0.68]
RED = [0.63, 0.065, 0.05]
GREEN = [0.14, 0.45, 0.091]
LIGHT_RADIANCE = [17.0, 12.0, 4.0]  # emissiveFactor * emissiveStrength, as in the original measurements


def build():
    walls = room([-1, 0, -1], [1, 2, 1])
    objects = [
        ("floor", "white", walls["floor"]),
        ("ceiling", "white", walls["ceiling"]),
        ("back wall", "white", walls["back wall"]),
        ("left wall", "red", walls["left wall"]),
        ("right wall", "green", walls["right wall"]),
        ("light", "light", quad([-0.25, 1.99, -0.25], [0.25, 1.99, -0.25], [0.25, 1.99, 0.25], [-0.25, 1.99, 0.25])),
        ("short box", "white", box(0.33, 0.37, 0.3, 0.3, 0.6, -17)),
        ("tall box", "white", box(-0.33, -0.28, 0.3, 0.3, 1.2, 17)),
    ]
    light = lambert("light", [0, 0, 0])
    light["emissiveFactor"] = [c / LIGHT_RADIANCE[0] for c in LIGHT_RADIANCE]
    light["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": LIGHT_RADIANCE[0]}
    materials = {"white": lambert("white", WHITE), "red": lambert("red", RED), "green": lambert("green", GREEN),
                 "light": light}
    views = [{"translation": [0, 1, 3.9], "yfov": 0.6911},
             # camera 1: the boxes and walls without the light in view (no emitter edges to alias)
             {"translation": [0, 0.75, 2.0], "rotation": [-0.0479, 0.0096, 0.0005, 0.9988], "yfov": 0.6}]
    return document(objects, materials, views)


if __name__ == "__main__":
    write(build(), sys.argv[1] if len(sys.argv) > 1 else "scenes/cornell-box.gltf")
