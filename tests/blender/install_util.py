"""What the install checks (check_zip_install.py, check_extension_install.py)
share. bpy only: it imports neither the add-on nor the native module, since
the installed ones are under test."""

import bpy


def render_skin1_sphere(png):
    """A sphere under the point light "Key" with OSS Skin1 assigned
    (bpy.ops.oss.assign_material, which must finish), rendered 32x32 in
    Cycles (1 sample, no denoising: Debian's Blender has no OpenImageDenoise)
    into `png`; returns the sphere."""
    bpy.ops.mesh.primitive_uv_sphere_add()
    sphere = bpy.context.object
    light = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "POINT"))
    light.location = (2.0, -2.0, 3.0)
    bpy.context.scene.collection.objects.link(light)
    assert bpy.ops.oss.assign_material(model="oss", preset="skin1", light="Key") == {"FINISHED"}
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.render.resolution_x, scene.render.resolution_y = 32, 32
    scene.render.filepath = png
    bpy.ops.render.render(write_still=True)
    return sphere
