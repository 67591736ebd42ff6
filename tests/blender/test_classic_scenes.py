"""The classic scenes (scenes/classic.py: bunny, dragon, head) inside Blender:
their size, lights, world, object mask, back-lit frames and regions, the
tables of oss_compare.job that repeat them, and the worker's path to them.

  blender -b --factory-startup --python-use-system-env --python-exit-code 1 \\
      --python run_pytest.py -- -q tests/blender/test_classic_scenes.py

Tolerances: the size is scaled on the evaluated mesh, so it holds to float32
rounding of the vertices (1e-5 relative; 1e-4 stated); the mask's fraction
of the frame lies in the range the framing (FILL 0.85 of the larger extent)
gives these shapes at 64x36, measured 0.18 (bunny) to 0.29 (dragon)."""

import math
import os
import re
import sys

import bpy
import numpy as np
import pytest

import scene_util as su  # noqa: F401  (the add-on on sys.path)

SCENES_DIR = os.path.join(su.ROOT, "scenes")
if SCENES_DIR not in sys.path:
    sys.path.insert(0, SCENES_DIR)

import classic  # noqa: E402
import classic_meshes  # noqa: E402

NAMES = sorted(classic.SPECS)
SIZE_REL = 1e-4
THIN = {"bunny": "ears", "dragon": "head", "head": "ears"}  # the regions the back light stands behind
MAX_BACK_ANGLE = 20.0  # degrees at the camera between a thin part and the back light


def _need(name):
    path = classic_meshes.path(classic.SPECS[name].mesh)
    if not os.path.isfile(path):
        pytest.skip(f"{path} is missing: make deps runs 'npm ci' in web/")


_built = {}


@pytest.fixture(scope="module", params=NAMES)
def scene_name(request):
    """The scene's name; module scope, so that pytest runs each scene's tests
    together and `built` builds each scene once (a dragon is 3 s)."""
    return request.param


@pytest.fixture
def built(scene_name):
    """(name, classic.build(name)), built once while no other test replaced
    the file (the worker's tests below load scenes of their own)."""
    name = scene_name
    _need(name)
    objs = _built.get(name)
    try:
        alive = objs is not None and objs["scene"] == bpy.context.scene and objs["meshes"][0].name
    except ReferenceError:  # freed by a later read_factory_settings
        alive = False
    if not alive:
        _built.clear()
        _built[name] = classic.build(name, resolution=(64, 36))
    return name, _built[name]


def _evaluated(obj):
    return classic._evaluated_vertices(obj) @ np.array(obj.matrix_world)[:3, :3].T + np.array(obj.matrix_world)[:3, 3]


def _world(objs, frame):
    objs["scene"].frame_set(frame)
    return {k: np.array(objs[k].matrix_world.translation) for k in ("light", "camera", "rim", "back")}


def test_size(built):
    name, objs = built
    spec = classic.SPECS[name]
    v = _evaluated(objs["meshes"][0])
    lo, hi = v.min(axis=0), v.max(axis=0)
    what, metres = spec.size
    if what == "height":
        got = hi[2] - lo[2]
    elif what == "length":
        got = hi[0] - lo[0]
    else:  # the head: chin (spec.chin_z in package units) to crown
        scale, offset = _scale_offset(name, objs)
        got = hi[2] - (scale * spec.chin_z + offset[2])
        assert 0.45 < hi[2] - lo[2] < 0.52  # the whole bust with its pedestal: 0.486 m
    assert got == pytest.approx(metres, rel=SIZE_REL)
    assert abs(lo[2]) < 1e-6 and abs(lo[0] + hi[0]) < 1e-6 and abs(lo[1] + hi[1]) < 1e-6  # on z = 0, centred
    assert objs["meshes"][0].matrix_world == objs["meshes"][0].matrix_world.Identity(4)


def _scale_offset(name, objs):
    """The package-to-scene map of the built mesh, from two of its vertices."""
    src, _ = classic_meshes.read(classic.SPECS[name].mesh)
    src = np.stack([src[:, 0], -src[:, 2], src[:, 1]], axis=1)
    co = np.empty(3 * len(objs["meshes"][0].data.vertices))
    objs["meshes"][0].data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    i, j = int(np.argmin(src[:, 2])), int(np.argmax(src[:, 2]))
    scale = (co[j, 2] - co[i, 2]) / (src[j, 2] - src[i, 2])
    return scale, co[i] - scale * src[i]


