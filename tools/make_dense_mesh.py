#!/usr/bin/env python3
"""A room (white walls, an area light in the ceiling) with a dense rippled heightfield on its floor:
the large-scene test and benchmark (--emissive: every heightfield triangle is a light). --triangles sets the heightfield's size (2 N^2 triangles for an N x N
grid, rounded to the nearest N). The heightfield goes to OUT.bin beside OUT.gltf (indexed, uint32)."""
import argparse
import array
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_scene as g  # noqa: E402


def heightfield(n, half, base_y, amplitude):
    """(positions, indices) of an n x n grid of quads over [-half, half]^2 at height base_y + ripples."""
    step = 2 * half / n
    coords = [-half + i * step for i in range(n + 1)]
    ripple_x = [amplitude * math.sin(7.0 * x) for x in coords]
    ripple_z = [amplitude * math.cos(5.0 * z) for z in coords]
    positions = array.array("f")
    for j, z in enumerate(coords):
        rz = ripple_z[j]
        for i, x in enumerate(coords):
            positions.extend((x, base_y + ripple_x[i] * rz, z))
    indices = array.array("I")
    row = n + 1
    for j in range(n):
        for i in range(n):
            a = j * row + i  # quad a (x, z), a + 1 (x + 1, z), a + row (x, z + 1): faces +y
            indices.extend((a, a + row, a + 1, a + 1, a + row, a + row + 1))
    return positions, indices


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("output", help="OUT.gltf (OUT.bin is written beside it)")
    parser.add_argument("--triangles", type=int, default=1_000_000)
    parser.add_argument("--emissive", action="store_true",
                        help="the heightfield glows (every triangle an area light): the many-lights case")
    args = parser.parse_args()
    n = max(1, round(math.sqrt(args.triangles / 2)))

    walls = g.room([-1, 0, -1], [1, 2, 1])
    light = g.quad([-0.25, 1.99, -0.25], [0.25, 1.99, -0.25], [0.25, 1.99, 0.25], [-0.25, 1.99, 0.25])
    materials = {"white": g.lambert("white", [0.7, 0.7, 0.7]), "clay": g.lambert("clay", [0.6, 0.45, 0.3]),
                 "light": {"name": "light", "emissiveFactor": [1, 1, 1],
                           "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 15.0}}}}
    if args.emissive:
        materials["clay"]["emissiveFactor"] = [0.3, 0.2, 0.1]
    objects = [(name, "white", tris) for name, tris in walls.items() if name != "front wall"]
    objects.append(("light", "light", light))
    camera = {"translation": [0, 1.0, 2.6], "yfov": 0.9}
    doc = g.document(objects, materials, camera)

    positions, indices = heightfield(n, 0.95, 0.2, 0.1)
    bin_path = os.path.splitext(args.output)[0] + ".bin"
    g.append_external_mesh(doc, bin_path, "heightfield", list(materials).index("clay"), positions, indices)
    g.write(doc, args.output)
    print("%s: %d heightfield triangles (%d x %d grid) + the room" % (args.output, 2 * n * n, n, n))


if __name__ == "__main__":
    main()
