"""Helpers for the scene scripts in tools/: quads and boxes as flat-shaded triangles, smooth curved walls,
written as one glTF 2.0 file with an embedded (data-URI) buffer. Units: metres, linear radiometric RGB."""
import base64
import json
import math
import os
import struct
import zlib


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


def cylinder_wall(radius, y0, y1, angle0_deg, angle1_deg, segments, center=(0.0, 0.0)):
    """The inside of a vertical cylinder's wall (faces and smooth normals pointing to the axis), from
    angle0 to angle1 about y (0 deg = +x, 90 deg = +z). Returns (positions, normals)."""
    positions, normals = [], []
    cx, cz = center
    for i in range(segments):
        a = [math.radians(angle0_deg + (angle1_deg - angle0_deg) * (i + k) / segments) for k in (0, 1)]
        p = [[cx + radius * math.cos(t), cz + radius * math.sin(t)] for t in a]
        n = [[-math.cos(t), 0.0, -math.sin(t)] for t in a]
        corners = [([p[0][0], y0, p[0][1]], n[0]), ([p[0][0], y1, p[0][1]], n[0]),
                   ([p[1][0], y1, p[1][1]], n[1]), ([p[1][0], y0, p[1][1]], n[1])]
        for k in (0, 1, 2, 0, 2, 3):
            positions.append(corners[k][0])
            normals.append(corners[k][1])
    return positions, normals


def disk(radius, y, segments, facing_up, center=(0.0, 0.0)):
    """A horizontal polygon of `segments` sides (a floor or a ceiling for cylinder_wall), facing up or down."""
    cx, cz = center
    tris = []
    for i in range(segments):
        a0, a1 = (2 * math.pi * (i + k) / segments for k in (0, 1))
        p0 = [cx + radius * math.cos(a0), y, cz + radius * math.sin(a0)]
        p1 = [cx + radius * math.cos(a1), y, cz + radius * math.sin(a1)]
        tris += [[cx, y, cz], p1, p0] if facing_up else [[cx, y, cz], p0, p1]
    return tris


def sphere(center, radius, rings=24, segments=48):
    """A UV sphere, wound counter-clockwise seen from outside, with smooth (radial) vertex normals:
    (positions, normals) for document()."""
    def point(ring, seg):
        theta, phi = math.pi * ring / rings, 2 * math.pi * seg / segments
        n = [math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi)]
        return [c + radius * k for c, k in zip(center, n)], n
    positions, normals = [], []
    for ring in range(rings):
        for seg in range(segments):
            a, b, c, d = point(ring, seg), point(ring + 1, seg), point(ring + 1, seg + 1), point(ring, seg + 1)
            # The poles' quads are triangles: their degenerate halves are left out.
            tris = ([[a, b, c]] if ring < rings - 1 else []) + ([[a, c, d]] if ring > 0 else [])
            for tri in tris:
                for position, normal in tri:
                    positions.append(position)
                    normals.append(normal)
    return positions, normals


def glass(name, roughness=0.0, ior=1.5, color=(1.0, 1.0, 1.0), thickness=None, attenuation=None):
    """KHR_materials_transmission glass: a thin sheet without a thickness, else a closed volume of index
    ior whose inside absorbs (attenuation: (colour, distance), KHR_materials_volume)."""
    ext = {"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": ior}}
    if thickness is not None:
        volume = {"thicknessFactor": thickness}
        if attenuation is not None:
            volume["attenuationColor"], volume["attenuationDistance"] = list(attenuation[0]), attenuation[1]
        ext["KHR_materials_volume"] = volume
    return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(color) + [1], "metallicFactor": 0.0,
                                                   "roughnessFactor": roughness},
            "extensions": ext}


def metal(name, color, roughness, anisotropy=0.0, rotation_rad=0.0):
    """Pure metal (no diffuse component), optionally brushed (KHR_materials_anisotropy)."""
    m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(color) + [1], "metallicFactor": 1.0,
                                                 "roughnessFactor": roughness}}
    if anisotropy > 0:
        m["extensions"] = {"KHR_materials_anisotropy": {"anisotropyStrength": anisotropy,
                                                        "anisotropyRotation": rotation_rad}}
    return m


def dielectric(name, color, roughness):
    """A glossy dielectric: Lambertian base under a GGX coat of the glTF default f0 = 0.04."""
    return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(color) + [1], "metallicFactor": 0.0,
                                                   "roughnessFactor": roughness}}


def look_rotation(direction, up=(0.0, 1.0, 0.0)):
    """The node rotation [x, y, z, w] that turns -Z (where glTF cameras and spot lights point) toward
    `direction`, keeping +Y as close to `up` as it can."""
    def normalize(v):
        length = math.sqrt(sum(x * x for x in v))
        return [x / length for x in v]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    z = normalize([-x for x in direction])  # the node's +Z axis points away from the view
    x = normalize(cross(up, z))
    y = cross(z, x)
    m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]  # columns: the rotated axes
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = 0.5 / math.sqrt(trace + 1.0)
        q = [(m[2][1] - m[1][2]) * s, (m[0][2] - m[2][0]) * s, (m[1][0] - m[0][1]) * s, 0.25 / s]
    else:
        i = max(range(3), key=lambda k: m[k][k])
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i][i] - m[j][j] - m[k][k])
        q = [0.0, 0.0, 0.0, (m[k][j] - m[j][k]) / s]
        q[i] = 0.25 * s
        q[j] = (m[j][i] + m[i][j]) / s
        q[k] = (m[k][i] + m[i][k]) / s
    return q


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


