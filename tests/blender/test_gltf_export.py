"""The add-on's glTF export with the thickness bake (oss_material.gltf, issue
23 part 2) inside Blender: the scene is left as it was (names, selection,
active object, no temporary data), a subdivided mesh is exported at its
render level with the bake its transfer modifier carries, the operator
writes the file, and the errors: a path that is not .glb, a mesh without a
bake, a folder that does not exist (OSError, nothing written); texture=True:
one KHR_materials_volume thickness texture per object (a shared material
copied), the scene as it was, the operator's options, and its errors (a mesh
without a UV map, a bad size or maximum; nothing written). The values
against analytic thickness and the browser: tests/web/test_gltf_thickness.py."""

import json
import struct

import bpy
import numpy as np
import pytest

import scene_util as su


@pytest.fixture
def gltf():
    su.empty_scene()
    su.use_addon()
    from oss_material import gltf
    return gltf


def _sphere(name, segments=24, rings=12):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=segments, ring_count=rings, radius=0.1)
    obj = bpy.context.object
    obj.name = name
    return obj


def _glb(path):
    with open(path, "rb") as f:
        data = f.read()
    size = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + size])
    blob = data[20 + size + 8:]
    return doc, blob


def _thickness(doc, blob, node_name):
    node = next(n for n in doc["nodes"] if n["name"] == node_name)
    prim = doc["meshes"][node["mesh"]]["primitives"][0]
    acc = doc["accessors"][prim["attributes"]["_THICKNESS"]]
    view = doc["bufferViews"][acc["bufferView"]]
    assert (acc["type"], acc["componentType"]) == ("SCALAR", 5126)
    return np.frombuffer(blob, np.float32, acc["count"], view.get("byteOffset", 0) + acc.get("byteOffset", 0))


def _state():
    layer = bpy.context.view_layer
    return (sorted(o.name for o in bpy.data.objects), sorted(m.name for m in bpy.data.meshes),
            sorted(o.name for o in layer.objects if o.select_get()), layer.objects.active.name)


def test_export_leaves_the_scene_as_it_was(gltf, tmp_path):
    a, b = _sphere("A"), _sphere("B")
    b.location.x = 0.5
    su.select(b)
    gltf.export_gltf([a], str(tmp_path / "a.glb"))  # bakes A first
    before = _state()
    written = gltf.export_gltf([a, b], str(tmp_path / "ab.glb"))
    assert written == [str(tmp_path / "ab.glb")]
    assert _state() == before
    doc, blob = _glb(written[0])
    assert sorted(n["name"] for n in doc["nodes"]) == ["A", "B"]
    assert sorted(m["name"] for m in doc["meshes"]) == sorted([a.data.name, b.data.name])
    t = _thickness(doc, blob, "B")
    assert np.all(np.abs(t / 0.2 - 1.0) < 0.05), (t.min(), t.max())


def test_a_subdivided_mesh_is_exported_at_its_render_level(gltf, tmp_path):
    obj = _sphere("Sub", segments=12, rings=6)
    mod = obj.modifiers.new("Subdivision", "SUBSURF")
    mod.levels, mod.render_levels = 0, 2
    gltf.export_gltf([obj], str(tmp_path / "sub.glb"))
    assert (mod.levels, mod.render_levels) == (0, 2)
    assert obj.modifiers[-1].type == "NODES"  # the bake's transfer carries the values
    doc, blob = _glb(str(tmp_path / "sub.glb"))
    positions = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    assert positions["count"] > 4 * len(obj.data.vertices)
    t = _thickness(doc, blob, "Sub")
    assert np.all(t > 0.1) and np.all(t < 0.21), (t.min(), t.max())


def test_the_operator_exports_the_selected_meshes(gltf, tmp_path):
    import oss_material
    obj = _sphere("Op")
    oss_material.register()
    try:
        su.select(obj)
        path = str(tmp_path / "op.glb")
        assert bpy.ops.oss.export_gltf(filepath=path, rays=8) == {"FINISHED"}
        doc, blob = _glb(path)
        assert len(_thickness(doc, blob, "Op")) > 0
    finally:
        oss_material.unregister()


