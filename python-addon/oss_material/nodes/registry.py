"""Each model's node builder, found from the core's model registry
(oss.MODELS, core/include/oss/model_info.h): the module nodes/<name>.py of
every registered model, with `exact(g, s, p)` (the exact mode's radiance, a
socket) and `scene(g, s, p)` (the scene-lit mode's shader, or (shader,
{EEVEE graph: shader}) on compat.EEVEE_BRANCH). A model that reads the
thickness in the scene-lit mode (MODEL_INFO's reads_thickness) also holds
what decides its EEVEE graph (eevee_graph.py): FAR_SIDE_INPUTS,
far_side_transmittance(native, values, t_mm) and
translucent_without_bake(values)."""

import importlib
import os

from ..native import load as load_native

# The modes, the default first; each model's module has one builder of each name.
MODES = ("scene", "exact")
EEVEE_CHOICE = ("FAR_SIDE_INPUTS", "far_side_transmittance", "translucent_without_bake")


def _load(native, name):
    """The module of model `name`, checked; ImportError naming what is missing."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), name + ".py")
    try:
        module = importlib.import_module("." + name, __package__)
    except ModuleNotFoundError as exc:
        if exc.name != f"{__package__}.{name}":
            raise
        raise ImportError(f"OSS Material: the core registers the model '{name}' (oss.MODELS) but the add-on has "
                          f"no node builder for it: add {path} with {' and '.join(f'{b}(g, s, p)' for b in MODES)}"
                          ) from None
    wanted = MODES + (EEVEE_CHOICE if native.reads_thickness(name, "scene") else ())
    missing = [attr for attr in wanted if not hasattr(module, attr)]
    if missing:
        raise ImportError(f"OSS Material: the node builder {path} of the model '{name}' lacks {', '.join(missing)}")
    return module


def _modules():
    native = load_native()
    return {name: _load(native, name) for name in native.MODELS}


# {model name: its module}, in the registry's order.
MODULES = _modules()


def builder(model, mode):
    """The function that builds `model`'s graph in `mode` ('exact' or 'scene')."""
    return getattr(MODULES[model], mode)
