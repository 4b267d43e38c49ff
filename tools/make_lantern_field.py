#!/usr/bin/env python3
"""A night field of many small lights: a --field-size square ground (400 m) with a few buildings under --lights small
emissive triangles (lanterns, facing down, warm and cool, scattered 1.5-3 m above it, seen from under them), no sky. Each point
is lit almost only by the lanterns near it, so the power-proportional light choice, which draws any of
them, is the hard case the light tree (--light-sampler tree) is for. The lanterns go to OUT.0.bin, OUT.1.bin
and OUT.2.bin beside OUT.gltf (one per colour; indexed, uint32)."""
import argparse
import array
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_scene as g  # noqa: E402

COLOURS = ([1.0, 0.75, 0.45], [0.6, 0.8, 1.0], [1.0, 0.5, 0.3])  # emissiveFactor (radiance / strength)


def lanterns(count, half, rng):
    """(positions, indices, colour of each triangle): small triangles facing down at random places."""
    positions, indices, colours = array.array("f"), array.array("I"), []
    for i in range(count):
        x, z, y = rng.uniform(-half, half), rng.uniform(-half, half), rng.uniform(1.5, 3.0)
        size = rng.uniform(0.05, 0.15)
        turn = rng.uniform(0, 2 * math.pi)
        corners = [(x + size * math.cos(turn + k * 2 * math.pi / 3), y, z + size * math.sin(turn + k * 2 * math.pi / 3))
                   for k in (0, 1, 2)]  # counter-clockwise in (x, z): the normal points down
        for c in corners:
            positions.extend(c)
        indices.extend((3 * i, 3 * i + 1, 3 * i + 2))
        colours.append(i % len(COLOURS))
    return positions, indices, colours


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("output", help="OUT.gltf (its .bin files are written beside it)")
    parser.add_argument("--lights", type=int, default=100_000, help="emissive triangles")
    parser.add_argument("--field-size", type=float, default=400.0, help="the ground's side in metres")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    half = args.field_size / 2
    ground = g.quad([-half, 0, -half], [-half, 0, half], [half, 0, half], [half, 0, -half])
    buildings = []
    for i in range(12):
        buildings += g.box(rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0),
                           rng.uniform(1.0, 6.0), rng.uniform(0, 90))
    materials = {"ground": g.lambert("ground", [0.5, 0.5, 0.45]), "walls": g.lambert("walls", [0.7, 0.6, 0.5])}
    for k, colour in enumerate(COLOURS):
        materials["lantern %d" % k] = {"name": "lantern %d" % k, "emissiveFactor": colour,
                                       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 100.0}}}
    objects = [("ground", "ground", ground), ("buildings", "walls", buildings)]
    camera = {"translation": [0, 1.0, 14.0], "rotation": g.look_rotation([0, -0.7, -1]), "yfov": 0.9}  # under them, looking down: none in view
    doc = g.document(objects, materials, camera)
    positions, indices, colours = lanterns(args.lights, half, rng)
    bin_path = os.path.splitext(args.output)[0]
    for k in range(len(COLOURS)):  # one mesh (and buffer) per colour
        mine = [i for i, c in enumerate(colours) if c == k]
        p, idx = array.array("f"), array.array("I")
        for n, i in enumerate(mine):
            p.extend(positions[9 * i:9 * i + 9])
            idx.extend((3 * n, 3 * n + 1, 3 * n + 2))
        g.append_external_mesh(doc, "%s.%d.bin" % (bin_path, k), "lanterns %d" % k, list(materials).index("lantern %d" % k), p, idx)
    g.write(doc, args.output)
    print("%s: %d lanterns over a %g m field, %d buildings" % (args.output, args.lights, 2 * half, 12))


if __name__ == "__main__":
    main()
