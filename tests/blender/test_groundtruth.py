"""The comparison's reference medium (oss_compare.worker: Materials._groundtruth
and _configure's reference settings) on this Blender's Cycles, on a sphere:

- lossless: with the volume's absorption taken out, a dielectric sphere of
  scattering medium in a white furnace returns the furnace's radiance (no
  bounce limit, no Filter Glossy: the factory setting roughens the boundary
  after the first scatter and returned 0.68 of it on 3.4, 0.72 on 5.2);
- lit once: the key light reaches the medium by the boundary's shadow rays
  only. Without them, only the boundary's reflection of the light is left
  (measured 5% of the reference on 3.4 and 11% on 5.2, whose point light is
  a sphere; with Filter Glossy, 5.2 counted the refracted paths as glossy,
  which the light's hiding from transmission leaves, and kept 58%).

The sphere is radius 1 with the preset's medium at 2 mm per unit (optical
radius about 2), so that paths end in tens of bounces."""

import bpy
import numpy as np
import pytest

import scene_util as su
from oss_compare import worker

RES, SPP = 32, 32


def _scene(world):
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
    light.energy, light.shadow_soft_size = (0.0 if world else 100.0), 0.3
    key = bpy.data.objects.new("key", light)
    scene.collection.objects.link(key)
    key.location = (2.0, -2.0, 1.5)
    scene.world = bpy.data.worlds.new("world")
    su.compat.enable_nodes(scene.world)
    background = next(n for n in scene.world.node_tree.nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (world, world, world, 1.0)
    background.inputs["Strength"].default_value = 1.0
    scene.render.resolution_x = scene.render.resolution_y = RES
    scene.render.resolution_percentage = 100
    su.compat.set_exr(scene.render.image_settings)
    import oss
    mats = worker.Materials(oss, "skin1", key, 2.0, 0.3, texture=None)
    mat = mats.get("groundtruth")
    sphere.data.materials.append(mat)
    worker._configure(scene, su.compat.CYCLES, "groundtruth", {"groundtruth_samples": SPP, "samples": 1})
    scene.cycles.seed = 1
    return scene, mat


def _mean(scene, path):
    worker._render(scene, path)
    import OpenImageIO as oiio
    px = np.asarray(oiio.ImageBuf(path).get_pixels(oiio.FLOAT))[..., :3]
    return px, float(px.mean())


def test_the_medium_without_absorption_is_lossless_in_a_white_furnace(tmp_path):
    scene, mat = _scene(world=0.5)
    absorb = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeVolumeAbsorption")
    absorb.inputs["Density"].default_value = 0.0
    px, _ = _mean(scene, str(tmp_path / "furnace.exr"))
    inside = px[RES // 2 - 6:RES // 2 + 6, RES // 2 - 6:RES // 2 + 6]  # the sphere's middle, 12x12 pixels
    mean = float(inside.mean())
    print(f"furnace: the sphere's middle {mean:.5f} (pixels {inside.min():.4f} to {inside.max():.4f}), background 0.5")
    assert abs(mean - 0.5) < 0.01


def test_the_key_light_lights_the_medium_by_the_shadow_rays_only(tmp_path):
    scene, mat = _scene(world=0.0)
    _, full = _mean(scene, str(tmp_path / "reference.exr"))
    transparent = next(n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfTransparent")
    for link in list(transparent.inputs["Color"].links):
        mat.node_tree.links.remove(link)
    transparent.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    _, reflection = _mean(scene, str(tmp_path / "reflection.exr"))
    print(f"reference mean {full:.5f}; without its shadow rays {reflection:.5f} ({reflection / full:.3f})")
    assert full > 1e-3
    assert reflection < 0.2 * full
