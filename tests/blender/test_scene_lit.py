"""The scene-lit mode inside Blender: a point, a spot and a sun light, in
EEVEE (1 sample, no soft shadows) and Cycles (fixed seed).

- Additivity: the three-light render equals the sum of the one-light renders
  (EEVEE per pixel; Cycles, which picks one light per sample, on the mean
  over regions, at a sample count whose measured noise is below the tolerance).
- Shadows: a point behind an occluder gets no direct light from that light.
- The core: each one-light render against `radiance_lit` of the core with the
  same light, evaluated on the shading inputs the renderer saw and with the
  visibility of that light traced by Blender's own ray caster.
- Lights edited without any operator change the next render; unusable lights
  (NaN or negative power, NaN colour) are skipped, and Check names them.
- Units: one scene built in metres and in centimetres renders the same.

Tolerances and their reasons are beside each test; the measured errors are
printed at the end of the module."""

import math
import os

import bpy
import numpy as np
import pytest

import scene_util as su

ENGINES = su.ENGINES
W, H = 64, 48
RESULTS = {}
ADD_REL = 1e-3          # additivity, relative (the bound)
CYCLES_SAMPLES = 1024   # three lights: its measured region noise is printed and checked below 1e-3


def _add_lights(scene):
    spot_data = bpy.data.lights.new("Spot", "SPOT")
    spot_data.energy, spot_data.color = 800.0, (0.7, 0.8, 1.0)
    spot_data.spot_size, spot_data.spot_blend = math.radians(70.0), 0.3
    spot = bpy.data.objects.new("Spot", spot_data)
    spot.location = (-2.0, -1.5, 3.0)
    # Aim at the sphere: the light shines along its -Z.
    direction = np.array([0.0, 0.0, 1.0]) - np.array(spot.location)
    from mathutils import Vector
    spot.rotation_euler = Vector(direction).to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(spot)
    sun_data = bpy.data.lights.new("Sun", "SUN")
    sun_data.energy, sun_data.color, sun_data.angle = 2.0, (1.0, 0.95, 0.7), 0.0
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.rotation_euler = (math.radians(50.0), 0.0, math.radians(-120.0))
    scene.collection.objects.link(sun)
    for obj in (spot, sun):
        obj.data.shadow_soft_size = 0.0
    return spot, sun


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("scene_lit"))
    scene, sphere, plane, key = su.build(W, H)
    key.data.shadow_soft_size = 0.0
    spot, sun = _add_lights(scene)
    su.compat.eevee_hard_shadows(scene, "2048")
    scene.cycles.seed = 7
    # Cycles' default 0.01 terminates light samples below it at random:
    # unbiased, but noise in every one-sample render.
    scene.cycles.light_sampling_threshold = 0.0
    # Adaptive sampling stops each pixel on its own noise estimate, which
    # correlates with its values: the region means would be biased.
    scene.cycles.use_adaptive_sampling = False
    # Cycles' own filter width (render.filter_size is EEVEE's): with many
    # samples a 1.5 px box would blend neighbouring pixels and the background.
    scene.cycles.filter_width = 0.01
    addon = su.use_addon()
    addon.register()
    yield dict(scene=scene, objects=[sphere, plane], lights=[key, spot, sun], folder=folder, inputs={})
    addon.unregister()
    print("\nscene-lit measurements:")
    for k, v in sorted(RESULTS.items()):
        print(f"  {k}: {v}")


def _assign(world, model, preset="skin1-paper", **values):
    mat = su.assign(world["objects"], model=model, preset=preset)
    from oss_material import material as materials
    node = materials.find_node(mat)
    for k, v in values.items():
        materials.set_values(node, {k: v})
    return mat


def _render(world, engine, tag, lights=None, samples=1):
    """Combined RGBA (h*w, 4) with only `lights` (objects) enabled."""
    scene = world["scene"]
    lights = world["lights"] if lights is None else lights
    for obj in world["lights"]:
        obj.hide_render = obj not in lights
    scene.cycles.samples = samples
    try:
        return su.read_combined(su.render(scene, engine, os.path.join(world["folder"], f"{tag}.exr")))
    finally:
        for obj in world["lights"]:
            obj.hide_render = False


