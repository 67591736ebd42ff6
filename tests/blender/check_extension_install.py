"""Installs the extension (Blender 4.2 and later) the way a user does, into a
temporary user folder (BLENDER_USER_RESOURCES), and renders with it:

1. `blender --command extension install-file -r user_default --enable EXT.zip`
   installs it into <tmp>/extensions/user_default/oss_material and enables it
   in <tmp>/config/userpref.blend;
2. a new Blender with those preferences (no --factory-startup, no PYTHONPATH)
   starts with bl_ext.user_default.oss_material enabled, imports the native
   module of its own Python's ABI from the installed folder, assigns OSS Skin1
   to a sphere and renders it in Cycles;
3. the same extension without this Python's module: enabling it fails with
   the one ImportError that names this Blender, its Python, the folder it
   looked in and the package to install.

  blender -b --factory-startup --python-exit-code 1 --python check_extension_install.py -- EXT.zip

On a Blender without extensions (3.4) it prints 'skipped: ...' and exits 0
(CTest counts it as skipped): 3.4 installs the legacy zip
(check_zip_install.py)."""

import importlib
import importlib.machinery
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import install_util  # noqa: E402  (beside this file: bpy only)

MODULE = "bl_ext.user_default.oss_material"
NATIVE = "oss" + importlib.machinery.EXTENSION_SUFFIXES[0]  # this Python's ABI


def run(args, env, expect_ok=True):
    print("check_extension_install:", " ".join(args), flush=True)
    p = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
    if expect_ok and p.returncode != 0:
        raise AssertionError(f"{' '.join(args)} -> {p.returncode}\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return p


def _ours(stdout):
    """The lines of this script's second Blender (not Cycles' progress)."""
    return "\n".join(line for line in stdout.splitlines() if line.startswith(("check_extension_install:", "Info:")))


def user_env(user):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BLENDER_USER_SCRIPTS")}
    env["BLENDER_USER_RESOURCES"] = user
    return env


def install(zip_path, user, enable=True):
    env = user_env(user)
    run([bpy.app.binary_path, "--command", "extension", "install-file", "-r", "user_default",
         *(["--enable"] if enable else []), zip_path], env)
    installed = os.path.join(user, "extensions", "user_default", "oss_material")
    assert os.path.isfile(os.path.join(installed, "blender_manifest.toml")), f"not installed into {installed}"
    assert not os.path.exists(os.path.join(installed, "batch")), "the extension holds the batch tool"
    return installed, env


def driver(zip_path):
    if not hasattr(bpy.utils, "extension_path_user"):  # the extension system (4.2)
        print(f"skipped: extensions need Blender 4.2 or later, this is Blender {bpy.app.version_string} "
              "(it installs the legacy zip: blender.addon_zip_install)")
        return
    assert zip_path and os.path.isfile(zip_path), \
        f"no extension at {zip_path!r}: build the target 'addon' with a Blender 4.2 or later"
    with zipfile.ZipFile(zip_path) as z:
        names = z.namelist()
    assert NATIVE in names, f"{zip_path} has no native module for this Python ({NATIVE}): {names}"
    assert not any(n.startswith(("batch/", "oss_compare/")) for n in names), names
    modules = sorted(n for n in names if n.startswith("oss.") and n.endswith(".so"))
    print(f"check_extension_install: {os.path.basename(zip_path)} carries {', '.join(modules)}")
    keep = tempfile.mkdtemp(prefix="oss-extension-")
    try:
        # 1, 2: install, then render in a Blender that starts with it enabled.
        user = os.path.join(keep, "user")
        installed, env = install(zip_path, user)
        out = run([bpy.app.binary_path, "-b", "--python-exit-code", "1", "--python", os.path.abspath(__file__),
                   "--", "--render", installed, os.path.join(keep, "render.png")], env)
        print(_ours(out.stdout))
        assert "check_extension_install: rendered" in out.stdout
        # 3: the extension without this Python's module.
        stripped = os.path.join(keep, "without_this_abi.zip")
        with zipfile.ZipFile(zip_path) as src, zipfile.ZipFile(stripped, "w") as dst:
            for item in src.infolist():
                if item.filename != NATIVE:
                    dst.writestr(item, src.read(item.filename))
        user2 = os.path.join(keep, "user2")
        installed2, env2 = install(stripped, user2, enable=False)
        out = run([bpy.app.binary_path, "-b", "--python-exit-code", "1", "--python", os.path.abspath(__file__),
                   "--", "--missing", installed2], env2)
        print(_ours(out.stdout))
        assert "check_extension_install: missing module reported" in out.stdout
    except BaseException:
        print(f"check_extension_install: failed; the user folders are kept in {keep}")
        raise
    shutil.rmtree(keep)
    print(f"check_extension_install: installed, enabled, imported {NATIVE}, assigned and rendered from {zip_path}")


def render(installed, png):
    # Enabled at start from the preferences that install-file --enable wrote.
    assert MODULE in bpy.context.preferences.addons, sorted(bpy.context.preferences.addons.keys())
    package = sys.modules[MODULE]
    assert package.__file__.startswith(installed), package.__file__
    native = importlib.import_module(MODULE + ".native").load()
    assert native.__file__ == os.path.join(installed, NATIVE), \
        f"native module not from the extension: {native.__file__}"
    assert "oss" not in sys.modules, "a development module 'oss' was imported"
    sphere = install_util.render_skin1_sphere(png)
    assert sphere.active_material.name.startswith("OSS"), sphere.active_material.name
    pixels = bpy.data.images.load(png).pixels
    centre = pixels[(16 * 32 + 16) * 4:(16 * 32 + 16) * 4 + 3]  # the sphere, seen by the default camera
    assert all(0.0 < c <= 1.0 for c in centre), f"the sphere's pixel is {tuple(centre)}"
    bpy.ops.preferences.addon_disable(module=MODULE)
    assert MODULE not in bpy.context.preferences.addons
    print(f"check_extension_install: rendered {png} with {native.__file__}")


def missing(installed):
    assert MODULE not in bpy.context.preferences.addons, "installed without --enable, yet enabled"
    try:
        importlib.import_module(MODULE).register()
    except ImportError as exc:
        message = str(exc)
    else:
        raise AssertionError("register() did not fail without the native module")
    print("check_extension_install: the message:", message)
    python = f"Python {sys.version_info.major}.{sys.version_info.minor}"
    for part in (f"Blender {bpy.app.version_string}", python, installed, NATIVE, "-extension.zip",
                 "Install from Disk", "make addon"):
        assert part in message, f"{part!r} not in the message"
    print("check_extension_install: missing module reported")


args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if args[:1] == ["--render"]:
    render(args[1], args[2])
elif args[:1] == ["--missing"]:
    missing(args[1])
else:
    driver(args[0] if args else "")