def test_closed_manifolds_as_rendered(built):
    # The evaluated mesh (after the bunny's subdivision) as the renderer gets
    # it: every edge of exactly two faces for the bunny and the dragon
    # (remeshed closed, classic_meshes); the head closed, with at most the
    # 24 non-manifold edges its hole caps leave (test_classic_meshes).
    name, objs = built
    obj = objs["meshes"][0]
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = ev.to_mesh()
    try:
        mesh.calc_loop_triangles()
        tri = np.empty(3 * len(mesh.loop_triangles), dtype=np.int64)
        mesh.loop_triangles.foreach_get("vertices", tri)
    finally:
        ev.to_mesh_clear()
    t = tri.reshape(-1, 3)
    key = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    counts = np.unique(key, axis=0, return_counts=True)[1]
    if name == "head":
        assert (counts >= 2).all() and (counts > 2).sum() <= 24
    else:
        assert (counts == 2).all(), f"{name}: edges of {sorted(set(counts.tolist()))} triangles"


def test_smooth_shading(built):
    _, objs = built
    mesh = objs["meshes"][0].data
    smooth = np.empty(len(mesh.polygons), dtype=bool)
    mesh.polygons.foreach_get("use_smooth", smooth)
    assert smooth.all()


def test_lights(built):
    name, objs = built
    scene = objs["scene"]
    lights = sorted(o.name for o in scene.objects if o.type == "LIGHT")
    assert lights == ["Back", "Key", "Rim"]
    assert all(o.data.type == "POINT" for o in scene.objects if o.type == "LIGHT")
    key = objs["light"]
    assert key.name == "Key"
    # 1 W/m^2 at the orbit's radius: P = 4 pi R^2 (classic._power, the character's convention).
    R = objs["light_radius"]
    assert key.data.energy == pytest.approx(4.0 * math.pi * R * R, rel=1e-6)
    pos = _world(objs, 1)
    assert np.linalg.norm(pos["light"] - np.array(objs["pivot"])) == pytest.approx(R, rel=1e-5)
    # Each light's radius a tenth of its distance to what it lights (classic.LIGHT_SIZE): the
    # key's orbit, the rim's from the pivot, the back light's from the thin parts.
    assert key.data.shadow_soft_size == pytest.approx(0.1 * R, rel=1e-6)
    rim = np.linalg.norm(pos["rim"] - np.array(objs["pivot"]))
    assert objs["rim"].data.shadow_soft_size == pytest.approx(0.1 * rim, rel=1e-5)
    spec = classic.SPECS[name]
    assert objs["back"].data.shadow_soft_size == pytest.approx(0.1 * math.hypot(spec.back[0], spec.back[2]), rel=1e-5)


def test_the_back_light_stands_behind_the_thin_parts(built):
    name, objs = built
    scene = objs["scene"]
    pos = _world(objs, 1)
    cam, back = pos["camera"], pos["back"]
    depsgraph = bpy.context.evaluated_depsgraph_get()
    thin = [(c, r) for n, c, r in objs["regions"] if n == THIN[name]]
    assert thin
    for centre, radius in thin:
        c = np.array(centre)
        view = (c - cam) / np.linalg.norm(c - cam)
        assert np.dot(back - c, view) > 0.0  # beyond the thin part along the camera's ray
        to_back = (back - cam) / np.linalg.norm(back - cam)
        angle = math.degrees(math.acos(min(1.0, float(np.dot(view, to_back)))))
        assert angle < MAX_BACK_ANGLE, f"{name}: the back light is {angle:.1f} degrees off the {THIN[name]}"
        # And it reaches them: the first surface from the back light towards
        # the region's centre lies inside the region.
        d = c - back
        hit, location, *_ = scene.ray_cast(depsgraph, tuple(back), tuple(d / np.linalg.norm(d)))
        assert hit and np.linalg.norm(np.array(location) - c) <= radius, f"{name}: the back light is blocked"


def test_the_world_is_grey(built):
    _, objs = built
    world = objs["scene"].world
    colour = tuple(world.color)
    assert colour[0] == colour[1] == colour[2] and 0.04 <= colour[0] <= 0.2
    if world.node_tree is not None:  # where a new world has nodes, its Background is what renders
        bg = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
        assert tuple(bg.inputs["Color"].default_value)[:3] == pytest.approx(colour)
    r = objs["scene"].render
    assert r.film_transparent and objs["scene"].view_settings.view_transform == "Standard"
    assert objs["scene"].view_settings.look == "None"


