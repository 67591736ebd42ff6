"""The comparison's reference (oss_compare.row_materials: Materials._groundtruth, its
shadow-ray boundary _fresnel_shadows, and _configure's reference settings) on
this Blender's Cycles, checked against what it approximates:

- settings: no clamp, no adaptive sampling, no Filter Glossy, and the
  worker refuses to render a reference with any of them set;
- lossless: with the volume's absorption taken out, a dielectric sphere of
  scattering medium in a white furnace returns the furnace's radiance (the
  factory Filter Glossy roughens the boundary after the first scatter and
  returned 0.68 of it on 3.4, 0.72 on 5.2);
- lit once: the key light reaches the medium by the boundary's shadow rays
  only; without them only the boundary's reflection of the light is left;
- (a) on a sphere lit by a sphere light, with an index-matched boundary (eta
  1), the reference equals plain path tracing of the same medium (the light
  visible after transmission, no shadow-ray boundary, no clamp);
- (c) the same with eta 1.3: the reference ignores the bending of the light
  at its entry; the test measures what that costs and bounds it;
- (b) a 1 cm slab under a distant light (a sun at normal incidence): its
  total diffuse reflectance and transmittance, integrated over the
  hemisphere by an equirectangular camera beside each face, are within 2% of
  Prahl's adding-doubling solution of the same slab (iadpython; Prahl, van
  Gemert and Welch 1993, "Determining the optical properties of turbid media
  by using the adding-doubling method", Appl. Opt. 32(4)).

Each comparison's tolerance is 3 sigma of the region means over independent
seeds (the error of the mean: the seeds' standard deviation / sqrt(count)),
and each test also requires that noise to be small enough to see the error
it guards against. Images are read from distinct file names: OpenImageIO
caches a file's pixels by name.
"""

import math
import os
import sys

import bpy
import numpy as np
import pytest

import scene_util as su
from oss_compare import row_materials, worker

RES, SPP = 32, 32


def _read(path):
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(path)
    return np.asarray(buf.get_pixels(oiio.FLOAT))


SPHERE_MM_PER_UNIT = 2.0


def sphere_optics(eta):
    """The medium of the sphere tests at `eta`: sigma_s 2, sigma_a 0.5 per mm
    (4 and 1 per unit at 2 mm per unit)."""
    import oss
    return oss.Material(sigma_a=(0.5,) * 3, sigma_s=(2.0,) * 3, eta=eta)


def _sphere_scene(world, eta=None, power=100.0):
    """The test sphere: radius 1, Skin1's medium at 2 mm per unit (or, with
    eta, sphere_optics(eta)), a sphere light of radius 0.3 at distance 3."""
    import oss
    scene = su.empty_scene()
    worker.compat = su.compat
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    sphere = bpy.context.object
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(cam)
    cam.location, cam.rotation_euler = (0.0, -4.0, 0.0), (np.pi / 2, 0.0, 0.0)
    scene.camera = cam
    light = bpy.data.lights.new("key", "POINT")
    light.energy, light.shadow_soft_size = (0.0 if world else power), 0.3
    key = bpy.data.objects.new("key", light)
    scene.collection.objects.link(key)
    key.location = (2.0, -2.0, 1.5)
    scene.world = su.compat.new_world("world", (world, world, world))
    scene.render.resolution_x = scene.render.resolution_y = RES
    scene.render.resolution_percentage = 100
    su.compat.set_exr(scene.render.image_settings)
    mats = row_materials.Materials(oss, "skin1", key, SPHERE_MM_PER_UNIT, 0.3, texture=None)
    if eta is not None:
        mats.optics = sphere_optics(eta)
    mat = mats.get("groundtruth")
    sphere.data.materials.append(mat)
    worker._configure(scene, su.compat.CYCLES, "groundtruth", {"groundtruth_samples": SPP, "samples": 1})
    scene.cycles.seed = 1
    return scene, mat


def _mean(scene, path):
    worker._render(scene, path)
    px = _read(path)[..., :3]
    return px, float(px.mean())