def _regions(img, hit, n=2):
    """Means over an n x n grid of image regions (hit pixels only)."""
    img = img.reshape(H, W, -1)
    hit = hit.reshape(H, W)
    out = []
    for i in range(n):
        for j in range(n):
            ys, xs = slice(i * H // n, (i + 1) * H // n), slice(j * W // n, (j + 1) * W // n)
            m = hit[ys, xs]
            if m.sum() > 50:
                out.append(img[ys, xs][m].mean(axis=0))
    return np.array(out)


@pytest.mark.parametrize("model", ["oss", "brdf", "bssrdf"])
@pytest.mark.parametrize("engine", ENGINES)
def test_three_lights_are_the_sum_of_one_light_renders(world, engine, model):
    _assign(world, model)
    samples = CYCLES_SAMPLES if engine == "CYCLES" else 1
    together = _render(world, engine, f"add_{model}_{engine}", samples=samples)
    # The parts at the same sample count: Cycles' many-sample pixels cover
    # about a pixel's area, where a highlight or an edge is not linear.
    parts = [_render(world, engine, f"add_{model}_{engine}_{o.name}", [o], samples=samples)
             for o in world["lights"]]
    total = sum(p[:, :3] for p in parts)
    hit = together[:, 3] > 0.5
    got = together[:, :3]
    assert np.all(np.isfinite(got)) and np.all(got >= 0.0)
    if engine == su.EEVEE:
        err = np.abs(got[hit] - total[hit]) / np.maximum(total[hit], 1e-3)
        rel = float(err.max())
        # Four roundings of each closure's light (the three parts and the
        # whole): exact in 3.4's float buffers, 6 or 5 bits in EEVEE Next's.
        tol = np.maximum(ADD_REL, 4.0 * np.array(su.compat.light_rounding(engine)))
        RESULTS[f"additivity {model} {engine}"] = f"{rel:.1e} (per channel tolerance {tol.max():.1e})"
        assert np.all(err < tol), f"{model} {engine}: three lights differ from the sum by {rel:.2e}"
        return
    else:
        # Object and shadow edges, where a pixel's area straddles a boundary,
        # are left out of the regions (their noise is the largest).
        P = _inputs(world, engine)["P"][hit]
        interior = _edge_free((P[:, 2] > 1e-3).astype(float), hit)
        for light in world["lights"]:
            interior &= _edge_free(_visibility(world, P, light)[0], hit)
        keep = np.zeros(len(hit), bool)
        keep[np.flatnonzero(hit)[interior]] = True
        world["scene"].cycles.seed = 8
        other = _render(world, engine, f"add_{model}_{engine}_seed8", samples=samples)[:, :3]
        world["scene"].cycles.seed = 7
        a, b, ref = _regions(got, keep), _regions(other, keep), _regions(total, keep)
        noise = float(np.max(np.abs(a - b) / ref) / math.sqrt(2.0))
        RESULTS[f"additivity noise {model} {engine} ({samples} samples, region means)"] = f"{noise:.1e}"
        assert noise < ADD_REL, f"Cycles noise {noise:.1e} at {samples} samples is above the tolerance"
        rel = float(np.max(np.abs(a - ref) / ref))
    RESULTS[f"additivity {model} {engine}"] = f"{rel:.1e}"
    assert rel < ADD_REL, f"{model} {engine}: three lights differ from the sum by {rel:.2e}"


def _visibility(world, P, light, through=()):
    """(visibility, crossings): visibility 1 where `light` reaches P past the
    objects in `through` (Blender's ray caster), 0 where anything else blocks
    it; crossings counts the surfaces of `through` on the way."""
    scene = world["scene"]
    depsgraph = bpy.context.evaluated_depsgraph_get()
    from mathutils import Vector
    vis, crossings = np.ones(len(P)), np.zeros(len(P), int)
    origin_l = np.array(light.matrix_world.translation)
    axis = -np.array(light.matrix_world.to_3x3().col[2])
    for i, p in enumerate(P):
        if light.data.type == "SUN":
            d, dist = -axis, 1e4
        else:
            d = origin_l - p
            dist = float(np.linalg.norm(d))
            d = d / dist
        start, left = p + 1e-4 * d, dist - 2e-4
        while left > 0.0:
            hit, where, _, _, obj, _ = scene.ray_cast(depsgraph, Vector(start), Vector(d), distance=left)
            if not hit:
                break
            if obj.name not in through:
                vis[i] = 0.0
                break
            crossings[i] += 1
            step = float(np.dot(np.array(where) - start, d)) + 1e-4
            start, left = start + step * d, left - step
    return vis, crossings


def _edge_free(vis, hit, radius=2):
    """Pixels whose (2 r + 1)^2 neighbourhood is all lit or all shadowed: the
    shadow edges, where a pixel's area straddles the boundary and EEVEE's
    shadow maps are filtered, are left out."""
    v = np.full((H, W), np.nan)
    v[hit.reshape(H, W)] = vis
    ok = np.zeros((H, W), bool)
    for y in range(H):
        for x in range(W):
            win = v[max(0, y - radius):y + radius + 1, max(0, x - radius):x + radius + 1]
            ok[y, x] = not np.isnan(win).any() and (np.all(win == 1.0) or np.all(win == 0.0))
    return ok.reshape(-1)[hit.reshape(-1)]


def _inputs(world, engine):
    if engine not in world["inputs"]:
        world["scene"].cycles.samples = 1  # the pixel centre's inputs, as the 1-sample renders see them
        world["inputs"][engine] = su.render_inputs(world["scene"], engine, world["objects"], world["folder"])
    return world["inputs"][engine]


@pytest.mark.parametrize("engine", ENGINES)
def test_a_point_behind_an_occluder_gets_no_light(world, engine):
    _assign(world, "oss")
    key = world["lights"][0]
    px = _render(world, engine, f"shadow_{engine}", [key])
    hit = px[:, 3] > 0.5
    P = _inputs(world, engine)["P"][hit]
    vis, _ = _visibility(world, P, key)
    clean = _edge_free(vis, hit)
    plane = P[:, 2] < 1e-3  # the floor: lit from the front, so every term needs the light
    shadowed = clean & (vis == 0.0) & plane
    lit = clean & (vis == 1.0) & plane
    assert shadowed.sum() > 30 and lit.sum() > 100
    rgb = px[hit, :3]
    worst = float(rgb[shadowed].max())
    RESULTS[f"shadowed floor, largest {engine}"] = f"{worst:.1e} (lit floor mean {rgb[lit].mean():.3f})"
    # Black world, one light: an occluded point receives exactly nothing.
    assert worst <= 1e-6


# Against the core. The Lambert and translucent terms are exact in both
# engines, so with rho_s = 0 Cycles meets the exact mode's 1e-3 everywhere,
# through the body included. EEVEE meets it for the point and sun lights on
# what its shadow maps see as plainly lit or shadowed; its spot cone (no cos
# factor, another smoothstep) and its hashed shadow maps through the body
# (grey, and filtered) are measured apart (printed), with looser bounds.
SPHERE_T = 0.002  # m: a thin shell, so that light through the sphere shows
# EEVEE integrates a point light as a sphere of a minimum radius and a sun as
# a disc (LTC, Heitz et al. 2016): 1e-3 relative from a point near the
# horizon (NoL down to 0.02, where values are smallest), 1.7e-3 measured.
# EEVEE Next rounds each closure's colour and light besides (_lit_bound).
PLAIN_TOL = {su.CYCLES: 1e-3, su.EEVEE: 3e-3}


# EEVEE 3.x through the body (nodes/scene.py, eevee_graphs): the shadow maps
# pass the transmittance's mean, and the Translucent BSDF takes the crossing's
# hue S / max(S), so the channels' ratios to the core agree (measured 1e-6
# apart on 3.4.1; the hashed shadow is the same for all three), against 0.46
# (red) to 9.7 (blue) without the hue, and their level is mean(S) / max(S)
# times the filtered shadow map's (measured on the level, printed). Where
# EEVEE keeps Cycles' graph (compat.EEVEE_BRANCH false: Blender 4.x) the
# channels are measured apart (printed).
EEVEE_HUE_BOUND = 0.01 if su.compat.EEVEE_BRANCH else None
EEVEE_THROUGH_RANGE = (0.75, 1.33)


def _lit_bound(engine, want, N, L, P, light, vis):
    """Per pixel and channel, the largest |got - want| the engine's storage
    and light integration allow for a Diffuse or Translucent BSDF: PLAIN_TOL
    relative (+1e-4), plus the rounding of each closure's light
    (compat.light_rounding) and of its colour (compat.closure_colour_error,
    the colour being want over the light it receives, E |NoL| / pi)."""
    E = np.array([light.sample(tuple(p))["E"] for p in P]) * vis[:, None]
    lit = E * np.abs(np.sum(N * L, 1))[:, None] / math.pi
    colour_max = np.max(want / np.maximum(lit, 1e-30), axis=1)
    colour = su.compat.closure_colour_error(engine, colour_max)[:, None] * lit
    return PLAIN_TOL[engine] * (np.abs(want) + 1e-4) + np.array(su.compat.light_rounding(engine)) * want + colour


def _set_thickness(obj, t):
    from oss_material import material as materials
    attr = obj.data.attributes.get(materials.THICKNESS_ATTRIBUTE) or obj.data.attributes.new(
        materials.THICKNESS_ATTRIBUTE, "FLOAT_COLOR", "POINT")
    attr.data.foreach_set("color", [t, t, t, 1.0] * len(obj.data.vertices))


def _through(model, optics, t_mm):
    """The per-channel transmittance of one crossing (nodes/scene.py)."""
    import oss
    c = oss.dipole_constants(sigma_a=optics.sigma_a, sigma_s=optics.sigma_s, eta=optics.eta)
    if model == "oss":
        return np.exp(-np.array(c["sigma_tr"]) * t_mm)
    if model == "bssrdf":
        kw = dict(sigma_a=optics.sigma_a, sigma_s=optics.sigma_s, eta=optics.eta)
        return np.array(oss.R_d(r=t_mm, **kw)) / np.array(oss.R_d(r=0.0, **kw))
    return np.zeros(3)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("model", ["oss", "brdf", "bssrdf"])
def test_lambert_and_translucent_terms_match_the_core(world, engine, model):
    import oss
    from oss_material import lights
    values = {"rho_s": 0.0} if model != "bssrdf" else {}
    sphere = world["objects"][0]
    _set_thickness(sphere, SPHERE_T)
    try:
        _assign(world, model, "skin1", **values)
        inp = _inputs(world, engine)
        optics = oss.Material("skin1", **values)
        core = oss.make_model(model, optics)
        S = _through(model, optics, SPHERE_T * 1000.0)
        worst, through = {}, {}
        for light in world["lights"]:
            px = _render(world, engine, f"core_{model}_{engine}_{light.name}", [light])
            hit = px[:, 3] > 0.5
            P, N, T, V = (inp[k][hit] for k in "PNTV")
            on_sphere = P[:, 2] > 1e-3
            vis, crossings = _visibility(world, P, light, through=("Sphere",) if S.any() else ())
            ok = _edge_free(vis, hit) & _edge_free(crossings.astype(float), hit)
            Nn = N / np.linalg.norm(N, axis=1, keepdims=True)
            Vn = V / np.linalg.norm(V, axis=1, keepdims=True)
            cl = lights.core_light(oss, light)
            Ld = np.array([cl.sample(tuple(p))["L"] for p in P])
            ok &= (np.abs(np.sum(Nn * Ld, 1)) > 0.02) & (np.sum(Nn * Vn, 1) > 0.02)
            thickness = np.where(on_sphere, SPHERE_T, 0.0)
            want = core.radiance_lit(P, N, T, V, [cl], visibility=vis[:, None], thickness=thickness)
            # The core's far-side term has the crossing's attenuation already;
            # any other crossing (the floor behind the sphere) multiplies by S.
            extra = np.where(on_sphere, crossings - 1, crossings).clip(0)
            want = want * S[None, :] ** extra[:, None]
            got = px[hit, :3].astype(np.float64)
            assert np.all(np.isfinite(got)) and np.all(got >= 0.0)
            err = np.abs(got - want) / (np.abs(want) + 1e-4)
            plain = ok & (crossings == 0)
            if not (engine == su.EEVEE and light.data.type == "SPOT"):
                worst[light.name] = float(err[plain].max())
                bad = (np.abs(got - want) > _lit_bound(engine, want, Nn, Ld, P, cl, vis)) & plain[:, None]
                assert not bad.any(), (f"{model} {engine} {light.name}: {int(bad.any(1).sum())} pixels off; "
                                       f"largest relative error {worst[light.name]:.2e}")
            else:
                inner = plain & (np.array([-np.dot(l, np.array(cl.direction)) for l in Ld]) > 0.95)
                through[f"{light.name} (EEVEE cone core)"] = float(np.median(err[inner]))
            lit_through = ok & (crossings > 0) & (want.sum(1) > 1e-3)
            if lit_through.sum() > 10:
                r = got[lit_through].sum() / want[lit_through].sum()
                through[f"{light.name} through the sphere ({int(lit_through.sum())} px)"] = float(r)
                rgb = got[lit_through].sum(0) / want[lit_through].sum(0)
                through.update({f"{light.name} through, {c}": float(v) for c, v in zip("RGB", rgb)})
                if engine == su.EEVEE and EEVEE_HUE_BOUND is not None:
                    # nodes/scene.py, crossing_hue: each channel in the
                    # core's ratios (without it: 0.48, 1.19, 5.17 for OSS).
                    assert rgb.max() / rgb.min() - 1.0 < EEVEE_HUE_BOUND, (model, light.name, rgb)
                    level = r / (S.mean() / S.max())
                    through[f"{light.name} through, level over mean(S)/max(S)"] = float(level)
                    assert EEVEE_THROUGH_RANGE[0] < level < EEVEE_THROUGH_RANGE[1], (model, light.name, r, level)
                if engine == "CYCLES":
                    worst[light.name + " through"] = float(err[lit_through].max())
        RESULTS[f"core, no specular, {model} {engine}"] = ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
        if through:
            RESULTS[f"core, no specular, {model} {engine}, measured apart"] = ", ".join(
                f"{k} {v:.3g}" for k, v in through.items())
        if engine == su.CYCLES:  # through the body too
            assert max(worst.values()) < PLAIN_TOL[engine], worst
    finally:
        from oss_material import material as materials
        sphere.data.attributes.remove(sphere.data.attributes[materials.THICKNESS_ATTRIBUTE])


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("model", ["oss", "brdf"])
@pytest.mark.parametrize("alphas", [(0.3, 0.3), (0.15, 0.45)])
def test_ward_lobe_approximation_is_measured(world, engine, model, alphas):
    import oss
    from oss_material import lights
    rough = dict(alpha_x=alphas[0], alpha_y=alphas[1])
    _assign(world, model, "skin1", **rough)
    inp = _inputs(world, engine)
    key = world["lights"][0]
    core = oss.make_model(model, oss.Material("skin1", **rough))
    diffuse_only = oss.make_model(model, oss.Material("skin1", rho_s=0.0, **rough))
    px = _render(world, engine, f"ward_{model}_{engine}_{alphas[0]}", [key])
    hit = px[:, 3] > 0.5
    P, N, T, V = (inp[k][hit] for k in "PNTV")
    vis, _ = _visibility(world, P, key)
    ok = _edge_free(vis, hit) & (vis == 1.0)
    cl = lights.core_light(oss, key)
    want = core.radiance_lit(P, N, T, V, [cl], visibility=vis[:, None])
    base = diffuse_only.radiance_lit(P, N, T, V, [cl], visibility=vis[:, None])
    got = px[hit, :3].astype(np.float64)
    spec_want = (want - base)[ok].sum(1)
    spec_got = (got - base)[ok].sum(1)
    strong = spec_want > 0.05 * want[ok].sum(1)  # where the lobe is at least 5% of the pixel
    assert strong.sum() > 20
    energy = float(spec_got[strong].sum() / spec_want[strong].sum())
    pixel = float(np.max(np.abs(got - want)[ok] / (want[ok] + 1e-3)))
    RESULTS[f"Ward lobe {model} {engine} alpha {alphas}"] = (
        f"specular energy ratio {energy:.3f} over {int(strong.sum())} pixels; largest pixel error {pixel:.1e}")
    # The measured approximation, bounded with a margin (README "The two
    # modes"): Beckmann's lobe has Ward's exponent, but not its cos^4 and
    # sqrt(NoL NoV) factors off the mirror direction (measured energy 0.99 and
    # 1.07); EEVEE draws an isotropic GGX lobe with its split-sum albedo
    # (measured 0.77), which cannot follow an anisotropic one pixel by pixel.
    assert abs(energy - 1.0) < (0.10 if engine == "CYCLES" else 0.30), energy
    assert pixel < (1.0 if engine == "CYCLES" else 2.0), pixel


def _closures(tree, socket):
    """The BSDF nodes (bl_idname) that reach `socket` of the group's tree."""
    seen, stack, found = set(), [socket], []
    while stack:
        for link in stack.pop().links:
            n = link.from_node
            if n.name in seen:
                continue
            seen.add(n.name)
            if "Bsdf" in n.bl_idname or n.bl_idname == "ShaderNodeEeveeSpecular":
                found.append(n.bl_idname)
            stack.extend(s for s in n.inputs if s.is_linked)
    return sorted(found)


# Issue 22, part 4: Blender 3.x's EEVEE renders its own output, with the Lambert
# term and Ward's lobe in one Principled BSDF (nodes/scene.py, EEVEE's branch),
# and only the far-side closures that the meshes need (scene.EEVEE_GRAPHS,
# material.eevee_graph); Cycles' output keeps the exact graph. The closures
# each output draws:
CYCLES_CLOSURES = {"oss": ["ShaderNodeBsdfDiffuse", "ShaderNodeBsdfTranslucent", "ShaderNodeBsdfTransparent",
                           su.compat.ANISOTROPIC_BSDF],
                   "brdf": ["ShaderNodeBsdfDiffuse", su.compat.ANISOTROPIC_BSDF],
                   "bssrdf": ["ShaderNodeBsdfDiffuse", "ShaderNodeBsdfTranslucent", "ShaderNodeBsdfTransparent"]}
FAR_SIDE = {"full": ["ShaderNodeBsdfTranslucent", "ShaderNodeBsdfTransparent"],
            "opaque": ["ShaderNodeBsdfTranslucent"], "front": []}
LIT_SIDE = {"oss": "ShaderNodeBsdfPrincipled", "bssrdf": "ShaderNodeBsdfDiffuse", "brdf": "ShaderNodeBsdfPrincipled"}
# The bakes of the cases (metres, on the sphere and the floor; None: no bake)
# and the graph each model's meshes need: skin1 lets 2 mm through, and less
# than scene.OPAQUE_TRANSMITTANCE through 0.2 m (the floor's bake included).
BAKES = {"no bake": (None, None), "thin sphere": (SPHERE_T, None), "thin sphere, baked floor": (SPHERE_T, 0.2),
         "thick": (0.2, 0.2), "thick sphere, no floor bake": (0.2, None)}
GRAPHS = {"no bake": "opaque", "thin sphere": "full", "thin sphere, baked floor": "full", "thick": "front",
          "thick sphere, no floor bake": "opaque"}


def _bake(world, case):
    for obj, t in zip(world["objects"], BAKES[case]):
        if t is not None:
            _set_thickness(obj, t)


def _unbake(world):
    from oss_material import material as materials
    for obj in world["objects"]:
        attr = obj.data.attributes.get(materials.THICKNESS_ATTRIBUTE)
        if attr is not None:
            obj.data.attributes.remove(attr)


@pytest.mark.parametrize("case", list(BAKES))
@pytest.mark.parametrize("model", ["oss", "brdf", "bssrdf"])
def test_eevee_draws_the_fewest_closures(world, model, case):
    from oss_material import material as materials
    from oss_material.nodes import group as groups
    _bake(world, case)
    try:
        mat = _assign(world, model)
    finally:
        _unbake(world)
    node = materials.find_node(mat)
    outputs = {n.target: n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"}
    tree = node.node_tree
    group_out = next(n for n in tree.nodes if n.bl_idname == "NodeGroupOutput")
    assert sorted(CYCLES_CLOSURES[model]) == sorted(_closures(tree, group_out.inputs["BSDF"]))
    graph = GRAPHS[case] if model != "brdf" else "full"
    assert mat[materials.EEVEE_GRAPH_KEY] == graph
    # Hashed shadows (shadows that read the shader) only for the shadow rays' Transparent BSDF.
    assert su.compat.shadows_read_shader(mat) == (graph == "full" and model != "brdf")
    if not su.compat.EEVEE_BRANCH:  # one graph for both engines
        assert set(outputs) == {"ALL"} and not groups.has_eevee_output(tree)
        return
    assert set(outputs) == {"CYCLES", "EEVEE"}
    assert outputs["CYCLES"].inputs["Surface"].links[0].from_socket == node.outputs["BSDF"]
    output = groups.EEVEE_OUTPUTS[graph]
    assert outputs["EEVEE"].inputs["Surface"].links[0].from_socket == node.outputs[output]
    eevee = _closures(tree, group_out.inputs[output])
    RESULTS[f"closures {model}, {case}"] = f"Cycles {len(CYCLES_CLOSURES[model])}, EEVEE {len(eevee)} ({graph})"
    assert eevee == sorted([LIT_SIDE[model]] + (FAR_SIDE[graph] if model != "brdf" else []))


def _render_graph(world, mat, graph, tag):
    """EEVEE's render (key light) with `mat`'s EEVEE graph set to `graph`
    (its shadow mode with it), as refresh_eevee_graph would wire it."""
    from oss_material import material as materials
    mat.pop(materials.MESHES_KEY, None)  # not followed by the add-on's handler (eevee_graph.follow_edits)
    mat[materials.EEVEE_GRAPH_KEY] = graph
    materials.wire_eevee_output(mat, materials.find_node(mat))
    su.compat.set_shadows_read_shader(mat, graph == "full")
    return _render(world, su.EEVEE, tag, [world["lights"][0]])


# Where the meshes need fewer closures, EEVEE's graph without them renders
# what the full graph renders: the Translucent BSDF's colour is exactly 0 (a
# closed gate), and the Transparent one's is 0 (no bake) or below
# OPAQUE_TRANSMITTANCE (a closed gate). Measured: 0 on every pixel, both
# models, both cases; the bound is the additivity test's relative 1e-3.
@pytest.mark.parametrize("case", ["no bake", "thick"])
@pytest.mark.parametrize("model", ["oss", "bssrdf"])
def test_fewer_closures_render_the_same(world, model, case):
    _bake(world, case)
    try:
        mat = _assign(world, model)
        fewer = _render_graph(world, mat, GRAPHS[case], f"fewer_{model}_{case}")
        full = _render_graph(world, mat, "full", f"full_{model}_{case}")
    finally:
        _unbake(world)
    hit = full[:, 3] > 0.5
    assert hit.sum() > 500
    err = np.abs(fewer[hit, :3] - full[hit, :3]) / np.maximum(full[hit, :3], 1e-3)
    RESULTS[f"EEVEE {GRAPHS[case]} graph against the full one, {model}, {case}"] = \
        f"largest relative difference {float(err.max()):.1e}"
    assert float(err.max()) < ADD_REL


# Without a bake the Translucent BSDF stays (scene.EEVEE_GRAPHS): what it adds
# is the far side's light where the shadows let it in. On this closed sphere,
# lit from above by the key light, that is EEVEE's shadow-map seam past the
# terminator (measured, printed); on an open mesh, the floor lit from below
# (the key light under it), it is the whole light of its lower side, which
# the graph without it would lose.
@pytest.mark.parametrize("model", ["oss", "bssrdf"])
def test_translucent_closure_without_a_bake(world, model):
    mat = _assign(world, model)
    assert mat["oss_eevee_graph"] == "opaque"
    kept = _render_graph(world, mat, "opaque", f"kept_{model}")
    dropped = _render_graph(world, mat, "front", f"dropped_{model}")
    key = world["lights"][0]
    where = tuple(key.location)
    try:
        key.location = (0.5, -0.5, -1.5)  # below the floor: only its far-side term lights its lower side
        under_kept = _render_graph(world, mat, "opaque", f"under_kept_{model}")
        under_dropped = _render_graph(world, mat, "front", f"under_dropped_{model}")
    finally:
        key.location = where
    hit = kept[:, 3] > 0.5
    seam = float((kept[hit, :3] - dropped[hit, :3]).sum() / kept[hit, :3].sum())
    seam_px = int((np.abs(kept[hit, :3] - dropped[hit, :3]).max(1) > 1e-4).sum())
    lower = float(under_kept[hit, :3].sum())
    RESULTS[f"translucent without a bake, {model}"] = (
        f"closed sphere lit from above: {seam:.1e} of the frame's light ({seam_px} px); floor lit from "
        f"below: {lower:.3g} with it, {float(under_dropped[hit, :3].sum()):.3g} without")
    assert lower > 1.0
    if not su.compat.EEVEE_BRANCH:  # one graph; the shadow mode, opaque in both, alone
        assert abs(seam) < ADD_REL and np.allclose(under_kept, under_dropped, rtol=ADD_REL, atol=1e-6)
        return
    assert float(under_dropped[hit, :3].sum()) < 1e-3 * lower


def test_eevee_graph_follows_edits_and_holders(world):
    """Between the operators the material picks its graph again: values
    edited (depsgraph_update_post, eevee_graph.follow_edits), and a slot set
    by hand before a render (render_pre in background mode)."""
    import oss
    from oss_material import material as materials
    _bake(world, "thick")
    try:
        mat = _assign(world, "oss")
        assert mat[materials.EEVEE_GRAPH_KEY] == "front" and not su.compat.shadows_read_shader(mat)
        node = materials.find_node(mat)
        # A clear medium lets 0.2 m through: the full graph, hashed shadows.
        materials.set_values(node, {"sigma_a": (1e-4, 1e-4, 1e-4), "sigma_s": (0.01, 0.01, 0.01)})
        bpy.context.view_layer.update()
        assert mat[materials.EEVEE_GRAPH_KEY] == "full" and su.compat.shadows_read_shader(mat)
        materials.set_values(node, {k: tuple(getattr(oss.Material("skin1"), k)) for k in ("sigma_a", "sigma_s")})
        bpy.context.view_layer.update()
        assert mat[materials.EEVEE_GRAPH_KEY] == "front"
        # A material that no object holds: the full graph, until a holder.
        loose = materials.new_material(oss, "oss", "skin1", None)
        assert loose[materials.EEVEE_GRAPH_KEY] == "full"
        for obj in world["objects"]:
            obj.material_slots[0].material = loose
        world["scene"].frame_set(1)  # evaluates without depsgraph_update_post
        _render(world, su.EEVEE, "holders", [world["lights"][0]])
        assert loose[materials.EEVEE_GRAPH_KEY] == "front" and not su.compat.shadows_read_shader(loose)
    finally:
        _unbake(world)
