#!/usr/bin/env python3
"""Writes the scenes of what users' files carry, into a folder:

- alpha-panel.gltf: a leaf-green panel of alphaMode MASK over a floor, its base colour texture's alpha a
  checker, under a sun: its shadow is a checker, not a square.
- normal-wall.gltf: a wall whose normal map carries vertical ridges, under a sun grazing it from the
  side: the ridges show as stripes of light and shade on a flat wall.
- texcoord1.gltf: a board whose base colour texture (a red and white checker) reads TEXCOORD_1 through
  KHR_texture_transform (scaled, rotated, offset); its TEXCOORD_0 is all zeros, so a renderer that read
  set 0 would paint it one colour. A point light in front.
- glass.gltf: a glass sphere (a closed volume of index 1.5 whose inside absorbs a little red) and a thin
  glass pane standing on a checkered floor, under an emissive panel: the sphere shows the floor upside
  down and casts a bright caustic, the pane lets the floor through unbent.
- no-camera.gltf: boxes on a disk, with no camera and no light, as most published models come: the
  renderer frames it, and it is lit by an environment (--environment-color).

Textures are embedded PNGs, geometry an embedded buffer; the tangent frames are the loader's (from the
texture coordinates).

    python3 tools/make_material_scenes.py OUT_DIR [SCENE...]   (all of them by default)
"""
import math
import os
import sys

from gltf_scene import box, disk, document, glass, lambert, look_rotation, png_data_uri, quad, sphere, write


NEAREST = 9728  # a checker's cells stay sharp


def normalize(v):
    length = math.sqrt(sum(c * c for c in v))
    return [c / length for c in v]


def sun(travel, intensity=3.0):
    light = {"type": "directional", "color": [1.0, 0.95, 0.85], "intensity": intensity}
    return (light, [0, 10, 0], look_rotation(normalize(travel)))


def camera(position, target, yfov):
    return {"translation": position, "rotation": look_rotation(normalize([t - p for t, p in zip(target, position)])),
            "yfov": yfov}


def quad_uvs():
    """quad()'s six corners' texture coordinates, for corners a b c d at (0, 1) (1, 1) (1, 0) (0, 0):
    a glTF image's v runs down, so the texture stands upright on a quad wound a (bottom left) to d."""
    a, b, c, d = [0, 1], [1, 1], [1, 0], [0, 0]
    return [a, b, c, a, c, d]


def floor(half):
    return quad([-half, 0, half], [half, 0, half], [half, 0, -half], [-half, 0, -half])


def alpha_panel():
    cells = 8
    checker = [[(50, 150, 50, 255 if (x + y) % 2 == 0 else 0) for x in range(cells)] for y in range(cells)]
    leaf = {"name": "masked leaf", "alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": True,
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 0.8}}
    panel = quad([-1, 1.2, 1], [1, 1.2, 1], [1, 1.2, -1], [-1, 1.2, -1])
    objects = [("floor", "floor", floor(3)), ("panel", "leaf", panel, None, {"TEXCOORD_0": quad_uvs()})]
    materials = {"floor": lambert("floor", [0.7, 0.7, 0.7]), "leaf": leaf}
    return document(objects, materials, camera([0, 4.2, 4.2], [0, 0.3, 0], 0.75), lights=[sun([0.35, -1.0, 0.25])],
                    images=[png_data_uri(cells, cells, checker)], mag_filter=NEAREST)


def normal_wall():
    width, ridges = 64, 8
    texels = []
    for x in range(width):
        slope = 0.8 * math.sin(2 * math.pi * ridges * (x + 0.5) / width)
        n = normalize([slope, 0.0, 1.0])
        texels.append(tuple(int(round((c * 0.5 + 0.5) * 255)) for c in n) + (255,))
    normal_map = [texels] * 4
    wall_material = {"name": "ridged plaster", "normalTexture": {"index": 0, "scale": 1.0},
                     "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.75, 0.7, 1], "metallicFactor": 0.0,
                                              "roughnessFactor": 0.9}}
    wall = quad([-1.5, 0, 0], [1.5, 0, 0], [1.5, 2, 0], [-1.5, 2, 0])  # facing +z
    objects = [("floor", "floor", floor(3)), ("wall", "wall", wall, None, {"TEXCOORD_0": quad_uvs()})]
    materials = {"floor": lambert("floor", [0.5, 0.5, 0.5]), "wall": wall_material}
    # The sun comes from +x, 10 degrees off the wall's plane: the ridges' sides facing it are lit.
    return document(objects, materials, camera([0, 1, 3.5], [0, 1, 0], 0.8),
                    lights=[sun([-1.0, -0.2, -math.tan(math.radians(10))], 4.0)],
                    images=[png_data_uri(width, 4, normal_map)])