def test_the_object_mask(built, tmp_path):
    # A tiny EEVEE render: alpha 1 on the object, 0 at the frame's corners.
    import OpenImageIO as oiio
    name, objs = built
    scene = objs["scene"]
    scene.render.engine = su.compat.EEVEE
    scene.eevee.taa_render_samples = 1
    su.compat.eevee_uniform_world_probe(scene)
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    scene.frame_set(1)
    path = str(tmp_path / f"{name}.png")
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    alpha = oiio.ImageBuf(path).get_pixels(oiio.FLOAT)[:, :, 3]
    assert alpha.shape == (36, 64)
    inside = float((alpha > 0.5).mean())
    print(f"{name}: mask fraction {inside:.3f}")
    assert 0.12 < inside < 0.5, f"{name}: the object covers {inside:.2f} of the frame"
    assert alpha[0, 0] == alpha[0, -1] == alpha[-1, 0] == alpha[-1, -1] == 0.0
    rows, cols = np.nonzero(alpha > 0.5)
    # Centred: the mask's bounding box leaves a margin on every side but the head's bottom (the bust's cut).
    assert cols.min() > 0 and cols.max() < 63 and rows.min() > 0
    if name != "head":
        assert rows.max() < 35


def test_the_back_lit_frames(built):
    # Back-lit: the key light behind the object seen from the camera (the
    # angle at the pivot between them over 90 degrees), as documented in
    # scenes/README.md and by classic.backlit_frames.
    name, objs = built
    frames = objs["scene"].frame_end
    pivot = np.array(objs["pivot"])
    lit = []
    for f in range(1, frames + 1):
        pos = _world(objs, f)
        if np.dot(pos["light"] - pivot, pos["camera"] - pivot) < 0.0:
            lit.append(f)
    assert lit == objs["backlit"]
    assert 1 not in lit and 46 in lit  # frame 1 front-lit; the key right behind at frame 46
    readme = open(os.path.join(SCENES_DIR, "README.md"), encoding="utf-8").read()
    m = re.search(rf"^- `{name}` .*?back-lit\sframes\s+(\d+)-(\d+)", readme, re.S | re.M)  # its paragraph
    assert m, f"scenes/README.md states no back-lit frames of '{name}'"
    assert (int(m.group(1)), int(m.group(2))) == (lit[0], lit[-1]) and lit == list(range(lit[0], lit[-1] + 1))


def test_the_regions_hold_the_mesh(built):
    name, objs = built
    v = _evaluated(objs["meshes"][0])
    for region, centre, radius in objs["regions"]:
        inside = (np.linalg.norm(v - np.array(centre), axis=1) <= radius).sum()
        assert inside > 20, f"{name}: the region '{region}' holds {inside} vertices"


def test_the_job_tables_agree(built):
    import oss
    from oss_compare import job
    name, objs = built
    assert job.SCENES[name] == classic.FRAMES == objs["scene"].frame_end
    assert job.SCENE_PRESETS[name] == objs["preset"] == job.scene_preset(name)
    assert objs["preset"] in [p["name"] for p in oss.presets()]
    assert name in job.CLASSIC_SCENES and set(job.CLASSIC_SCENES) == set(classic.SPECS)


def test_the_character_presets_agree():
    import character
    from oss_compare import job
    assert job.SCENE_PRESETS["character"] == character.VARIANTS["skin"]
    assert job.SCENE_PRESETS["character-white"] == character.VARIANTS["white"]


def test_the_worker_loads_a_classic_scene():
    from oss_compare import worker
    import character
    _need("bunny")
    objs = worker._load_scene({"scene": "bunny", "resolution": [64, 36], "camera": "full", "frames": [1]}, character)
    scene = objs["scene"]
    assert scene.unit_settings.system == "METRIC" and scene.unit_settings.scale_length == 1.0
    spheres, obj, rest = worker._regions(scene, objs, character)
    assert [n for n, _, _ in spheres] == ["ears", "ears"] and obj is objs["meshes"][0]
    assert rest == obj.matrix_world


def test_a_missing_mesh_package_is_a_scene_error(tmp_path, monkeypatch):
    from oss_compare import worker
    import character
    monkeypatch.setenv("OSS_NODE_MODULES", str(tmp_path))
    with pytest.raises(worker.SceneError) as exc:
        worker._load_scene({"scene": "dragon", "resolution": [64, 36], "camera": "full", "frames": [1]}, character)
    msg = str(exc.value)
    assert msg.startswith("scene 'dragon': ") and "dragon_vrip_res3.ply.gz" in msg and "make deps" in msg
    assert "\n" not in msg
