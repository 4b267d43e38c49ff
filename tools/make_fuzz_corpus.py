#!/usr/bin/env python3
"""The glTF fuzzer's seed corpus, and the malformed-file corpus of the loader's tests.

Writes into OUTDIR: valid scenes (a small textured scene as .gltf and .glb, and every bundled scene as
.glb) and structured mutations of the small one (offsets, counts, strides, indices, URIs, node graphs,
huge and non-finite numbers, wrong types), each a file of its own, plus manifest.json: for every
mutation, the JSON pointer that the loader's message must name ("" where the file has no element to
point at, e.g. bad JSON) or null where the file is legal and must load. The fuzzer starts from these
files; tests/gltf_test.cpp loads every one and checks the manifest."""
import base64
import copy
import json
import os
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.join(HERE, "..", "scenes")
BIG = 18446744073709551612  # 2^64 - 4: wraps any unchecked offset + length


def png_1x1(rgba):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    raw = b"\x00" + bytes(rgba)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def base_scene():
    """A textured floor quad, an emissive quad, a point light and a camera, in one buffer (.gltf)."""
    positions = [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1), (-0.2, 1.5, -0.2), (0.2, 1.5, -0.2),
                 (0.2, 1.5, 0.2), (-0.2, 1.5, 0.2)]
    normals = [(0, 1, 0)] * 4 + [(0, -1, 0)] * 4
    uvs = [(0, 0), (1, 0), (1, 1), (0, 1)] * 2
    indices = [0, 2, 1, 0, 3, 2, 0, 1, 2, 0, 2, 3]  # the floor, then the light (own POSITION accessor)
    blob = b"".join(struct.pack("<3f", *p) for p in positions)
    blob += b"".join(struct.pack("<3f", *n) for n in normals)
    blob += b"".join(struct.pack("<2f", *t) for t in uvs)
    blob += struct.pack("<12H", *indices)
    return {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [{"mesh": 0, "name": "floor"}, {"mesh": 1, "translation": [0, 0.1, 0]},
                  {"camera": 0, "translation": [0, 1, 3]},
                  {"translation": [0.5, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.01}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "color": [1, 0.9, 0.8], "intensity": 5}]}},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                    "material": 0}]},
                   {"primitives": [{"attributes": {"POSITION": 4}, "indices": 5, "material": 1}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1], "baseColorTexture": {"index": 0},
                                                "metallicFactor": 0}},
                      {"emissiveFactor": [1, 1, 1],
                       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}}],
        "textures": [{"source": 0}],
        "images": [{"uri": "data:image/png;base64," + base64.b64encode(png_1x1([200, 150, 100, 255])).decode()}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-0.2, 1.5, -0.2], "max": [0.2, 1.5, 0.2]},
            {"bufferView": 3, "byteOffset": 12, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 96},
                        {"buffer": 0, "byteOffset": 96, "byteLength": 96},
                        {"buffer": 0, "byteOffset": 192, "byteLength": 64},
                        {"buffer": 0, "byteOffset": 256, "byteLength": 24}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    }