def _seeds(scene, folder, name, seeds, measure):
    """measure(pixels) of `seeds` renders with seeds 1..n: (n, ...) array."""
    out = []
    for seed in range(1, seeds + 1):
        scene.cycles.seed = seed
        path = os.path.join(folder, f"{name}-{seed}.exr")
        worker._render(scene, path)
        out.append(measure(_read(path)))
    return np.asarray(out, dtype=np.float64)


def _mean_and_error(values):
    """(mean, standard error of the mean) over axis 0."""
    return values.mean(axis=0), values.std(axis=0, ddof=1) / math.sqrt(len(values))


def _graph(mat):
    """A material's node graph as data: each node's type and unlinked input
    values, and each link, by node name and socket identifier."""
    def value(socket):
        v = getattr(socket, "default_value", None)
        return tuple(round(x, 6) for x in v) if hasattr(v, "__len__") else v
    nodes = sorted((n.name, n.bl_idname, tuple((s.identifier, value(s)) for s in n.inputs if not s.is_linked))
                   for n in mat.node_tree.nodes)
    links = sorted((l.from_node.name, l.from_socket.identifier, l.to_node.name, l.to_socket.identifier)
                   for l in mat.node_tree.links)
    return nodes, links


def test_the_plain_reference_is_plain_path_tracing(tmp_path):
    """The reference method "plain" (--reference plain) is the shadow-ray
    reference turned into plain path tracing (worker.plain_path_tracing, the
    (a) and (c) checks' plain path tracing): the same node graph, the lights
    visible after transmission, and the same image within its noise; and
    not the shadow-ray one."""
    import oss
    scene, mat = _sphere_scene(world=0.0, eta=1.3)
    sphere = next(o for o in scene.objects if o.type == "MESH")
    key = next(o for o in scene.objects if o.type == "LIGHT")
    path = lambda name: os.path.join(str(tmp_path), name + ".exr")  # noqa: E731
    worker._render(scene, path("shadow-rays"))
    shadow_graph = _graph(mat)
    worker.plain_path_tracing(scene, mat)
    converted_graph = _graph(mat)
    worker._render(scene, path("converted"))
    mats = row_materials.Materials(oss, "skin1", key, SPHERE_MM_PER_UNIT, 0.3, texture=None, reference="plain")
    mats.optics = sphere_optics(1.3)
    plain_mat = mats.get("groundtruth")
    sphere.data.materials[0] = plain_mat
    su.compat.set_lights_visible_to_transmission(scene, False)  # _configure must set it
    worker._configure(scene, su.compat.CYCLES, "groundtruth",
                      {"groundtruth_samples": SPP, "samples": 1, "reference": "plain"})
    assert key.visible_transmission
    assert _graph(plain_mat) == converted_graph != shadow_graph
    worker._render(scene, path("plain"))
    shadow_rays, converted, plain = (_read(path(n))[..., :3] for n in ("shadow-rays", "converted", "plain"))
    # The graph and the lights above are what makes the method; the image is
    # the same seed for seed here (bit for bit on this machine), but a CI run
    # once found the two apart, so the pixels are held to the same light
    # only: a plain render that lost its light (the lights hidden from
    # transmission) is the boundary's reflection alone, 0.061 of it here.
    difference = float(np.abs(plain - converted).mean() / plain.mean())
    ratio = float(plain.mean() / converted.mean())
    print(f"plain against converted: mean |difference| / mean {difference:.2e}, ratio of means {ratio:.4f}")
    assert abs(ratio - 1.0) < 0.1
    assert abs(plain.mean() / shadow_rays.mean() - 1.0) > 1e-3  # the two methods differ (noise, bias)


def test_the_reference_renders_with_no_clamp_and_refuses_one():
    scene, _ = _sphere_scene(world=0.0)
    c = scene.cycles
    assert (c.sample_clamp_direct, c.sample_clamp_indirect) == (0.0, 0.0)
    assert not c.use_adaptive_sampling and c.blur_glossy == 0.0
    assert worker.reference_problems(scene) == []
    for name in ("sample_clamp_direct", "sample_clamp_indirect"):
        setattr(c, name, 10.0)
        problems = worker.reference_problems(scene)
        assert len(problems) == 1 and problems[0].startswith(f"{name} is 10.0, expected 0")
        with pytest.raises(RuntimeError, match=name):
            worker._render_groundtruth(scene, os.path.join(bpy.app.tempdir, "refused.exr"), 2)
        setattr(c, name, 0.0)