def test_errors(gltf, tmp_path):
    from oss_material.material import OssError
    obj = _sphere("E")
    with pytest.raises(OssError, match=r"expected a path ending in \.glb"):
        gltf.export_gltf([obj], str(tmp_path / "e.gltf"))
    with pytest.raises(OssError, match="has no thickness bake 'OSS Thickness'"):
        gltf.export_gltf([obj], str(tmp_path / "e.glb"), bake=False)
    with pytest.raises(OSError):
        gltf.export_gltf([obj], str(tmp_path / "no" / "such" / "e.glb"))
    assert list(tmp_path.iterdir()) == []
    assert sorted(o.name for o in bpy.data.objects) == ["E"] and len(bpy.data.meshes) == 1


def _volumes(doc, blob, node_name):
    """The KHR_materials_volume of each primitive of node `node_name`, and its texture's PNG."""
    node = next(n for n in doc["nodes"] if n["name"] == node_name)
    out = []
    for prim in doc["meshes"][node["mesh"]]["primitives"]:
        volume = doc["materials"][prim["material"]]["extensions"]["KHR_materials_volume"]
        image = doc["images"][doc["textures"][volume["thicknessTexture"]["index"]]["source"]]
        view = doc["bufferViews"][image["bufferView"]]
        out.append((prim["material"], volume, blob[view["byteOffset"]:view["byteOffset"] + view["byteLength"]]))
    return out


def test_the_texture_option_writes_one_volume_texture_per_object(gltf, tmp_path):
    import oss_material
    a, b = _sphere("TA"), _sphere("TB")
    b.location.x = 0.5
    shared = bpy.data.materials.new("Shared")
    for obj in (a, b):
        obj.data.materials.append(shared)
    su.select(a)
    gltf.export_gltf([a, b], str(tmp_path / "first.glb"), rays=8)  # bakes
    before = _state()
    counts = (len(bpy.data.images), len(bpy.data.materials), len(bpy.data.meshes), len(bpy.data.objects))
    written = gltf.export_gltf([a, b], str(tmp_path / "tex.glb"), bake=False, texture=True, texture_size=64)
    assert _state() == before
    assert (len(bpy.data.images), len(bpy.data.materials), len(bpy.data.meshes), len(bpy.data.objects)) == counts
    doc, blob = _glb(written[0])
    assert "KHR_materials_volume" in doc["extensionsUsed"]
    (ma, va, pa), = _volumes(doc, blob, "TA")
    (mb, vb, pb), = _volumes(doc, blob, "TB")
    # The shared material is copied: each object has its own texture.
    assert ma != mb and va["thicknessTexture"]["index"] != vb["thicknessTexture"]["index"]
    assert doc["materials"][ma]["name"] == doc["materials"][mb]["name"] == "Shared"
    assert pa[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", pa[16:24]) == (64, 64)
    t = _thickness(doc, blob, "TA")
    assert va["thicknessFactor"] == pytest.approx(float(t.max()), rel=1e-6)
    oss_material.register()
    try:
        su.select(a)
        path = str(tmp_path / "op.glb")
        assert bpy.ops.oss.export_gltf(filepath=path, bake=False, texture=True, texture_size=32,
                                       texture_max=0.1) == {"FINISHED"}
        doc, blob = _glb(path)
        (_m, volume, png), = _volumes(doc, blob, "TA")
        assert volume["thicknessFactor"] == pytest.approx(0.1) and struct.unpack(">II", png[16:24]) == (32, 32)
    finally:
        oss_material.unregister()


def test_texture_errors(gltf, tmp_path):
    from oss_material.material import OssError
    obj = _sphere("NoUV")
    obj.data.uv_layers.remove(obj.data.uv_layers[0])
    with pytest.raises(OssError, match=r"^'NoUV' has no UV map: texture=True writes the thickness as a texture "
                                       r"over the mesh's active UV map"):
        gltf.export_gltf([obj], str(tmp_path / "e.glb"), texture=True)
    gltf.export_gltf([obj], str(tmp_path / "attribute.glb"))  # without the texture: no UV map needed
    for size in (2, 513.0):
        with pytest.raises(OssError, match=r"texture_size"):
            gltf.export_gltf([obj], str(tmp_path / "e.glb"), texture=True, texture_size=size)
    with pytest.raises(OssError, match=r"texture_max"):
        gltf.export_gltf([obj], str(tmp_path / "e.glb"), texture=True, texture_max=0.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["attribute.glb"]
    assert sorted(o.name for o in bpy.data.objects) == ["NoUV"] and len(bpy.data.images) == 0