def to_glb(doc):
    """The document as a .glb: buffer 0's data-URI content becomes the BIN chunk."""
    doc = copy.deepcopy(doc)
    uri = doc["buffers"][0].pop("uri")
    binary = base64.b64decode(uri.split(",", 1)[1])
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def setter(path, value):
    """A mutation that sets doc[path...] = value (path of keys and indices)."""
    def mutate(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return mutate


def deleter(path):
    def mutate(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]
    return mutate


def mutations():
    """(name, mutate(doc) or raw text, expected pointer or None for a legal file)."""
    m = [
        # offsets, lengths, counts, strides
        ("accessor-offset-wraps", setter(["accessors", 0, "byteOffset"], BIG), "/accessors/0"),
        ("view-offset-wraps", setter(["bufferViews", 0, "byteOffset"], BIG), "/bufferViews/0"),
        ("view-length-wraps", setter(["bufferViews", 0, "byteLength"], BIG), "/bufferViews/0"),
        ("accessor-count-wraps", setter(["accessors", 0, "count"], BIG), "/accessors/0"),
        ("accessor-count-huge", setter(["accessors", 3, "count"], 1 << 40), "/accessors/3"),
        ("accessor-overruns-view", setter(["accessors", 1, "count"], 9), "/accessors/1"),
        ("view-overruns-buffer", setter(["bufferViews", 3, "byteLength"], 4000), "/bufferViews/3"),
        ("buffer-shorter-than-declared", setter(["buffers", 0, "byteLength"], 100000), "/buffers/0"),
        ("stride-too-small", setter(["bufferViews", 0, "byteStride"], 4), "/bufferViews/0"),
        ("stride-too-large", setter(["bufferViews", 0, "byteStride"], 256), "/bufferViews/0"),
        ("stride-odd", setter(["bufferViews", 0, "byteStride"], 13), "/bufferViews/0"),
        ("accessor-negative-offset", setter(["accessors", 0, "byteOffset"], -4), "/accessors/0"),
        ("accessor-bad-component-type", setter(["accessors", 0, "componentType"], 5130), "/accessors/0"),
        ("accessor-bad-type", setter(["accessors", 0, "type"], "VEC7"), "/accessors/0"),
        ("accessor-count-missing", deleter(["accessors", 0, "count"]), "/accessors/0"),
        ("accessor-view-out-of-range", setter(["accessors", 0, "bufferView"], 99), "/accessors/0"),
        ("view-buffer-out-of-range", setter(["bufferViews", 0, "buffer"], 7), "/bufferViews/0"),
        ("position-is-vec2", setter(["accessors", 0, "type"], "VEC2"), "/meshes/0/primitives/0"),
        ("sparse-accessor", setter(["accessors", 0, "sparse"], {"count": 1, "indices": {"bufferView": 3, "componentType": 5123},
                                                               "values": {"bufferView": 0}}), None),
        # indices and references
        ("index-out-of-range", setter(["accessors", 3, "byteOffset"], 0), None),  # still inside: legal
        ("indices-float", setter(["accessors", 3, "componentType"], 5126), "/meshes/0/primitives/0/indices"),
        ("indices-accessor-out-of-range", setter(["meshes", 0, "primitives", 0, "indices"], 42), "/meshes/0/primitives/0/indices"),
        ("position-accessor-out-of-range", setter(["meshes", 0, "primitives", 0, "attributes", "POSITION"], 42),
         "/meshes/0/primitives/0/attributes/POSITION"),
        ("material-out-of-range", setter(["meshes", 0, "primitives", 0, "material"], 9), "/meshes/0/primitives/0/material"),
        ("mesh-out-of-range", setter(["nodes", 0, "mesh"], 9), "/nodes/0/mesh"),
        ("camera-out-of-range", setter(["nodes", 2, "camera"], 9), "/nodes/2/camera"),
        ("light-out-of-range", setter(["nodes", 3, "extensions", "KHR_lights_punctual", "light"], 9),
         "/nodes/3/extensions/KHR_lights_punctual/light"),
        ("texture-out-of-range", setter(["materials", 0, "pbrMetallicRoughness", "baseColorTexture", "index"], 5),
         "/materials/0/pbrMetallicRoughness/baseColorTexture"),
        ("texture-without-source", setter(["textures"], [{}]), None),
        ("image-source-out-of-range", setter(["textures", 0, "source"], 3), "/textures/0/source"),
        ("scene-out-of-range", setter(["scene"], 4), "/scene"),
        ("root-out-of-range", setter(["scenes", 0, "nodes"], [0, 77]), "/scenes/0/nodes/1"),
        # URIs
        ("buffer-uri-climbs-out", setter(["buffers", 0, "uri"], "../../etc/passwd"), "/buffers/0/uri"),
        ("buffer-uri-absolute", setter(["buffers", 0, "uri"], "/etc/passwd"), "/buffers/0/uri"),
        ("buffer-uri-percent-encoded", setter(["buffers", 0, "uri"], "%2e%2e/%2e%2e/etc/passwd"), "/buffers/0/uri"),
        ("buffer-uri-scheme", setter(["buffers", 0, "uri"], "http://example.invalid/x.bin"), "/buffers/0/uri"),
        ("buffer-uri-missing-file", setter(["buffers", 0, "uri"], "missing.bin"), "/buffers/0/uri"),
        ("buffer-data-uri-bad-base64", setter(["buffers", 0, "uri"], "data:application/octet-stream;base64,@@@@"), "/buffers/0"),
        ("image-uri-climbs-out", setter(["images", 0, "uri"], "../x.png"), "/images/0/uri"),
        ("image-data-not-png", setter(["images", 0, "uri"], "data:image/png;base64," + base64.b64encode(b"notapng").decode()),
         "/images/0"),
        # node graphs
        ("node-cycle", setter(["nodes", 0, "children"], [0]), "/nodes/0/children/0"),
        ("node-two-parents", lambda d: (d["nodes"][0].update(children=[1]), d["nodes"][2].update(children=[1]))[0],
         "/nodes/2/children/0"),
        ("root-is-child", setter(["nodes", 0, "children"], [3]), "/scenes/0/nodes/3"),
        ("child-out-of-range", setter(["nodes", 0, "children"], [55]), "/nodes/0/children/0"),
        ("child-negative", setter(["nodes", 0, "children"], [-1]), "/nodes/0/children/0"),
        ("children-a-string", setter(["nodes", 0, "children"], "buffer"), "/nodes/0/children"),
        ("children-an-object", setter(["nodes", 0, "children"], {"0": 1}), "/nodes/0/children"),
        # huge and non-finite numbers
        ("scale-overflows-float", setter(["nodes", 0, "scale"], [1e39, 1, 1]), "/nodes/0"),
        ("translation-beyond-limit", setter(["nodes", 0, "translation"], [1e31, 0, 0]), "/nodes/0"),
        ("camera-far-away", setter(["nodes", 2, "translation"], [0, 1e31, 0]), "/nodes/2"),
        ("light-far-away", setter(["nodes", 3, "translation"], [0, 1e31, 0]), "/nodes/3"),
        ("emissive-strength-huge", setter(["materials", 1, "extensions", "KHR_materials_emissive_strength", "emissiveStrength"], 3e38),
         "/materials/1/extensions/KHR_materials_emissive_strength/emissiveStrength"),
        ("light-intensity-huge", setter(["extensions", "KHR_lights_punctual", "lights", 0, "intensity"], 1e39),
         "/extensions/KHR_lights_punctual/lights/0/intensity"),
        ("light-intensity-negative", setter(["extensions", "KHR_lights_punctual", "lights", 0, "intensity"], -1),
         "/extensions/KHR_lights_punctual/lights/0/intensity"),
        ("base-color-beyond-double", "1e999", "/materials/0/pbrMetallicRoughness/baseColorFactor/0"),
        ("yfov-zero", setter(["cameras", 0, "perspective", "yfov"], 0), "/cameras/0/perspective/yfov"),
        ("camera-zero-scale", setter(["nodes", 2, "scale"], [0, 0, 0]), "/nodes/2"),
        ("matrix-not-16", setter(["nodes", 0, "matrix"], [1, 0, 0]), "/nodes/0"),
        ("rotation-zero-quaternion", setter(["nodes", 0, "rotation"], [0, 0, 0, 0]), "/nodes/0"),
        # wrong types and structure
        ("accessors-not-array", setter(["accessors"], {"a": 1}), "/accessors"),
        ("count-is-string", setter(["accessors", 0, "count"], "4"), "/accessors/0"),
        ("version-1", setter(["asset", "version"], "1.0"), "/asset/version"),
        ("asset-missing", deleter(["asset"]), "/asset/version"),
        ("required-extension", setter(["extensionsRequired"], ["KHR_texture_basisu"]), "/extensionsRequired/0"),
        # encodings: sparse accessors, quantized components, compressed streams that do not decode
        ("sparse-count-above-count", setter(["accessors", 0, "sparse"], {"count": 5, "indices": {"bufferView": 3, "componentType": 5123},
                                                                         "values": {"bufferView": 0}}), "/accessors/0/sparse/count"),
        ("sparse-values-overrun", setter(["accessors", 0, "sparse"], {"count": 3, "indices": {"bufferView": 3, "componentType": 5123},
                                                                      "values": {"bufferView": 3}}), "/accessors/0/sparse/values"),
        ("quantized-short-positions", setter(["accessors", 0, "componentType"], 5122), None),
        ("meshopt-garbage", setter(["bufferViews", 0, "extensions"], {"EXT_meshopt_compression": {
            "buffer": 0, "byteLength": 96, "byteStride": 12, "count": 8, "mode": "ATTRIBUTES"}}),
         "/bufferViews/0/extensions/EXT_meshopt_compression"),
        ("meshopt-mode-bad", setter(["bufferViews", 0, "extensions"], {"EXT_meshopt_compression": {
            "buffer": 0, "byteLength": 96, "byteStride": 12, "count": 8, "mode": "STRIPS"}}),
         "/bufferViews/0/extensions/EXT_meshopt_compression/mode"),
        ("meshopt-count-wraps", setter(["bufferViews", 0, "extensions"], {"EXT_meshopt_compression": {
            "buffer": 0, "byteLength": 96, "byteStride": 12, "count": BIG, "mode": "ATTRIBUTES"}}),
         "/bufferViews/0/extensions/EXT_meshopt_compression/count"),
        ("meshopt-count-beyond-stream", setter(["bufferViews", 0, "extensions"], {"EXT_meshopt_compression": {
            "buffer": 0, "byteLength": 96, "byteStride": 12, "count": 100000, "mode": "ATTRIBUTES"}}),
         "/bufferViews/0/extensions/EXT_meshopt_compression"),
        ("draco-garbage", setter(["meshes", 0, "primitives", 0, "extensions"], {"KHR_draco_mesh_compression": {
            "bufferView": 0, "attributes": {"POSITION": 0}}}), "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression"),
        ("draco-no-attributes", setter(["meshes", 0, "primitives", 0, "extensions"], {"KHR_draco_mesh_compression": {
            "bufferView": 0}}), "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression/attributes"),
        ("primitive-mode-points", setter(["meshes", 0, "primitives", 0, "mode"], 0), None),
        ("primitive-mode-bad", setter(["meshes", 0, "primitives", 0, "mode"], 9), "/meshes/0/primitives/0/mode"),
        ("no-scenes", lambda d: (d.pop("scenes"), d.pop("scene"))[0], None),
        ("no-nodes", lambda d: (d.pop("nodes"), d["scenes"][0].update(nodes=[]))[0], ""),
        ("not-json", "{\"asset\": {\"version\": \"2.0\"", ""),
        ("not-an-object", "[1, 2, 3]", ""),
    ]
    return m


def apply(doc, mutate):
    """The mutated document's text. A string mutation replaces the first number of the base color (or
    is the whole text when it does not look like a number)."""
    if isinstance(mutate, str):
        text = json.dumps(doc)
        if mutate[0].isdigit():
            return text.replace('"baseColorFactor": [0.8', '"baseColorFactor": [' + mutate, 1)
        return mutate
    doc = copy.deepcopy(doc)
    mutate(doc)
    return json.dumps(doc)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_fuzz_corpus.py OUTDIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    doc = base_scene()
    with open(os.path.join(out, "valid-small.gltf"), "w") as f:
        json.dump(doc, f)
    with open(os.path.join(out, "valid-small.glb"), "wb") as f:
        f.write(to_glb(doc))
    for name in sorted(os.listdir(SCENES)):
        if name.endswith(".gltf"):
            with open(os.path.join(SCENES, name)) as f:
                scene = json.load(f)
            if scene.get("buffers") and scene["buffers"][0].get("uri", "").startswith("data:"):
                with open(os.path.join(out, "valid-" + name[:-5] + ".glb"), "wb") as f:
                    f.write(to_glb(scene))
    manifest = {"valid-small.gltf": None, "valid-small.glb": None}
    for name, mutate, pointer in mutations():
        text = apply(doc, mutate)
        with open(os.path.join(out, name + ".gltf"), "w") as f:
            f.write(text)
        manifest[name + ".gltf"] = pointer
        if not isinstance(mutate, str):  # the same mutation in a .glb (binary chunk, other code paths)
            mutated = json.loads(text)
            if mutated.get("buffers") and str(mutated["buffers"][0].get("uri", "")).startswith("data:application"):
                with open(os.path.join(out, name + ".glb"), "wb") as f:
                    f.write(to_glb(mutated))
                manifest[name + ".glb"] = pointer
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1, sort_keys=True)
    print("%s: %d files" % (out, len(os.listdir(out))))


if __name__ == "__main__":
    main()
