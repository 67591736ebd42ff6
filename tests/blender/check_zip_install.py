"""Installs the add-on zip the way a user does (Preferences > Add-ons >
Install) into the user-scripts folder named by BLENDER_USER_SCRIPTS, enables
it, and assigns OSS Skin1 to a mesh and renders it. Run with no PYTHONPATH, so
that the native module inside the zip is the one used:
  BLENDER_USER_SCRIPTS=<tmp> blender -b --factory-startup --python-exit-code 1 \
      --python check_zip_install.py -- <zip>"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import install_util  # noqa: E402  (beside this file: bpy only)

zip_path = sys.argv[sys.argv.index("--") + 1]
user_scripts = os.environ["BLENDER_USER_SCRIPTS"]
assert "oss" not in sys.modules
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
installed = os.path.join(user_scripts, "addons", "oss_material")
assert os.path.isdir(installed), f"not installed into {installed}: {os.listdir(user_scripts)}"
# The batch tool (compare/oss_compare) is not part of the add-on.
assert not os.path.exists(os.path.join(installed, "batch")), "the zip holds the batch tool"
assert not os.path.exists(os.path.join(user_scripts, "addons", "oss_compare")), "the zip holds oss_compare"
bpy.ops.preferences.addon_enable(module="oss_material")
import oss_material  # noqa: E402
assert oss_material.__file__.startswith(installed), oss_material.__file__
from oss_material.native import load  # noqa: E402
native = load()
assert native.__file__.startswith(installed), f"native module not from the zip: {native.__file__}"

png = os.path.join(user_scripts, "render.png")
install_util.render_skin1_sphere(png)
assert os.path.getsize(png) > 0
bpy.ops.preferences.addon_disable(module="oss_material")
print("check_zip_install: installed, enabled, assigned and rendered from", zip_path)
