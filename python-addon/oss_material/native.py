"""The guarded import of the native module `oss` (the C++ core's pybind11
bindings). The packages carry it beside this file, one file per Python ABI
(oss.cpython-311-x86_64-linux-gnu.so, ...-313-..., ...-314-...), and Python
imports the one of its own ABI; a development checkout finds it on PYTHONPATH
(build/plugin). bpy-free: oss-compare's driver imports it outside Blender."""

import importlib.machinery
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def _python():
    return f"Python {sys.version_info.major}.{sys.version_info.minor}"


def _version():
    info = getattr(sys.modules.get(__package__), "bl_info", {}).get("version")
    return ".".join(map(str, info)) if info else "VERSION"


def _help():
    """What is missing, where it was looked for, and what to install."""
    wanted = "oss" + importlib.machinery.EXTENSION_SUFFIXES[0]
    present = sorted(n for n in os.listdir(HERE) if n.startswith("oss.") and n.endswith(".so"))
    looked = (f"looked for {wanted} in {HERE} (there: {', '.join(present) or 'no native module'}) "
              f"and for a module 'oss' on sys.path")
    try:
        import bpy  # noqa: F401  (inside Blender only)
    except ImportError:
        return (f"OSS Material needs its native module 'oss' built for this {_python()} ({sys.executable}): "
                f"{looked}; run 'make' in the project and put <project>/build/plugin on PYTHONPATH "
                f"(build/bin/oss-compare does)")
    from . import compat
    blender = compat.blender_name()
    version = _version()
    # Extensions exist from Blender 4.2 on (bpy.utils.extension_path_user with them).
    if hasattr(bpy.utils, "extension_path_user"):
        package = (f"the extension oss_material-{version}-extension.zip (Edit > Preferences > Get Extensions > "
                   f"Install from Disk; it carries the module for each supported Python)")
    else:
        package = (f"the add-on zip oss_material-{version}.zip (Edit > Preferences > Add-ons > Install...; "
                   f"it carries the module for Debian 12's Python 3.11)")
    return (f"OSS Material needs its native module 'oss' built for this Blender's {_python()} ({blender}): {looked}. "
            f"Install {package}, made by 'make addon' in the project; for development, run 'make' and start "
            f"Blender with --python-use-system-env and PYTHONPATH=<project>/build/plugin")


def load():
    """Returns the `oss` module; raises ImportError with one clear message."""
    try:
        from . import oss as module  # packaged: oss_material/oss.cpython-*.so of this Python's ABI
        return module
    except ImportError as exc:
        packaged = exc
    if os.path.exists(os.path.join(HERE, "oss" + importlib.machinery.EXTENSION_SUFFIXES[0])):
        # This Python's module is there but does not load (a missing library, another build).
        raise ImportError(f"OSS Material: its native module in {HERE} does not load: {packaged}") from None
    try:
        import oss as module  # development: PYTHONPATH=build/plugin
    except ImportError as exc:
        raise ImportError(f"{_help()} ({exc})") from None
    if not hasattr(module, "param_table"):
        raise ImportError(f"{_help()} (the 'oss' found at {getattr(module, '__file__', '?')} is another module)")
    return module
