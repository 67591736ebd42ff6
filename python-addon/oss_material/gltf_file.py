"""The binary glTF container (glTF 2.0, "Binary glTF Layout") that
oss_material.gltf reads back from Blender's exporter and writes again with
the thickness textures (KHR_materials_volume), and their 8-bit PNGs. bpy-free."""

import copy as copying
import json
import struct
import zlib

from .material import OssError

VOLUME = "KHR_materials_volume"  # the texture's extension; GLTFLoader: material.thicknessMap, .thickness


def chunks(data):
    """The JSON and BIN chunks of a GLB (glTF 2.0, section "Binary glTF Layout")."""
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise OssError("the exporter's .glb is not a glTF 2.0 binary")
    chunks, at = {}, 12
    while at < length:
        size, kind = struct.unpack_from("<I4s", data, at)
        chunks[kind] = data[at + 8:at + 8 + size]
        at += 8 + size
    return json.loads(chunks[b"JSON"]), chunks.get(b"BIN\x00")


def png_grey8(values):
    """An 8-bit greyscale PNG (no interlace, filter 0) of a (h, w) uint8 array, top row first."""
    h, w = values.shape
    raw = b"".join(b"\x00" + values[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def glb(doc, blob):
    """A GLB of a JSON document and its BIN chunk (each padded to 4 bytes)."""
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\x00" * (-len(blob) % 4)
    total = 12 + 8 + len(js) + 8 + len(blob)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(js), b"JSON") + js
            + struct.pack("<I4s", len(blob), b"BIN\x00") + blob)


def add_textures(data, textures):
    """The exporter's GLB `data` with each object's thickness texture added:
    textures is [(node name, PNG bytes, TEXCOORD index, thicknessFactor in
    the mesh's space)]; every primitive of that node's mesh gets a material
    (its own, a copy where another node's mesh shares it, or a new one
    without a material: glTF's default material and the extension) with
    KHR_materials_volume's thicknessTexture and thicknessFactor."""
    doc, blob = chunks(data)
    blob = bytearray(blob or b"")
    nodes = {n["name"]: n for n in doc.get("nodes", []) if "mesh" in n}
    users = {}  # material index -> the node names whose meshes use it
    for n in nodes.values():
        for prim in doc["meshes"][n["mesh"]]["primitives"]:
            if "material" in prim:
                users.setdefault(prim["material"], set()).add(n["name"])
    doc.setdefault("samplers", []).append({"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071})
    sampler = len(doc["samplers"]) - 1
    for name, png, tex_coord, factor in textures:
        node = nodes.get(name)
        if node is None:
            raise OssError(f"Blender's glTF exporter wrote no mesh node '{name}'")
        blob += b"\x00" * (-len(blob) % 4)
        doc.setdefault("bufferViews", []).append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(png)})
        blob += png
        doc.setdefault("images", []).append({"name": f"{name} thickness", "mimeType": "image/png",
                                             "bufferView": len(doc["bufferViews"]) - 1})
        doc.setdefault("textures", []).append({"sampler": sampler, "source": len(doc["images"]) - 1})
        volume = {"thicknessFactor": factor, "thicknessTexture": {"index": len(doc["textures"]) - 1}}
        if tex_coord:
            volume["thicknessTexture"]["texCoord"] = tex_coord
        mine = {}  # the mesh's material index (None: none) -> the index with the volume
        for prim in doc["meshes"][node["mesh"]]["primitives"]:
            if f"TEXCOORD_{tex_coord}" not in prim["attributes"]:
                raise OssError(f"Blender's glTF exporter wrote no TEXCOORD_{tex_coord} (the active UV map) on "
                               f"'{name}'")
            index = prim.get("material")
            if index not in mine:
                materials = doc.setdefault("materials", [])
                if index is not None and users[index] == {name}:
                    mine[index] = index  # this object's own material
                else:
                    materials.append({"name": f"{name} thickness"} if index is None
                                     else copying.deepcopy(materials[index]))
                    mine[index] = len(materials) - 1
                ext = materials[mine[index]].setdefault("extensions", {})
                ext[VOLUME] = {**ext.get(VOLUME, {}), **copying.deepcopy(volume)}
            prim["material"] = mine[index]
    if VOLUME not in doc.setdefault("extensionsUsed", []):
        doc["extensionsUsed"].append(VOLUME)
    if not doc.get("buffers"):
        doc["buffers"] = [{"byteLength": 0}]
    blob += b"\x00" * (-len(blob) % 4)
    doc["buffers"][0]["byteLength"] = len(blob)
    return glb(doc, bytes(blob))