def test_the_medium_without_absorption_is_lossless_in_a_white_furnace(tmp_path):
    scene, mat = _sphere_scene(world=0.5)
    absorb = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeVolumeAbsorption")
    absorb.inputs["Density"].default_value = 0.0
    px, _ = _mean(scene, str(tmp_path / "furnace.exr"))
    inside = px[RES // 2 - 6:RES // 2 + 6, RES // 2 - 6:RES // 2 + 6]  # the sphere's middle, 12x12 pixels
    mean = float(inside.mean())
    print(f"furnace: the sphere's middle {mean:.5f} (pixels {inside.min():.4f} to {inside.max():.4f}), background 0.5")
    assert abs(mean - 0.5) < 0.01


def test_the_key_light_lights_the_medium_by_the_shadow_rays_only(tmp_path):
    scene, mat = _sphere_scene(world=0.0)
    _, full = _mean(scene, str(tmp_path / "reference.exr"))
    transparent = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfTransparent")
    for link in list(transparent.inputs["Color"].links):
        mat.node_tree.links.remove(link)
    transparent.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    _, reflection = _mean(scene, str(tmp_path / "reflection.exr"))
    print(f"reference mean {full:.5f}; without its shadow rays {reflection:.5f} ({reflection / full:.3f})")
    assert full > 1e-3
    assert reflection < 0.2 * full


def _sphere_regions(px):
    """Region means of a sphere image: the whole frame, its half towards the
    light (the light is at +x: the image's right half) and the far half."""
    rgb = px[..., :3].mean(axis=2)
    half = rgb.shape[1] // 2
    return np.array([rgb.mean(), rgb[:, half:].mean(), rgb[:, :half].mean()])


REGIONS = ("frame", "lit half", "far half")
# Plain path tracing finds the light only by paths that leave the medium and
# hit it: 16 seeds of 512 samples bring its error of the mean to 1.1% to 2.3%
# of the regions' means (measured on 3.4, 4.3 and 5.2; 0.8% to 1.7% at 1024),
# under the 5% that _compare requires to tell a 15% error.
PLAIN_SEEDS, PLAIN_SPP, SETUP_SEEDS, SETUP_SPP = 16, 512, 8, 128
# The eta 1.3 sphere's renders, which (c) and the Mitsuba cross-check
# (tests/batch/test_mitsuba_crosscheck.py) both read: 16 seeds of the
# reference at 64 samples (as many samples as SETUP_SEEDS x SETUP_SPP) and of
# plain path tracing at 1536 (the cross-check's far half needs its error of
# the mean below 3%: 1024 gave 3.05%). CTest renders them once, in the fixture
# blender.sphere_renders (mitsuba_sphere.py), into OSS_SPHERE_RENDERS. A build
# that runs (c) alone (the chroots of make test-blenders, which run only the
# blender.* tests) renders plain path tracing at SHARED_PLAIN_SPP_MIN, which
# (c) needs (its far half's error of the mean 1.6% to 1.9% at 1536, so about
# 3% at 512, under the 5% that _compare requires): the CMake cache variable
# OSS_SPHERE_PLAIN_SPP.
SHARED_SEEDS, SHARED_REFERENCE_SPP, SHARED_PLAIN_SPP, SHARED_ETA = 16, 64, 1536, 1.3
SHARED_PLAIN_SPP_MIN = 512


def write_sphere_renders(folder, plain_spp=SHARED_PLAIN_SPP):
    """The eta 1.3 sphere into `folder`: its Mitsuba description
    (oss_compare.mitsuba_export: scene.json, mesh0.obj), reference-SEED.exr
    and plain-SEED.exr (`plain_spp` samples) for seeds 1 to SHARED_SEEDS,
    and, written last, renders.json with the counts and this Blender's
    version."""
    import json
    from oss_compare import mitsuba_export
    if not (isinstance(plain_spp, int) and plain_spp >= SHARED_PLAIN_SPP_MIN):
        raise ValueError(f"plain_spp {plain_spp!r}: expected an integer >= {SHARED_PLAIN_SPP_MIN}")
    scene, mat = _sphere_scene(world=0.0, eta=SHARED_ETA)
    sphere = next(o for o in scene.objects if o.type == "MESH")
    mitsuba_export.export(scene, [sphere], sphere_optics(SHARED_ETA), SPHERE_MM_PER_UNIT, folder)
    mitsuba_export.render_references(scene, folder, SHARED_SEEDS, SHARED_REFERENCE_SPP)
    worker.plain_path_tracing(scene, mat)
    assert worker.reference_problems(scene) == []  # plain, but with the reference's unclamped settings
    mitsuba_export.render_references(scene, folder, SHARED_SEEDS, plain_spp, prefix="plain")
    record = {"seeds": SHARED_SEEDS, "reference_spp": SHARED_REFERENCE_SPP, "plain_spp": plain_spp,
              "eta": SHARED_ETA, "resolution": RES, "blender": bpy.app.version_string}
    with open(os.path.join(folder, "renders.json.tmp"), "w") as f:
        json.dump(record, f)
    os.replace(os.path.join(folder, "renders.json.tmp"), os.path.join(folder, "renders.json"))
    return record


def _shared_sphere_regions(tmp_path):
    """(reference, plain) region means per seed of the shared eta 1.3 renders:
    OSS_SPHERE_RENDERS's (CTest's fixture) where set, else rendered here."""
    import json
    folder = os.environ.get("OSS_SPHERE_RENDERS")
    if not folder:
        folder = str(tmp_path)
        write_sphere_renders(folder)
    want = {"seeds": SHARED_SEEDS, "reference_spp": SHARED_REFERENCE_SPP, "eta": SHARED_ETA, "resolution": RES,
            "blender": bpy.app.version_string}
    try:
        with open(os.path.join(folder, "renders.json")) as f:
            have = json.load(f)
    except OSError as exc:
        pytest.fail(f"OSS_SPHERE_RENDERS {folder!r}: no renders.json ({exc.strerror}); the fixture "
                    "blender.sphere_renders (tests/blender/mitsuba_sphere.py) writes it")
    plain_spp = have.pop("plain_spp", None)
    assert have == want and isinstance(plain_spp, int) and plain_spp >= SHARED_PLAIN_SPP_MIN, \
        f"OSS_SPHERE_RENDERS {folder!r} holds other renders: {have} and plain_spp {plain_spp!r}, expected {want} " \
        f"and plain_spp >= {SHARED_PLAIN_SPP_MIN}"
    regions = [[_sphere_regions(_read(os.path.join(folder, f"{kind}-{s}.exr"))) for s in range(1, SHARED_SEEDS + 1)]
               for kind in ("reference", "plain")]
    return np.asarray(regions[0]), np.asarray(regions[1])


def _compare(eta, setup, plain):
    """(reference, plain, sigma) region means from per-seed region means."""
    (ms, es), (mp, ep) = _mean_and_error(setup), _mean_and_error(plain)
    sigma = np.sqrt(es ** 2 + ep ** 2)
    for k, region in enumerate(REGIONS):
        print(f"eta {eta} {region}: reference {ms[k]:.6f} +- {es[k]:.6f}, plain path tracing {mp[k]:.6f} +- "
              f"{ep[k]:.6f}: ratio {ms[k] / mp[k]:.4f} +- {sigma[k] / mp[k]:.4f} "
              f"({abs(ms[k] - mp[k]) / sigma[k]:.2f} sigma)")
    assert np.all(sigma < 0.05 * mp), "too noisy to tell a 15% error"
    return ms, mp, sigma


def _compare_with_plain_path_tracing(tmp_path, eta):
    """(reference, plain, sigma) region means of the test sphere at `eta`."""
    scene, mat = _sphere_scene(world=0.0, eta=eta)
    scene.cycles.samples = SETUP_SPP
    setup = _seeds(scene, str(tmp_path), "setup", SETUP_SEEDS, _sphere_regions)
    worker.plain_path_tracing(scene, mat)
    scene.cycles.samples = PLAIN_SPP
    assert worker.reference_problems(scene) == []  # plain, but with the reference's unclamped settings
    plain = _seeds(scene, str(tmp_path), "plain", PLAIN_SEEDS, _sphere_regions)
    return _compare(eta, setup, plain)


def test_with_an_index_matched_boundary_the_reference_equals_plain_path_tracing(tmp_path):
    """(a): eta 1, no bending: the shadow rays and the paths that hit the
    light are two estimators of the same light."""
    ms, mp, sigma = _compare_with_plain_path_tracing(tmp_path, 1.0)
    assert np.all(np.abs(ms - mp) <= 3.0 * sigma)


# (c): eta 1.3. The reference's shadow rays run straight to the light, as if
# it did not bend at its entry; plain path tracing bends it. Measured on 3.4
# (the shared renders: 16 x 1536 against 16 x 64 samples): the reference is
# 1.048 +- 0.009 of plain path tracing over the frame, 1.020 +- 0.010 on the
# half towards the light and 1.151 +- 0.016 on the far half, where straight rays reach
# the medium at angles the refracted light cannot (beyond the critical angle
# inside). Neither the plane-interface Jacobian cos(theta_o)/cos(theta_i) nor
# that with its depth attenuation closes the gap on a sphere (0.86 and 0.91 of
# plain path tracing). The bounds hold the bias where it was measured; a
# change of the reference that moves it shows here.
BENDING_BIAS = {"frame": 0.10, "lit half": 0.08, "far half": 0.25}


def test_with_eta_1_3_the_reference_is_within_its_bending_bias_of_plain_path_tracing(tmp_path):
    ms, mp, sigma = _compare(SHARED_ETA, *_shared_sphere_regions(tmp_path))
    for k, region in enumerate(REGIONS):
        assert abs(ms[k] / mp[k] - 1.0) <= BENDING_BIAS[region] + 3.0 * sigma[k] / mp[k], region


# --- (b) the slab against adding-doubling ---------------------------------------

SLAB_MM, SLAB_MU_T = 10.0, 0.5           # 1 cm thick, extinction 0.5 / mm: optical thickness 5
SLABS = [(1.33, 0.9), (1.33, 0.99), (1.5, 0.9), (1.5, 0.99)]
# Samples per pixel of each face: the transmittance of albedo 0.9 (0.05) takes
# 4x those of the reflectance for an error of the mean near 1/4 %; that of
# albedo 0.99 (0.24), half as many (its error of the mean 0.18% to 0.31% at
# 64 samples on 3.4, 4.3 and 5.2; 0.11% to 0.26% at 128), under the 0.5% that
# the test requires to tell a 2% error; 8 seeds, so that the error itself is
# known to about 25%.
SLAB_SEEDS, SLAB_SPP, PANO = 8, {"R": 32, "T": 128, "T bright": 64}, (64, 32)


def _adding_doubling(eta, albedo):
    """(diffuse reflectance, diffuse transmittance) of the slab for light
    at normal incidence: iadpython's total UR1, UT1 less their unscattered
    parts (the boundary's specular reflection and the collimated beam)."""
    import glob
    for site in glob.glob(os.path.join(os.environ.get("OSS_VENV", ""), "lib", "python3*", "site-packages")):
        if site not in sys.path:
            sys.path.append(site)  # iadpython is pure Python: any Blender's Python reads it
    iad = pytest.importorskip("iadpython", reason="iadpython is not installed (make deps creates .venv with it)")
    sample = iad.Sample(a=albedo, b=SLAB_MU_T * SLAB_MM, g=0.0, d=SLAB_MM, n=eta, n_above=1.0, n_below=1.0,
                        quad_pts=32)
    ur1, ut1, _, _ = sample.rt()
    r0, t0 = sample.unscattered_rt()
    return float(ur1 - r0), float(ut1 - t0)


def _slab_scene(side, material):
    """A 1 m x 1 m x 1 cm slab (1 unit = 1 m: 1000 mm per unit) under a sun of
    irradiance 1 at normal incidence, black world, and an equirectangular
    camera 1 mm from its top face (side "R") or its bottom face ("T")."""
    scene = su.empty_scene()
    worker.compat = su.compat
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    slab = bpy.context.object
    slab.scale = (1.0, 1.0, SLAB_MM / 1000.0)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy, sun.data.angle = 1.0, 0.0  # W/m^2 at normal incidence; straight down
    scene.collection.objects.link(sun)
    scene.world = su.compat.new_world("world", (0.0, 0.0, 0.0))
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    su.compat.set_equirectangular(cam.data)
    cam.data.clip_start = 1e-5  # the face is 1 mm away
    scene.collection.objects.link(cam)
    face = 0.5 * SLAB_MM / 1000.0 + 0.001
    cam.location, cam.rotation_euler = (0.0, 0.0, face if side == "R" else -face), (0.5 * math.pi, 0.0, 0.0)
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = PANO
    scene.render.resolution_percentage = 100
    scene.render.filter_size = 0.01  # each pixel its own direction
    su.compat.set_exr(scene.render.image_settings)
    slab.data.materials.append(material(scene, sun))
    return scene


def _flux(side):
    """The slab face's exitant flux per unit irradiance from an
    equirectangular image: sum of L |sin e| cos e de dphi over the rows of
    elevation e on the face's side (e < 0 for the top face, seen from above)."""
    def measure(px):
        h, w = px.shape[:2]
        e = (0.5 - (np.arange(h) + 0.5) / h) * math.pi
        weight = np.abs(np.sin(e)) * np.cos(e) * (math.pi / h) * (2.0 * math.pi / w)
        rows = (e < 0) if side == "R" else (e > 0)
        return float((px[rows, :, :3].mean(axis=2).sum(axis=1) * weight[rows]).sum())
    return measure


def _white_diffuse(scene, sun):
    mat = bpy.data.materials.new("white")
    su.compat.enable_nodes(mat)
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    t = mat.node_tree
    diffuse = t.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    out = next(n for n in t.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
    t.nodes.remove(bsdf)
    t.links.new(diffuse.outputs[0], out.inputs["Surface"])
    worker._configure(scene, su.compat.CYCLES, "groundtruth", {"groundtruth_samples": SLAB_SPP["R"], "samples": 1})
    return mat


def _medium(eta, albedo):
    def make(scene, sun):
        import oss
        mats = row_materials.Materials(oss, "skin1", sun, 1000.0, 1.0, texture=None)
        mu_t = SLAB_MU_T
        mats.optics = oss.Material(sigma_a=((1.0 - albedo) * mu_t,) * 3, sigma_s=(albedo * mu_t,) * 3, eta=eta)
        mat = mats.get("groundtruth")
        worker._configure(scene, su.compat.CYCLES, "groundtruth", {"groundtruth_samples": 1, "samples": 1})
        return mat
    return make


def test_the_hemisphere_integral_of_a_white_lambertian_face_is_one(tmp_path):
    """The slab measurement's own check: a white diffuse face reflects all."""
    scene = _slab_scene("R", _white_diffuse)
    values = _seeds(scene, str(tmp_path), "white", 2, _flux("R"))
    print(f"white Lambertian face: reflectance {values.mean():.5f}")
    assert abs(values.mean() - 1.0) < 0.005


@pytest.mark.parametrize("eta,albedo", SLABS, ids=[f"eta{e}-albedo{a}" for e, a in SLABS])
def test_a_slab_reflects_and_transmits_as_adding_doubling_says(tmp_path, eta, albedo):
    want = dict(zip("RT", _adding_doubling(eta, albedo)))
    for side in "RT":
        scene = _slab_scene(side, _medium(eta, albedo))
        scene.cycles.samples = SLAB_SPP["T bright" if side == "T" and albedo > 0.95 else side]
        mean, error = _mean_and_error(_seeds(scene, str(tmp_path), side, SLAB_SEEDS, _flux(side)))
        ratio = mean / want[side]
        print(f"slab eta {eta} albedo {albedo} {'reflectance' if side == 'R' else 'transmittance'}: "
              f"Cycles {mean:.5f} +- {error:.5f}, adding-doubling {want[side]:.5f}: ratio {ratio:.4f} "
              f"+- {error / want[side]:.4f}")
        assert error > 0.0, "the seeds rendered the same image"
        assert 3.0 * error < 0.015 * want[side], "too noisy to tell a 2% error"
        assert abs(ratio - 1.0) <= 0.02
