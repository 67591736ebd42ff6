"""Pixel parity with the core (the heart of the add-on): the test scene is
rendered with each model and three presets in EEVEE and Cycles, and every
pixel is compared with the core's evaluation of the shading inputs that the
same renderer saw (captured exactly, see scene_util.render_inputs).
Tolerance 1e-3 relative (+1e-6 absolute), or four times the film's rounding
where that is coarser (EEVEE Next's half-precision film: 4 * 2^-11 = 1.95e-3,
measured up to 9.7e-4 on 4.3 and 5.2); pixels whose NoV or NoL is within 0.02 of 0 are
checked for finiteness only (float rounding of the cosines dominates there)."""

import os

import bpy
import numpy as np
import pytest

import scene_util as su

REL_TOL, ABS_TOL, MIN_COS = 1e-3, 1e-6, 0.02
ENGINES = su.ENGINES
PRESETS = ["skin1", "marble", "ketchup"]
RESULTS = {}


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("parity"))
    scene, sphere, plane, light = su.build()
    addon = su.use_addon()
    addon.register()
    inputs = {}
    yield dict(scene=scene, objects=[sphere, plane], light=light, folder=folder, inputs=inputs)
    addon.unregister()
    print("\nmax relative error per model and engine:")
    for key, value in sorted(RESULTS.items()):
        print(f"  {key}: {value:.2e}")


def _inputs(world, engine):
    if engine not in world["inputs"]:
        world["inputs"][engine] = su.render_inputs(world["scene"], engine, world["objects"], world["folder"])
    return world["inputs"][engine]


def _assign(world, model, preset):
    for o in world["objects"]:
        o.select_set(True)
    bpy.context.view_layer.objects.active = world["objects"][0]
    bpy.ops.oss.assign_material(model=model, preset=preset, mode="exact", light=world["light"].name,
                                replace=True)
    return world["objects"][0].active_material


def _compare(world, engine, model, preset, tag):
    import oss
    inp = _inputs(world, engine)
    px = su.read_combined(su.render(world["scene"], engine, os.path.join(world["folder"], f"{tag}.exr")))
    hit = px[:, 3] > 0.5
    light = world["light"]
    L = light.data.energy * 0.001  # the group's default L_per_W
    want = oss.make_model(model, oss.Material(preset)).radiance(
        inp["P"][hit], inp["N"][hit], inp["T"][hit], inp["V"][hit], tuple(light.matrix_world.translation),
        tuple(light.data.color), L)
    got = px[hit, :3].astype(np.float64)
    N = inp["N"][hit] / np.linalg.norm(inp["N"][hit], axis=1, keepdims=True)
    V = inp["V"][hit] / np.linalg.norm(inp["V"][hit], axis=1, keepdims=True)
    Ld = np.asarray(light.matrix_world.translation) - inp["P"][hit]
    Ld /= np.linalg.norm(Ld, axis=1, keepdims=True)
    cond = (np.abs(np.sum(N * V, 1)) > MIN_COS) & (np.abs(np.sum(N * Ld, 1)) > MIN_COS)
    assert np.all(np.isfinite(got)) and np.all(got >= 0), "non-finite or negative pixels"
    err = np.abs(got - want)[cond]
    rel = float(np.max(err / np.maximum(np.abs(want[cond]), 1e-3)))
    RESULTS[f"{model} {engine} {preset}"] = rel
    assert hit.sum() > 1000 and cond.sum() > 900
    rel_tol = max(REL_TOL, 4.0 * su.compat.film_rounding(engine))
    bad = err > rel_tol * np.abs(want[cond]) + ABS_TOL
    assert not bad.any(), (f"{model} {engine} {preset}: {int(bad.any(axis=1).sum())} pixels off; "
                           f"max rel {rel:.2e} (tolerance {rel_tol:.2e}); "
                           f"first: got {got[cond][bad.any(axis=1)][0]}, core {want[cond][bad.any(axis=1)][0]}")
    return got


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("model", ["brdf", "bssrdf", "oss"])
def test_pixels_match_the_core(world, engine, model, preset):
    _assign(world, model, preset)
    _compare(world, engine, model, preset, f"{model}_{preset}_{engine}")


@pytest.mark.parametrize("engine", ENGINES)
def test_moving_the_light_is_followed(world, engine):
    _assign(world, "oss", "skin1")
    light = world["light"]
    before = _compare(world, engine, "oss", "skin1", f"light_a_{engine}")
    old = tuple(light.location)
    try:
        light.location = (-1.5, -2.0, 1.5)
        bpy.context.view_layer.update()
        after = _compare(world, engine, "oss", "skin1", f"light_b_{engine}")
    finally:
        light.location = old
    assert np.max(np.abs(after - before)) > 1e-2