def png_data_uri(width, height, rgba):
    """An 8-bit RGBA PNG as a data URI; rgba: height rows (top first) of width (r, g, b, a) in [0, 255]."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    raw = b"".join(b"\x00" + bytes(c for texel in row for c in texel) for row in rgba)
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    return "data:image/png;base64," + base64.b64encode(png).decode()


def document(objects, materials, camera, lights=(), extensions_used=(), images=(), mag_filter=9729):
    """objects: [(name, material name, triangle positions[, vertex normals[, {attribute: values}]])]
    (normals None or left out: flat; the dict adds vertex attributes such as TEXCOORD_0, TEXCOORD_1);
    materials: {name: glTF material}, whose textures index `images` (data URIs, a texture each, with a
    repeating sampler magnified by mag_filter: 9729 linear, 9728 nearest);
    camera: {"translation": [...], "rotation": [x, y, z, w] (optional), "yfov": radians}, or a list of
    them (the first is the default view, the others are --camera 1, 2, ...), or None (no camera: framed);
    lights: [(KHR_lights_punctual light, translation[, rotation])] (a spot points along the node's -Z)."""
    material_index = {name: i for i, name in enumerate(materials)}
    blob = bytearray()
    accessors, views, meshes, nodes = [], [], [], []
    for name, material, positions, *more in objects:
        normals = more[0] if more and more[0] is not None else flat_normals(positions)
        attributes = {"POSITION": positions, "NORMAL": normals}
        attributes.update(more[1] if len(more) > 1 else {})
        indices = {}
        for kind, data in attributes.items():
            width = len(data[0])
            offset = len(blob)
            for v in data:
                blob += struct.pack("<%df" % width, *v)
            views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset})
            accessor = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(data),
                        "type": "VEC%d" % width}
            if kind == "POSITION":
                accessor["min"] = [min(v[k] for v in data) for k in range(3)]
                accessor["max"] = [max(v[k] for v in data) for k in range(3)]
            accessors.append(accessor)
            indices[kind] = len(accessors) - 1
        meshes.append({"name": name, "primitives": [{"attributes": indices, "material": material_index[material]}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})
    cameras = [] if camera is None else camera if isinstance(camera, list) else [camera]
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
    if not cameras:
        del doc["cameras"]
    if images:
        doc["images"] = [{"uri": uri} for uri in images]
        doc["samplers"] = [{"magFilter": mag_filter, "wrapS": 10497, "wrapT": 10497}]
        doc["textures"] = [{"source": i, "sampler": 0} for i in range(len(images))]
    if lights:
        doc["extensions"] = {"KHR_lights_punctual": {"lights": [light[0] for light in lights]}}
        for i, (_, translation, *rotation) in enumerate(lights):
            node = {"name": "light %d" % i, "translation": translation,
                    "extensions": {"KHR_lights_punctual": {"light": i}}}
            if rotation:
                node["rotation"] = rotation[0]
            nodes.append(node)
        used.add("KHR_lights_punctual")
    doc["extensionsUsed"] = sorted(used)
    return doc


def append_external_mesh(doc, bin_path, name, material, positions, indices):
    """Adds an indexed mesh (positions: array('f') of x y z, indices: array('I')) stored in bin_path beside
    the document (as buffer 1 onward), with a node of its own in the scene; material: its index."""
    with open(bin_path, "wb") as f:
        positions.tofile(f)
        indices.tofile(f)
    pos_bytes = len(positions) * 4
    doc["buffers"].append({"byteLength": pos_bytes + len(indices) * 4, "uri": os.path.basename(bin_path)})
    buffer = len(doc["buffers"]) - 1
    views, accessors = doc["bufferViews"], doc["accessors"]
    views += [{"buffer": buffer, "byteOffset": 0, "byteLength": pos_bytes},
              {"buffer": buffer, "byteOffset": pos_bytes, "byteLength": len(indices) * 4}]
    accessors += [{"bufferView": len(views) - 2, "componentType": 5126, "count": len(positions) // 3, "type": "VEC3",
                   "min": [min(positions[k::3]) for k in range(3)], "max": [max(positions[k::3]) for k in range(3)]},
                  {"bufferView": len(views) - 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"}]
    doc["meshes"].append({"name": name, "primitives": [{
        "attributes": {"POSITION": len(accessors) - 2}, "indices": len(accessors) - 1, "material": material}]})
    doc["nodes"].append({"name": name, "mesh": len(doc["meshes"]) - 1})
    doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)


def write(doc, path):
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