def texcoord1():
    cells = 4
    checker = [[(200, 30, 30, 255) if (x + y) % 2 == 0 else (230, 230, 230, 255) for x in range(cells)]
               for y in range(cells)]
    board_material = {"name": "checker on set 1",
                      "pbrMetallicRoughness": {"baseColorTexture": {
                          "index": 0, "texCoord": 0,
                          "extensions": {"KHR_texture_transform": {"texCoord": 1, "offset": [0.25, 0.0],
                                                                   "rotation": 0.3, "scale": [2.0, 2.0]}}},
                          "metallicFactor": 0.0, "roughnessFactor": 0.7}}
    board = quad([-1, 0.2, 0], [1, 0.2, 0], [1, 1.8, 0], [-1, 1.8, 0])
    objects = [("floor", "floor", floor(3)),
               ("board", "board", board, None, {"TEXCOORD_0": [[0, 0]] * 6, "TEXCOORD_1": quad_uvs()})]
    materials = {"floor": lambert("floor", [0.6, 0.6, 0.6]), "board": board_material}
    point = ({"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 8.0}, [0.3, 1.4, 1.6])
    doc = document(objects, materials, camera([0, 1, 3.2], [0, 1, 0], 0.8), lights=[point],
                   images=[png_data_uri(cells, cells, checker)], mag_filter=NEAREST)
    doc["extensionsUsed"] = sorted(set(doc["extensionsUsed"]) | {"KHR_texture_transform"})
    return doc


def glass_scene():
    cells = 8
    checker = [[(220, 220, 220, 255) if (x + y) % 2 == 0 else (40, 60, 140, 255) for x in range(cells)]
               for y in range(cells)]
    floor_material = {"name": "checker", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                                  "metallicFactor": 0.0, "roughnessFactor": 0.9}}
    ball_positions, ball_normals = sphere([-0.45, 0.5, 0.0], 0.5)
    pane = quad([0.25, 0.0, 0.6], [1.25, 0.0, 0.1], [1.25, 1.1, 0.1], [0.25, 1.1, 0.6])
    lamp = quad([-0.6, 2.4, 0.6], [0.6, 2.4, 0.6], [0.6, 2.4, -0.6], [-0.6, 2.4, -0.6])[::-1]  # facing down
    back = quad([-3, 0, -1.5], [3, 0, -1.5], [3, 3, -1.5], [-3, 3, -1.5])
    objects = [("floor", "checker", floor(3), None, {"TEXCOORD_0": [[3 * (p[0] + 3) / 6, 3 * (p[2] + 3) / 6]
                                                                     for p in floor(3)]}),
               ("back wall", "wall", back), ("glass ball", "ball", ball_positions, ball_normals),
               ("glass pane", "pane", pane), ("lamp", "lamp", lamp)]
    materials = {"checker": floor_material, "wall": lambert("wall", [0.6, 0.6, 0.6]),
                 "ball": glass("glass ball", ior=1.5, thickness=1.0, attenuation=([0.8, 1.0, 1.0], 1.0)),
                 "pane": glass("window pane", roughness=0.0, color=(0.75, 0.95, 0.8)),
                 "lamp": {"name": "lamp", "emissiveFactor": [1.0, 1.0, 1.0],
                          "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 6.0}},
                          "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0}}}
    return document(objects, materials, camera([0.3, 1.3, 3.6], [0, 0.45, 0], 0.75),
                    images=[png_data_uri(cells, cells, checker)], mag_filter=NEAREST)


def no_camera():
    objects = [("ground", "ground", disk(1.6, 0, 48, True)),
               ("tall box", "orange", box(-0.6, -0.3, 0.35, 0.35, 1.4, 20)),
               ("low box", "blue", box(0.7, 0.4, 0.5, 0.4, 0.6, -15))]
    materials = {"ground": lambert("ground", [0.6, 0.6, 0.6]), "orange": lambert("orange", [0.8, 0.45, 0.15]),
                 "blue": lambert("blue", [0.2, 0.35, 0.7])}
    return document(objects, materials, None)


SCENES = {"alpha-panel": alpha_panel, "normal-wall": normal_wall, "texcoord1": texcoord1, "glass": glass_scene,
          "no-camera": no_camera}

if __name__ == "__main__":
    names = sys.argv[2:] or list(SCENES)
    if len(sys.argv) < 2 or any(n not in SCENES for n in names):
        sys.exit("usage: make_material_scenes.py OUT_DIR [SCENE...] (scenes: %s)" % ", ".join(SCENES))
    os.makedirs(sys.argv[1], exist_ok=True)
    for name in names:
        write(SCENES[name](), os.path.join(sys.argv[1], name + ".gltf"))
