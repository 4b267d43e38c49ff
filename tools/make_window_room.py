#!/usr/bin/env python3
"""Writes a room lit through a window: a closed 4 x 3 x 4 m room of single-sided walls (the kind a
modelling tool exports) with a 1.2 x 1 m window in its front wall, a sun outside shining in through it,
and the camera inside. Light reaches the inside only through the window: what shadow maps let through
the walls shows as light where shadow rays and the path tracer have none (docs/measurements.md,
"window room").

    python3 tools/make_window_room.py OUT.gltf
"""
import math
import sys

from gltf_scene import box, document, lambert, look_rotation, quad, room, write


def front_wall_with_window(x0, x1, y0, y1, z, hole):
    """The wall z = const facing -z (into the room), without the rectangle hole = (hx0, hx1, hy0, hy1)."""
    hx0, hx1, hy0, hy1 = hole
    # Four panels around the hole, each wound as room()'s front wall (x descending along the bottom).
    panels = [(x0, x1, y0, hy0), (x0, x1, hy1, y1), (x0, hx0, hy0, hy1), (hx1, x1, hy0, hy1)]
    tris = []
    for a0, a1, b0, b1 in panels:
        tris += quad([a1, b0, z], [a0, b0, z], [a0, b1, z], [a1, b1, z])
    return tris


def build():
    walls = room([-2, 0, -2], [2, 3, 2])
    objects = [(name, "white", tris) for name, tris in walls.items() if name != "front wall"]
    objects.append(("front wall with a window", "white", front_wall_with_window(-2, 2, 0, 3, 2, (-0.6, 0.6, 1.0, 2.0))))
    objects.append(("table", "red", box(-0.5, -0.6, 0.5, 0.35, 0.75, 15)))
    materials = {"white": lambert("white", [0.8, 0.8, 0.8]), "red": lambert("red", [0.7, 0.25, 0.2])}
    # The sun travels into the room through the window, down onto the floor and the table.
    travel = [0.25, -0.55, -0.8]
    norm = math.sqrt(sum(c * c for c in travel))
    sun = {"type": "directional", "color": [1.0, 0.95, 0.85], "intensity": 5.0}
    camera = {"translation": [1.6, 1.6, 1.6], "rotation": look_rotation([-0.7, -0.35, -0.62]), "yfov": 1.1}
    return document(objects, materials, camera, lights=[(sun, [0, 5, 8], look_rotation([c / norm for c in travel]))])


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: make_window_room.py OUT.gltf")
    write(build(), sys.argv[1])
