"""Helpers for the scene scripts in tools/: quads and boxes as flat-shaded triangles, written as one
glTF 2.0 file with an embedded (data-URI) buffer. Units: metres, linear radiometric RGB."""
import base64
import json
import math
import struct


def quad(a, b, c, d):
    """Two counter-clockwise triangles (seen from the front) for corners a b c d in order."""
    return [a, b, c, a, c, d]


def box(center_x, center_z, half_x, half_z, height, angle_deg, base_y=0.0):
    """A box standing at base_y, turned about y by angle_deg, faces pointing out."""
    s, c = math.sin(math.radians(angle_deg)), math.cos(math.radians(angle_deg))

    def p(x, y, z):
        return [center_x + c * x + s * z, base_y + y, center_z - s * x + c * z]

    hx, hz, h = half_x, half_z, height
    v = {n: p(*xyz) for n, xyz in {
        "000": (-hx, 0, -hz), "100": (hx, 0, -hz), "110": (hx, h, -hz), "010": (-hx, h, -hz),
        "001": (-hx, 0, hz), "101": (hx, 0, hz), "111": (hx, h, hz), "011": (-hx, h, hz)}.items()}
    faces = [("001", "101", "111", "011"), ("100", "000", "010", "110"), ("101", "100", "110", "111"),
             ("000", "001", "011", "010"), ("011", "111", "110", "010"), ("000", "100", "101", "001")]
    tris = []
    for f in faces:
        tris += quad(*(v[k] for k in f))
    return tris


def room(lo, hi):
    """The inside of an axis-aligned room (faces pointing in): floor, ceiling and four walls by name."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    return {
        "floor": quad([x0, y0, z1], [x1, y0, z1], [x1, y0, z0], [x0, y0, z0]),
        "ceiling": quad([x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1]),
        "back wall": quad([x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0]),
        "front wall": quad([x1, y0, z1], [x0, y0, z1], [x0, y1, z1], [x1, y1, z1]),
        "left wall": quad([x0, y0, z1], [x0, y0, z0], [x0, y1, z0], [x0, y1, z1]),
        "right wall": quad([x1, y0, z0], [x1, y0, z1], [x1, y1, z1], [x1, y1, z0]),
    }


def lambert(name, albedo):
    """Pure Lambert: metallic 0 and KHR_materials_specular specularFactor 0."""
    return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(albedo) + [1], "metallicFactor": 0.0},
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}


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


def document(objects, materials, camera, lights=(), extensions_used=()):
    """objects: [(name, material name, triangle positions)]; materials: {name: glTF material};
    camera: {"translation": [...], "rotation": [x, y, z, w] (optional), "yfov": radians}, or a list of
    them (the first is the default view, the others are --camera 1, 2, ...);
    lights: [(KHR_lights_punctual light, translation)]."""
    material_index = {name: i for i, name in enumerate(materials)}
    blob = bytearray()
    accessors, views, meshes, nodes = [], [], [], []
    for name, material, positions in objects:
        for data, kind in ((positions, "POSITION"), (flat_normals(positions), "NORMAL")):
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
    cameras = camera if isinstance(camera, list) else [camera]
    for i, cam in enumerate(cameras):
        camera_node = {"name": "camera %d" % i, "camera": i, "translation": cam["translation"]}
        if "rotation" in cam:
            camera_node["rotation"] = cam["rotation"]
        nodes.append(camera_node)
    used = set(extensions_used)
    for m in materials.values():
        used.update(m.get("extensions", {}).keys())
    doc = {
        "asset": {"version": "2.0", "generator": "manylight tools/"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes) + len(lights)))}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": cam["yfov"], "znear": 0.01}} for cam in cameras],
        "meshes": meshes,
        "materials": list(materials.values()),
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }
    if lights:
        doc["extensions"] = {"KHR_lights_punctual": {"lights": [light for light, _ in lights]}}
        for i, (_, translation) in enumerate(lights):
            nodes.append({"name": "light %d" % i, "translation": translation,
                          "extensions": {"KHR_lights_punctual": {"light": i}}})
        used.add("KHR_lights_punctual")
    doc["extensionsUsed"] = sorted(used)
    return doc


def write(doc, path):
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
