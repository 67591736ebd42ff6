"""The guarded import of the native module `oss` (the C++ core's pybind11
bindings). Packaged add-ons carry it beside this file; a development checkout
finds it on PYTHONPATH (build/plugin)."""

import sys

_HELP = ("OSS Material needs its native module 'oss' built for this Blender's Python "
         f"{sys.version_info.major}.{sys.version_info.minor}: run 'make' in the project and start Blender with "
         "PYTHONPATH=<project>/build/plugin, or install the zip made by 'make addon'")


def load():
    """Returns the `oss` module; raises ImportError with one clear message."""
    try:
        from . import oss as module  # packaged: oss_material/oss.cpython-*.so
        return module
    except ImportError:
        pass
    try:
        import oss as module  # development: PYTHONPATH=build/plugin
    except ImportError as exc:
        raise ImportError(f"{_HELP} ({exc})") from None
    if not hasattr(module, "param_table"):
        raise ImportError(f"{_HELP} (the 'oss' found at {getattr(module, '__file__', '?')} is another module)")
    return module
