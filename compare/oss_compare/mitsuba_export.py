"""The comparison's reference scene as Mitsuba 3 reads it (Jakob et al.,
"Mitsuba 3 renderer", 2022), for the cross-check of the Cycles reference
with an independent volumetric path tracer: the evaluated meshes in world
space (an OBJ each, with their smooth normals), the camera, the point lights
as small sphere emitters and the medium of the ground truth (a smooth
dielectric of index eta around a homogeneous, isotropic medium). Runs in
Blender; the description it writes (scene.json) is rendered by
oss_compare.mitsuba_render, which needs no Blender.

Units: a Blender point light of power P and radius r radiates the intensity
P / (4 pi) W/sr (the character's light gives 1 W/m^2 at its orbit from
P = 4 pi R^2), so the sphere emitter of radius r has the radiance
P / (4 pi^2 r^2), whose intensity pi r^2 L is the same."""

import json
import math
import os

import numpy as np


def _write_obj(path, obj, depsgraph):
    """The evaluated mesh of `obj`, triangulated, in world space, with the
    normals of its corners (smooth or flat, as the renderers shade it)."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        if hasattr(mesh, "calc_normals_split"):  # before 4.1 the corner normals are computed on request
            mesh.calc_normals_split()
        mesh.calc_loop_triangles()
        n, m = len(mesh.vertices), len(mesh.loop_triangles)
        co = np.empty(3 * n)
        mesh.vertices.foreach_get("co", co)
        tris = np.empty(3 * m, dtype=np.int64)
        mesh.loop_triangles.foreach_get("vertices", tris)
        normals = np.empty(9 * m)
        mesh.loop_triangles.foreach_get("split_normals", normals)
        world = np.array(obj.matrix_world, dtype=np.float64)
        co = co.reshape(-1, 3) @ world[:3, :3].T + world[:3, 3]
        normals = normals.reshape(-1, 3) @ np.linalg.inv(world[:3, :3])
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
        with open(path, "w") as f:
            f.writelines(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in co)
            f.writelines(f"vn {x:.7g} {y:.7g} {z:.7g}\n" for x, y, z in normals)
            f.writelines(f"f {a + 1}//{3 * k + 1} {b + 1}//{3 * k + 2} {c + 1}//{3 * k + 3}\n"
                         for k, (a, b, c) in enumerate(tris.reshape(-1, 3)))
    finally:
        evaluated.to_mesh_clear()
    return m


def _camera(scene):
    cam = scene.camera
    r = scene.render
    world = np.array(cam.matrix_world, dtype=np.float64)
    axes = world[:3, :3] / np.linalg.norm(world[:3, :3], axis=0)
    width, height = r.resolution_x * r.resolution_percentage // 100, r.resolution_y * r.resolution_percentage // 100
    # Sensor fit AUTO: Blender's angle_x spans the image's longer side.
    fov = math.degrees(cam.data.angle_x)
    return {"origin": world[:3, 3].tolist(), "forward": (-axes[:, 2]).tolist(), "up": axes[:, 1].tolist(),
            "fov": fov, "fov_axis": "x" if width >= height else "y", "width": width, "height": height}


def _lights(scene):
    out = []
    for obj in scene.objects:
        if obj.type != "LIGHT" or obj.hide_render:
            continue
        light = obj.data
        if light.type != "POINT":
            raise ValueError(f"light '{obj.name}' is a {light.type} light: the Mitsuba cross-check takes point lights")
        if light.energy <= 0.0:
            continue
        radius = max(light.shadow_soft_size, 1e-4)  # a 0 radius: a 0.1 mm sphere, not a delta light
        radiance = np.array(light.color) * light.energy / (4.0 * math.pi ** 2 * radius ** 2)
        out.append({"name": obj.name, "center": list(obj.matrix_world.translation), "radius": radius,
                    "radiance": radiance.tolist()})
    return out


def _background(world):
    """The world's flat radiance: its Background node's colour times its
    strength where the world is drawn by its nodes, else world.color (a
    textured world is not a flat colour: refused)."""
    from oss_material import compat
    if world is None:
        return [0.0, 0.0, 0.0]
    if not compat.has_nodes(world):
        return list(world.color)
    output = next((n for n in world.node_tree.nodes if n.type == "OUTPUT_WORLD" and n.is_active_output), None)
    links = output.inputs["Surface"].links if output is not None else ()
    if not links:
        return [0.0, 0.0, 0.0]
    node = links[0].from_node
    if node.type != "BACKGROUND" or node.inputs["Color"].links or node.inputs["Strength"].links:
        raise ValueError(f"world '{world.name}' is not a flat colour: the Mitsuba cross-check takes a Background "
                         f"node of one colour")
    strength = node.inputs["Strength"].default_value
    return [c * strength for c in node.inputs["Color"].default_value[:3]]


def export(scene, objects, optics, mm_per_unit, folder):
    """Writes folder/scene.json and an OBJ per object; returns the
    description. optics: the ground truth's material (sigma_a, sigma_s in
    mm^-1, eta); mm_per_unit converts them to per scene unit."""
    import bpy
    os.makedirs(folder, exist_ok=True)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    meshes = []
    for k, obj in enumerate(objects):
        name = f"mesh{k}.obj"
        triangles = _write_obj(os.path.join(folder, name), obj, depsgraph)
        meshes.append({"object": obj.name, "file": name, "triangles": triangles})
    sigma_a = [a * mm_per_unit for a in optics.sigma_a]
    sigma_s = [s * mm_per_unit for s in optics.sigma_s]
    description = {"camera": _camera(scene), "lights": _lights(scene), "meshes": meshes,
                   "medium": {"eta": optics.eta, "sigma_a": sigma_a, "sigma_s": sigma_s},
                   "background": _background(scene.world)}
    with open(os.path.join(folder, "scene.json"), "w") as f:
        json.dump(description, f, indent=1)
    return description


def render_references(scene, folder, seeds, samples, prefix="reference"):
    """The Cycles reference of the scene as it is set (the worker's
    material and settings) at seeds 1 to `seeds`: folder/PREFIX-SEED.exr,
    the images the cross-check sets against Mitsuba's."""
    from . import worker
    scene.cycles.samples = samples
    for seed in range(1, seeds + 1):
        scene.cycles.seed = seed
        worker._render(scene, os.path.join(folder, f"{prefix}-{seed}.exr"))
