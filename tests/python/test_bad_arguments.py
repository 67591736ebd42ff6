"""Hostile arguments for every public callable of the `oss` module.

For every function, class and method (the table CALLS, checked against
dir(oss) so that a new binding cannot be left out), each argument is spoiled
in turn with each value of its list of bad values while the others stay good;
the call must raise ValueError or TypeError whose message is one line (no
line break of any kind: str.splitlines() gives one line) and names the
argument. Calls with the wrong argument list (missing, extra, unknown or
repeated arguments, a method on the wrong object) must raise a one-line
TypeError too. Every accepted input, the good ones and valid extremes drawn at
random, must give finite output.

The conversion rules (plugin/convert.h): numbers are real Python numbers or
numpy real scalars (not bool, complex, str, bytes, None); flags are bools;
arrays hold numbers of numpy dtype kind i, u or f; names are str, shown
escaped as repr() does.
"""

import math
import re

import numpy as np
import pytest

import oss

nan, inf = math.nan, math.inf

# --- bad values by kind of argument --------------------------------------

NOT_NUMBERS = [None, "1", b"1", 1 + 2j, np.complex128(1.0), True, np.bool_(False), [], [1.0], (1.0, 2.0), {},
               object(), np.array(["1"])]
NUMBER = NOT_NUMBERS
FINITE = NOT_NUMBERS + [nan, inf, -inf]
DISTANCE = NOT_NUMBERS + [nan, -1.0, -1e-300, -inf]
COSINE = NOT_NUMBERS + [nan, inf, -inf, 1.0000001, -1.5]
FLAG = [None, 1, 0, 1.0, np.int64(1), "True", "yes", b"1", [], [True]]
INTEGER = [None, 1.5, 2.0, np.float64(2.0), "1", b"1", True, np.bool_(True), 1 + 2j, [1], 2 ** 70, -2 ** 70]
NAME = [None, 3, 1.5, True, b"oss", ["oss"], ("oss",), {}, "", "no such name", "o\x00ss", "o\nss", "o\u2028ss",
        "o\r\nss", "\\x00"]
TEXT = [None, 3, 1.5, True, b"x", ["x"]]
VECTOR = [None, "abc", b"abc", bytearray(b"abc"), 3, 1.5, 1 + 2j, [], [1, 2], [1, 2, 3, 4], [[1, 2, 3]],
          np.zeros((2, 4)), np.zeros((3, 1)), np.array(["a", "b", "c"]), np.array([b"a", b"b", b"c"]), [1, "2", 3],
          [1, 2 + 1j, 3], np.array([1 + 1j, 0, 0]), [True, False, True], np.array([True, False, True]),
          np.array([1, None, 2], dtype=object), [1, None, 2], {1: 2, 3: 4, 5: 6}, object()]
FINITE_VECTOR = VECTOR + [[nan, 0, 1], [0, inf, 1], [0, 0, -inf], np.array([0.0, nan, 0.0])]
DIRECTION = FINITE_VECTOR + [[0, 0, 0], np.zeros(3), [1e-200, 0, 0], [1e200, 1e200, 0]]
COLOUR = [None, "red", b"abc", 1 + 2j, True, [1, 2], [1, 2, 3, 4], [nan, 0, 0], [-1, 0, 0], [inf, 1, 1], nan, -1.0,
          np.array(["a", "b", "c"]), [1, None, 2], {}, object()]
MATERIAL = [None, 3, "skin1", {}, [], oss.Light(), b"skin1"]

N_POINTS = 4


def _arrays(n=N_POINTS, seed=0):
    rng = np.random.default_rng(seed)

    def unit():
        v = rng.normal(size=(n, 3))
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    return rng.uniform(-1, 1, size=(n, 3)), unit(), unit(), unit()


P_GOOD, N_GOOD, T_GOOD, V_GOOD = _arrays()


def _with_row(a, row, value):
    a = np.array(a, dtype=float)
    a[row] = value
    return a


# Bad (n, 3) / (3,) point arrays, for any of P, N, T, V.
POINTS = [None, "abc", b"abc", 3, 1.5, True, [], [[1, 2]], np.zeros((N_POINTS, 4)), np.zeros((N_POINTS, 3, 1)),
          np.zeros(4), np.zeros((N_POINTS + 1, 3)), np.array(["a", "b", "c"]), np.zeros((N_POINTS, 3), complex),
          np.ones((N_POINTS, 3), bool), np.ones((N_POINTS, 3), dtype=object), [[1, 2, 3], [4, 5]], {},
          np.array(["1", "2", "3"]), [[1, 2, "3"]]]
FINITE_POINTS = POINTS + [_with_row(P_GOOD, 2, (nan, 0, 0)), _with_row(P_GOOD, 0, (0, inf, 0)), [nan, 0, 0],
                          [0, 0, -inf]]
DIRECTION_POINTS = FINITE_POINTS + [_with_row(N_GOOD, 3, 0.0), [0, 0, 0], _with_row(N_GOOD, 1, (1e-200, 0, 0))]
IRRADIANCE = FINITE_POINTS + [_with_row(np.ones((N_POINTS, 3)), 1, (0, -1e-9, 0)), [-1.0, 0, 0],
                              np.ones((N_POINTS - 1, 3))]
THICKNESS = ["x", b"x", True, [True] * N_POINTS, [1 + 1j] * N_POINTS, np.zeros((N_POINTS, 1)), np.zeros(N_POINTS - 1),
             nan, inf, -inf, -1.0, [0, 0, nan, 0], [0, 0, 0, -1e-9], [inf] * N_POINTS, np.array(["a"] * N_POINTS), {},
             object()]
VISIBILITY = ["abc", b"ab", True, np.ones((N_POINTS, 3)), np.ones(3), np.ones((N_POINTS, 2, 1)), [nan, 1.0],
              [2.0, 1.0], [-0.1, 1.0], [1.0000001, 1.0], np.full((N_POINTS, 2), inf), np.ones((N_POINTS, 2), complex),
              [True, False], {}, object(), _with_row(np.ones((N_POINTS, 2)), 2, (1.0, nan))]
LIGHTS = [None, 3, "abc", b"ab", oss.Light(), [1], [oss.Light(), "x"], [None], {}, (oss.Material(),),
          [oss.Light(power=nan)], [oss.Light(color=(1, -1, 1))], iter([oss.Light()])]
# Bad (n, 3) arrays of the thickness bake (non-finite ones of 3 rows: the
# good mesh has 3 vertices, 1 origin and 1 normal).
ARRAY_N3 = [None, "abc", b"abc", 3, [], [0, 0, 0], [[0, 0]], np.zeros((3, 4)), np.zeros((3, 3), complex),
            np.ones((3, 3), bool), np.array([["a", "b", "c"]]), [[0, 0, 0], [1, 1]], {}]
NONFINITE_N3 = [[[nan, 0, 0]] * 3, [[0, inf, 0]] * 3, [[0, 0, 0], [1, 0, 0], [0, -inf, 0]]]
TRIANGLES = [None, "abc", b"abc", 3, [[0, 1.0, 2]], [[0, 1, 9]], [[0, -1, 2]], [0, 1, 2], np.ones((1, 3), bool),
             np.zeros((1, 3), complex), [[0, 1, 2, 3]], np.array([["0", "1", "2"]]), [], {}]


def _param_bad(row):
    """Bad values of one table parameter, whatever its type."""
    name, kind = row["name"], row["type"]
    if kind == "float":
        above = row["max"] * (1 + 1e-15) if row["max"] else 1e-300
        below = row["min"] - max(abs(row["min"]) * 1e-15, 1e-300)
        return [None, "1", b"1", 1 + 2j, np.complex128(1), True, nan, inf, -inf, above, below, [1, 2], {}, object(),
                "\x00"]
    if kind == "color":
        return COLOUR + [row["max"] * 2 + 1]
    if kind == "enum":
        return [None, "nope", "", "orig\x00inal", "a\nb", 1.5, -1, 99, True, [1, 2, 3], b"original", 1 + 2j, nan]
    assert kind == "bool", name
    return [None, "yes", "", 0.5, 2, -1, 1 + 2j, [1, 2, 3], b"true", nan, "tr\x00ue"]


TABLE = {row["name"]: row for row in oss.param_table()}

# --- the table of callables ----------------------------------------------


class Call:
    """A callable with good keyword arguments and, per argument, bad values;
    `names`: the fragments any of which the message must contain for that
    argument (the argument's name by default)."""

    def __init__(self, fn, good, bad, names=None):
        self.fn, self.good, self.bad, self.names = fn, good, bad, names or {}


def _model(name, preset="skin1"):
    return oss.make_model(name, oss.Material(preset))


def _light_list():
    return [oss.Light("point", position=(0.5, 0.3, 2.0), power=300.0), oss.Light("sun", direction=(0, 0, -1))]


POINT_ARGS = dict(P=P_GOOD, N=N_GOOD, T=T_GOOD, V=V_GOOD)
PARAM_NAMES = {"name": ("name", "parameter")}

CALLS = {
    # The free formulas (bind_formulas.cpp).
    "P": Call(lambda **k: oss.P(**k), dict(g=0.3), dict(g=FINITE + [1.0000001, -1.0000001])),
    "Fdr": Call(lambda **k: oss.Fdr(**k), dict(eta=1.3), dict(eta=FINITE + [0.0, 3.5000001])),
    "fresnel_dielectric": Call(lambda **k: oss.fresnel_dielectric(**k), dict(cos_i=0.5, eta=1.3),
                               dict(cos_i=COSINE, eta=FINITE + [0.0])),
    "fresnel_transmittance": Call(lambda **k: oss.fresnel_transmittance(**k),
                                  dict(cos_i=0.5, eta=1.3, fresnel="schlick"),
                                  dict(cos_i=COSINE, eta=FINITE, fresnel=NAME + [2, 1.5])),
    "f_ward": Call(lambda **k: oss.f_ward(**k),
                   dict(N=(0, 0, 1), T=(1, 0, 0), L=(0.5, 0, 0.8), V=(-0.5, 0, 0.8), alpha_x=0.1, alpha_y=0.3,
                        rho_s=1.0, ward_variant="balanced"),
                   dict(N=DIRECTION, T=FINITE_VECTOR, L=DIRECTION, V=DIRECTION, alpha_x=FINITE + [0.0, 1.5],
                        alpha_y=FINITE + [-1.0], rho_s=FINITE + [1.0000001], ward_variant=NAME)),
    "R_d": Call(lambda **k: oss.R_d(**k), dict(r=1.0, sigma_a=(0.032, 0.17, 0.48), sigma_s=(0.74, 0.88, 1.01), eta=1.3),
                dict(r=[None, "1", b"1", 1 + 2j, True, {}, object(), nan, -1.0, -inf, [-1.0], [0.0, nan],
                        np.zeros((2, 2)), np.array(["a"]), [1 + 1j], [True, False], [[1.0]]],
                     sigma_a=COLOUR, sigma_s=COLOUR, eta=FINITE)),
    "R_d_total": Call(lambda **k: oss.R_d_total(**k), dict(sigma_a=0.1, sigma_s=1.0, eta=1.3),
                      dict(sigma_a=COLOUR, sigma_s=COLOUR, eta=FINITE)),
    "S_d": Call(lambda **k: oss.S_d(**k), dict(r=1.0, cos_i=0.5, cos_o=0.7, sigma_a=0.1, sigma_s=1.0, eta=1.3,
                                               fresnel="exact"),
                dict(r=DISTANCE, cos_i=COSINE, cos_o=COSINE, sigma_a=COLOUR, sigma_s=COLOUR, eta=FINITE,
                     fresnel=NAME)),
    "dipole_constants": Call(lambda **k: oss.dipole_constants(**k), dict(sigma_a=0.1, sigma_s=1.0, eta=1.3),
                             dict(sigma_a=COLOUR, sigma_s=COLOUR, eta=FINITE)),
    "mean_free_path": Call(lambda **k: oss.mean_free_path(**k), dict(sigma_a=0.1, sigma_s=1.0),
                           dict(sigma_a=COLOUR, sigma_s=COLOUR)),
    "mean_free_path_coefficients": Call(lambda **k: oss.mean_free_path_coefficients(**k),
                                        dict(mean_free_path=(1.0, 2.0, 3.0), albedo=(0.5, 0.9, 0.0)),
                                        dict(mean_free_path=FINITE_VECTOR + [[0, 1, 1], [1, -1, 1]],
                                             albedo=FINITE_VECTOR + [[1, 0.5, 0.5], [0.5, -0.1, 0.5]])),
    "f_d": Call(lambda **k: oss.f_d(**k), dict(sigma_a=0.1, sigma_s=1.0, g=0.2, d=0.5, eta_t=1.3, eta_b=1.4),
                dict(sigma_a=COLOUR, sigma_s=COLOUR, g=FINITE + [1.0000001], d=FINITE + [-1.0], eta_t=FINITE,
                     eta_b=FINITE)),
    "f_d_exact": Call(lambda **k: oss.f_d_exact(**k),
                      dict(sigma_a=0.1, sigma_s=1.0, g=0.2, d=0.5, eta_t=1.3, eta_b=1.4),
                      dict(sigma_a=COLOUR, sigma_s=COLOUR, g=FINITE, d=FINITE + [-1.0], eta_t=FINITE,
                           eta_b=FINITE)),
    "translucency": Call(lambda **k: oss.translucency(**k), dict(dL=1.0, rho_ts=0.01, dL_min=0.5),
                         dict(dL=DISTANCE, rho_ts=FINITE + [-1.0], dL_min=FINITE + [0.0])),
    # The table, the presets, the models (bind_models.cpp).
    "param_table": Call(lambda **k: oss.param_table(**k), {}, {}),
    "presets": Call(lambda **k: oss.presets(**k), {}, {}),
    "make_model": Call(lambda **k: oss.make_model(**k), dict(model="oss", material=oss.Material()),
                       dict(model=NAME + ["phong", "OSS"], material=MATERIAL)),
    "Material": Call(lambda **k: oss.Material(**k), dict(preset="skin1"),
                     dict(preset=[3, 1.5, True, b"skin1", ["skin1"], "", "skin9", "sk\x00in1", "skin1\n", {}])),
    "Material.get": Call(lambda **k: oss.Material().get(**k), dict(name="eta"),
                         dict(name=NAME + ["sigma_x", "ETA"]), PARAM_NAMES),
    "Material.set": Call(lambda **k: oss.Material().set(**k), dict(name="eta", value=1.4),
                         dict(name=NAME + ["sigma_x"], value=_param_bad(TABLE["eta"])),
                         {"name": ("name", "parameter"), "value": ("eta",)}),
    "Material.to_dict": Call(lambda **k: oss.Material().to_dict(**k), {}, {}),
    "Material.__repr__": Call(lambda **k: oss.Material().__repr__(**k), {}, {}),
    # The scene's lights (bind_lights.cpp). Light() takes NaN and negative
    # values on purpose (problem() names them), but not wrong types.
    "Light": Call(lambda **k: oss.Light(**k),
                  dict(type="spot", position=(0, 0, 1), direction=(0, 0, -1), color=(1, 1, 1), power=10.0,
                       spot_size=1.0, spot_blend=0.2),
                  dict(type=NAME + ["area", "Point"], position=VECTOR, direction=VECTOR, color=VECTOR,
                       power=NOT_NUMBERS, spot_size=NOT_NUMBERS, spot_blend=NOT_NUMBERS)),
    "Light.problem": Call(lambda **k: oss.Light().problem(**k), dict(name="Key"), dict(name=TEXT)),
    "Light.sample": Call(lambda **k: oss.Light().sample(**k), dict(P=(0, 0, 0), N=(0, 0, 1)),
                         dict(P=FINITE_VECTOR, N=DIRECTION)),
    "Light.__repr__": Call(lambda **k: oss.Light().__repr__(**k), {}, {}),
    # The GLSL generator (bind_glsl.cpp).
    "generate_glsl": Call(lambda **k: oss.generate_glsl(**k),
                          dict(model="oss", material=oss.Material(), target="gles300", uniforms=True, isotropic=False,
                               light="point", lights=0, thickness=True, precision="mediump", snippet=True,
                               name="Skin", ocio_view=None, ocio_config=None),
                          dict(model=NAME + ["phong"], material=MATERIAL, target=NAME + ["gles200"], uniforms=FLAG,
                               isotropic=FLAG, light=NAME + ["spot"], lights=INTEGER + [-1, 17],
                               thickness=FLAG, precision=NAME + ["lowp"], snippet=FLAG, name=TEXT,
                               ocio_view=TEXT[1:] + ["Sta\x00ndard", "a\nb"],
                               ocio_config=TEXT[1:] + ["/tmp/a\x00b", "a\nb"])),
    "generate_glsl_library": Call(
        lambda **k: oss.generate_glsl_library(**k),
        dict(materials=[dict(model="oss", material=oss.Material(), name="Skin", uniforms=True, isotropic=True)],
             target="gles300", light="point", lights=0, thickness=True, precision="mediump", snippet=True,
             refuse_clashes=False),
        dict(materials=[None, 3, "skin1", b"x", {}, [], [3], [{}], [dict(model="oss")],
                        [dict(model="phong", material=oss.Material())], [dict(model=3, material=oss.Material())],
                        [dict(model="oss", material="skin1")], [dict(model="oss", material=oss.Material(), name=3)],
                        [dict(model="oss", material=oss.Material(), uniforms=1)],
                        [dict(model="oss", material=oss.Material(), colour=1)],
                        [dict(model="oss", material=oss.Material(), **{"a\nb": 1})]],
             target=NAME + ["gles200"], light=NAME + ["spot"], lights=INTEGER + [-1, 17], thickness=FLAG,
             precision=NAME + ["lowp"], snippet=FLAG, refuse_clashes=FLAG)),
    "shader_inputs": Call(lambda **k: oss.shader_inputs(**k), dict(model="bssrdf", material=oss.Material(), lights=2),
                          dict(model=NAME, material=MATERIAL, lights=INTEGER + [-1, 17])),
    # The thickness bake (bind_thickness.cpp).
    "bake_thickness": Call(lambda **k: oss.bake_thickness(**k),
                           dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]],
                                origins=[[0.2, 0.2, 0]], normals=[[0, 0, 1]], cone_angle=10.0, rays=4,
                                max_distance=3.0, seed=7),
                           dict(vertices=ARRAY_N3 + NONFINITE_N3, triangles=TRIANGLES,
                                origins=ARRAY_N3 + [[[nan, 0, 0]], [[0, 0, inf]]],
                                normals=ARRAY_N3 + [[[0, 0, 0]], [[nan, 0, 1]], [[0, 0, 1], [0, 0, 1]]],
                                cone_angle=FINITE + [-1.0, 90.0], rays=INTEGER + [0, 4097],
                                max_distance=FINITE + [-1.0], seed=INTEGER + [-1, 2 ** 64])),
    "validate_thickness_options": Call(lambda **k: oss.validate_thickness_options(**k),
                                       dict(cone_angle=10.0, rays=4, max_distance=3.0, seed=7),
                                       dict(cone_angle=FINITE + [-1.0, 89.0000001], rays=INTEGER + [0, 4097],
                                            max_distance=FINITE + [-1.0], seed=INTEGER + [-1, 2 ** 64])),
}

for _cls in ("BrdfModel", "BssrdfModel", "OssModel"):
    _name = {"BrdfModel": "brdf", "BssrdfModel": "bssrdf", "OssModel": "oss"}[_cls]
    CALLS[_cls] = Call(lambda _c=_cls, **k: getattr(oss, _c)(**k), dict(material=oss.Material("skin1")),
                       dict(material=MATERIAL))
    CALLS[_cls + ".radiance"] = Call(
        lambda _n=_name, **k: _model(_n).radiance(**k),
        dict(POINT_ARGS, light_position=(0.3, 0.2, 1.5), light_color=(1.0, 0.9, 0.8), L=2.0,
             thickness=np.full(4, 1e-3)),
        dict(P=FINITE_POINTS, N=DIRECTION_POINTS, T=FINITE_POINTS, V=DIRECTION_POINTS,
             light_position=FINITE_VECTOR, light_color=FINITE_VECTOR + [[1, -1, 1]], L=FINITE + [-1.0],
             thickness=THICKNESS),
        {"L": ("L",)})
    CALLS[_cls + ".radiance_lit"] = Call(
        lambda _n=_name, **k: _model(_n).radiance_lit(**k),
        dict(POINT_ARGS, lights=_light_list(), visibility=np.full((N_POINTS, 2), 0.5), thickness=[0.0, 1e-3, 2e-3, 0.0],
             skip_invalid=False),
        dict(P=FINITE_POINTS, N=DIRECTION_POINTS, T=FINITE_POINTS, V=DIRECTION_POINTS, lights=LIGHTS,
             visibility=VISIBILITY, thickness=THICKNESS, skip_invalid=FLAG))
    CALLS[_cls + ".radiance_ambient"] = Call(
        lambda _n=_name, **k: _model(_n).radiance_ambient(**k),
        dict(POINT_ARGS, E_front=np.full((N_POINTS, 3), 0.5), E_back=(0.1, 0.2, 0.3), thickness=[0.0, 1e-3, 2e-3, 0.0]),
        dict(P=FINITE_POINTS, N=DIRECTION_POINTS, T=FINITE_POINTS, V=DIRECTION_POINTS, E_front=IRRADIANCE,
             E_back=IRRADIANCE, thickness=THICKNESS))

if hasattr(oss, "reads_thickness"):  # a fact of the GLSL layer (bind_facts.cpp)
    CALLS["reads_thickness"] = Call(lambda **k: oss.reads_thickness(**k), dict(model="bssrdf", mode="scene"),
                                    dict(model=NAME, mode=NAME + ["lit"]))

# Preset files (bind_preset_file.cpp): a good file to read, and a folder to write into.
import atexit  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
_PRESET_DIR = tempfile.mkdtemp(prefix="oss-bad-arguments-")
atexit.register(shutil.rmtree, _PRESET_DIR, True)
_PRESET_PATH = f"{_PRESET_DIR}/good.json"
oss.save_preset_file(_PRESET_PATH, oss.Material("skin1"), "oss")
PATH = [None, 3, 1.5, b"good.json", ["good.json"], "", f"{_PRESET_DIR}/none.json", "go\x00od.json", "go\nod.json"]
FIT = [3, "{}", [1], {"a": nan}, {"a": object()}, {1j: 1}]
PRESET_ARGS = dict(material=oss.Material("skin1"), model="oss", mode="exact", name="fitted", base_preset="skin1",
                   fit={"train_error": 0.5})
PRESET_BAD = dict(material=MATERIAL, model=NAME + ["phong"], mode=NAME + ["lit"], name=[None, 3, b"n", ["n"]],
                  base_preset=[3, b"skin1", "", "skin9", "skin1\n"], fit=FIT)
PATH_NAMES = {"path": ("path", "preset file")}
CALLS["load_preset_file"] = Call(lambda **k: oss.load_preset_file(**k), dict(path=_PRESET_PATH), dict(path=PATH),
                                 PATH_NAMES)
CALLS["Material.from_file"] = Call(lambda **k: oss.Material.from_file(**k), dict(path=_PRESET_PATH),
                                   dict(path=PATH), PATH_NAMES)
CALLS["save_preset_file"] = Call(lambda **k: oss.save_preset_file(**k),
                                 dict(path=f"{_PRESET_DIR}/saved.json", **PRESET_ARGS),
                                 dict(path=PATH[:6] + PATH[7:], **PRESET_BAD) | {"name": [3, b"n", ["n"]]},
                                 PATH_NAMES)
CALLS["PresetFile"] = Call(lambda **k: oss.PresetFile(**k), dict(PRESET_ARGS), dict(PRESET_BAD))
CALLS["PresetFile.__repr__"] = Call(lambda **k: oss.load_preset_file(_PRESET_PATH).__repr__(**k), {}, {})
# The file writer (bind_files.cpp): files written into the same folder.
FILE_PATH = [None, 3, 1.5, b"x.frag", ["x.frag"], "", "go\x00od", "go\nod", f"{_PRESET_DIR}/folder/"]
DATA = [None, 3, 1.5, ["x"], memoryview(b"x"), object()]
CALLS["write_file_atomic"] = Call(lambda **k: oss.write_file_atomic(**k),
                                  dict(path=f"{_PRESET_DIR}/written.frag", data="void main() {}\n"),
                                  dict(path=FILE_PATH, data=DATA))
CALLS["write_file_set"] = Call(lambda **k: oss.write_file_set(**k),
                               dict(files=[(f"{_PRESET_DIR}/set.frag", "a"), (f"{_PRESET_DIR}/set.vert", b"b")]),
                               dict(files=[None, 3, "x", (("x",),), [(3, b"x")], [["x", b"x"]], [("x", 3)],
                                           [(f"{_PRESET_DIR}/folder/", b"x")]]))

_FIT_POINTS = dict(POINT_ARGS, target=np.full((N_POINTS, 3), 0.1), lights=_light_list(),
                   visibility=np.full((N_POINTS, 2), 0.5), thickness=[0.0, 1e-3, 2e-3, 0.0])
CALLS["fit"] = Call(
    lambda **k: oss.fit(**k),
    dict(model="oss", material=oss.Material("skin1"), **_FIT_POINTS, free=["rho_d", "rho_ts"], mode="scene",
         light_position=None, light_color=(1.0, 1.0, 1.0), L=1.0, loss="huber", loss_scale=0.05, exposure=1.0,
         gain=1.0, max_iterations=2, threads=1, block_size=2, function_tolerance=1e-8, parameter_tolerance=1e-8,
         gradient_tolerance=1e-10, verbose=False),
    dict(model=NAME + ["phong"], material=MATERIAL, P=FINITE_POINTS, N=DIRECTION_POINTS, T=FINITE_POINTS,
         V=DIRECTION_POINTS, target=FINITE_POINTS, lights=LIGHTS, visibility=VISIBILITY, thickness=THICKNESS,
         free=[3, "rho_d", b"x", [3], ["nope"], [], ["rho_d", "rho_d"], ["a\x00b"]], mode=NAME + ["lit"],
         light_position=FINITE_VECTOR[1:], light_color=VECTOR[1:] + [[1, 0, 0]], L=FINITE + [2.0],
         loss=NAME + ["l2"], loss_scale=FINITE + [0.0, -1.0], exposure=FINITE + [0.0], gain=FINITE + [0.0],
         max_iterations=INTEGER + [-1], threads=INTEGER + [-1], block_size=INTEGER + [0],
         function_tolerance=FINITE + [-1.0], parameter_tolerance=FINITE + [-1.0], gradient_tolerance=FINITE,
         verbose=FLAG),
    {"free": ("free",)})
CALLS["fit_errors"] = Call(
    lambda **k: oss.fit_errors(**k),
    dict(model="oss", material=oss.Material("skin1"), **_FIT_POINTS, mode="scene", light_position=None,
         light_color=(1.0, 1.0, 1.0), L=1.0, gain=1.0, exposure=1.0, threads=1),
    dict(model=NAME, material=MATERIAL, P=FINITE_POINTS, N=DIRECTION_POINTS, T=FINITE_POINTS, V=DIRECTION_POINTS,
         target=FINITE_POINTS, lights=LIGHTS, visibility=VISIBILITY, thickness=THICKNESS, mode=NAME,
         light_position=FINITE_VECTOR[1:], light_color=VECTOR[1:], L=FINITE, gain=FINITE + [-1.0],
         exposure=FINITE + [0.0], threads=INTEGER + [-1]))
CALLS["fit_parameters"] = Call(lambda **k: oss.fit_parameters(**k), dict(model="bssrdf", mode="exact"),
                               dict(model=NAME, mode=NAME + ["lit"]))

CONTROL = re.compile("[\x00-\x1f\x7f\x85\u2028\u2029]")  # what a one-line message must escape

# --- helpers -------------------------------------------------------------

LINE_BREAK = re.compile("[\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029]")


def _shown(v):
    """A short, one-line label for a parametrize id."""
    r = repr(v) if not isinstance(v, np.ndarray) else f"array{v.shape}{v.dtype}"
    return r if len(r) < 40 else r[:37] + "..."


def _assert_one_line_naming(exc, fragments):
    msg = str(exc)
    assert msg and not LINE_BREAK.search(msg), f"message of {len(msg.splitlines())} lines: {msg!r}"
    assert "incompatible function arguments" not in msg and "incompatible constructor" not in msg, msg
    assert any(f in msg for f in fragments), f"{fragments} not in {msg!r}"


def _finite(value, where):
    """Every number in a result (floats, tuples, dicts, arrays) is finite."""
    if isinstance(value, dict):
        for k, v in value.items():
            _finite(v, f"{where}[{k!r}]")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _finite(v, f"{where}[{i}]")
    elif isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            assert np.all(np.isfinite(value)), f"{where}: non-finite values {value}"
    elif isinstance(value, (float, np.floating)):
        assert math.isfinite(value), f"{where} = {value}"


def _bad_cases():
    for func, call in CALLS.items():
        for arg, values in call.bad.items():
            for i, v in enumerate(values):
                yield pytest.param(func, arg, i, id=f"{func}-{arg}-{i}-{_shown(v)}")


# --- the tests -----------------------------------------------------------


def _public_callables():
    out = set()
    for name in dir(oss):
        if name.startswith("_"):
            continue
        obj = getattr(oss, name)
        if isinstance(obj, type):
            out.add(name)
            for attr, member in vars(obj).items():
                if (not attr.startswith("_") or attr == "__repr__") and callable(member) and not isinstance(
                        member, property):
                    out.add(f"{name}.{attr}")
        elif callable(obj):
            out.add(name)
    return out


def test_every_public_callable_is_in_the_table():
    public = _public_callables()
    assert public - set(CALLS) == set(), "add these to CALLS"
    assert set(CALLS) - public == set(), "these are gone from the module"


@pytest.mark.parametrize("func", sorted(CALLS))
def test_good_arguments_give_finite_results(func):
    call = CALLS[func]
    _finite(call.fn(**call.good), func)


@pytest.mark.parametrize("func, arg, index", list(_bad_cases()))
def test_bad_argument_gives_one_line_naming_it(func, arg, index):
    call = CALLS[func]
    value = call.bad[arg][index]
    kwargs = dict(call.good)
    kwargs[arg] = value
    with pytest.raises((ValueError, TypeError)) as err:
        result = call.fn(**kwargs)
        pytest.fail(f"{func}({arg}={value!r}) was accepted and gave {result!r}")
    _assert_one_line_naming(err.value, call.names.get(arg, (arg,)))
    if isinstance(value, str) and CONTROL.search(value):
        # A message that quotes the value shows all of it, escaped as repr()
        # does: not cut at a NUL, not split at a line break.
        head = value[:CONTROL.search(value).start()]
        if head and "'" + head in str(err.value):
            assert "'" + repr(value)[1:-1] + "'" in str(err.value), str(err.value)


@pytest.mark.parametrize("func, arg", [(f, a) for f, c in CALLS.items() for a in c.bad])
def test_bad_argument_given_by_position(func, arg):
    """The same for an argument given by position (an object() of no use to any argument)."""
    call = CALLS[func]
    names = list(call.good)  # in the binding's order
    args = [call.good[n] for n in names]
    args[names.index(arg)] = object()
    with pytest.raises((ValueError, TypeError)) as err:
        _positional(func)(*args)
    _assert_one_line_naming(err.value, call.names.get(arg, (arg,)))


def _positional(func):
    """The binding itself, for positional calls."""
    if "." not in func:
        return getattr(oss, func)
    cls, method = func.split(".")
    obj = {"BrdfModel": _model("brdf"), "BssrdfModel": _model("bssrdf"), "OssModel": _model("oss"),
           "Material": oss.Material(), "Light": oss.Light()}[cls]
    return getattr(obj, method)


@pytest.mark.parametrize("name", sorted(TABLE))
def test_bad_material_parameters(name):
    """Material(**{name: bad}) and material.name = bad, for every table row."""
    for value in _param_bad(TABLE[name]):
        with pytest.raises((ValueError, TypeError)) as err:
            oss.Material(**{name: value})
        _assert_one_line_naming(err.value, (f"'{name}'",))
        m = oss.Material()
        before = m.get(name)
        with pytest.raises((ValueError, TypeError)) as err:
            setattr(m, name, value)
        _assert_one_line_naming(err.value, (f"'{name}'",))
        assert m.get(name) == before


@pytest.mark.parametrize("key", ["a\x00b", "sigma_x", "Eta", "eta\n", "\u2028", "x\\y"])
def test_unknown_material_keywords_are_shown_escaped(key):
    with pytest.raises(ValueError) as err:
        oss.Material(**{key: 1.0})
    _assert_one_line_naming(err.value, (repr(key)[1:-1],))


def test_empty_preset_is_an_error_and_none_the_defaults():
    with pytest.raises(ValueError) as err:
        oss.Material("")
    _assert_one_line_naming(err.value, ("preset",))
    assert "skin1" in str(err.value)  # the presets are listed
    assert oss.Material().to_dict() == oss.Material(None).to_dict() == oss.Material(preset=None).to_dict()


def test_out_of_range_values_show_enough_digits():
    # %.6g would print 1.0000001 as "1", contradicting "expected -1 <= g <= 1".
    with pytest.raises(ValueError, match=r"'g' = 1\.0000001 is out of range"):
        oss.P(g=1.0000001)
    with pytest.raises(ValueError, match=r"'eta' = 3\.5000000000000004 is out of range"):
        oss.Material(eta=math.nextafter(3.5, 4.0))
    with pytest.raises(ValueError, match=r"L \(light intensity\) = -1e-07:"):
        oss.OssModel(oss.Material()).radiance((0, 0, 0), (0, 0, 1), (1, 0, 0), (0, 0, 1), (0, 0, 1), L=-1e-7)


def test_rows_are_named():
    mdl = oss.OssModel(oss.Material())
    with pytest.raises(ValueError, match=r"^P\[2\] = \(nan, 0, 0\): expected finite numbers$"):
        mdl.radiance(_with_row(P_GOOD, 2, (nan, 0, 0)), N_GOOD, T_GOOD, V_GOOD, (0, 0, 1))
    with pytest.raises(ValueError, match=r"^N\[3\] = \(0, 0, 0\): expected a direction"):
        mdl.radiance(P_GOOD, _with_row(N_GOOD, 3, 0.0), T_GOOD, V_GOOD, (0, 0, 1))
    with pytest.raises(ValueError, match=r"^thickness\[1\] = -1: expected a finite thickness >= 0"):
        mdl.radiance(P_GOOD, N_GOOD, T_GOOD, V_GOOD, (0, 0, 1), thickness=[0, -1, 0, 0])
    with pytest.raises(ValueError, match=r"^visibility\[2, 1\] = nan: expected 0 <= visibility <= 1$"):
        mdl.radiance_lit(P_GOOD, N_GOOD, T_GOOD, V_GOOD, _light_list(),
                         visibility=_with_row(np.ones((N_POINTS, 2)), 2, (1.0, nan)))
    with pytest.raises(ValueError, match=r"^r\[1\] = -1: expected a distance r >= 0 \(mm\)$"):
        oss.R_d([0.0, -1.0])
    # Rows are checked in chunks beside the evaluation: the first bad row of
    # the batch is named, whichever array holds it.
    P, N, T, V = _arrays(5000, seed=2)
    P[4321, 1], N[3001] = inf, 0.0
    for lit in (False, True):
        with pytest.raises(ValueError, match=r"^N\[3001\] = \(0, 0, 0\)"):
            if lit:
                mdl.radiance_lit(P, N, T, V, _light_list())
            else:
                mdl.radiance(P, N, T, V, (0, 0, 1))
    N[3001] = (0, 0, 1)
    with pytest.raises(ValueError, match=r"^P\[4321\] = \(.*, inf, .*\): expected finite numbers$"):
        mdl.radiance(P, N, T, V, (0, 0, 1))
    with pytest.raises(ValueError, match=r"^thickness\[4000\] = nan"):
        mdl.radiance(P[:4321], N[:4321], T[:4321], V[:4321], (0, 0, 1),
                     thickness=_with_row(np.zeros(4321), 4000, nan))


def test_a_zero_tangent_is_accepted():
    # make_tangent_frame (oss/ward.h) documents its fallback for a zero T or
    # one parallel to N: such a T is accepted, and gives finite values.
    for model in oss.MODELS:
        mdl = _model(model)
        for T in ((0, 0, 0), (0, 0, 5)):
            _finite(mdl.radiance((0, 0, 0), (0, 0, 1), T, (0.3, 0, 0.9), (0.5, 0, 1)), model)
            _finite(mdl.radiance_lit((0, 0, 0), (0, 0, 1), T, (0.3, 0, 0.9), _light_list()), model)
    _finite(oss.f_ward(N=(0, 0, 1), T=(0, 0, 0), L=(0.5, 0, 0.8), V=(-0.5, 0, 0.8)), "f_ward")


CALL_ERRORS = [
    (lambda: oss.P(0.1, 0.2), "P()", "positional"),
    (lambda: oss.P(gg=1.0), "P()", "'gg'"),
    (lambda: oss.P(0.1, g=0.2), "P()", "'g'"),
    (lambda: oss.f_ward(), "f_ward()", "'N'"),
    (lambda: oss.R_d(sigma_a=0.1), "R_d()", "'r'"),
    (lambda: oss.param_table(1), "param_table()", "positional"),
    (lambda: oss.Material("skin1", "skin2"), "Material()", "positional"),
    (lambda: oss.OssModel(), "OssModel()", "'material'"),
    (lambda: oss.OssModel(oss.Material(), 2), "OssModel()", "positional"),
    (lambda: oss.OssModel(oss.Material()).radiance(P_GOOD), "OssModel.radiance()", "'N'"),
    (lambda: oss.OssModel.radiance(3, P_GOOD, N_GOOD, T_GOOD, V_GOOD, (0, 0, 1)), "OssModel.radiance()", "self"),
    (lambda: oss.BrdfModel.radiance_lit(oss.OssModel(oss.Material()), P_GOOD, N_GOOD, T_GOOD, V_GOOD, []),
     "BrdfModel.radiance_lit()", "self"),
    (lambda: oss.Light(kind="point"), "Light()", "'kind'"),
    (lambda: oss.Light().sample(), "Light.sample()", "'P'"),
    (lambda: oss.Material().get(), "Material.get()", "'name'"),
    (lambda: oss.Material().set("eta"), "Material.set()", "'value'"),
    (lambda: oss.Material.to_dict(oss.Light()), "Material.to_dict()", "self"),
    (lambda: oss.generate_glsl("oss", oss.Material(), colour=True), "generate_glsl()", "'colour'"),
    (lambda: oss.bake_thickness([[0, 0, 0]]), "bake_thickness()", "'triangles'"),
    (lambda: oss.make_model(model="oss", material=oss.Material(), extra=1), "make_model()", "'extra'"),
    (lambda: oss.make_model(**{"a\x00b": 1}), "make_model()", "a\\x00b"),
]


@pytest.mark.parametrize("call, func, fragment", CALL_ERRORS, ids=[c[1] + c[2] for c in CALL_ERRORS])
def test_wrong_argument_lists_give_one_line(call, func, fragment):
    with pytest.raises(TypeError) as err:
        call()
    _assert_one_line_naming(err.value, (fragment,))
    assert str(err.value).startswith(func)


def test_invalid_lights_are_named():
    with pytest.raises(ValueError) as err:
        oss.Light(power=nan).sample((0, 0, 0))
    _assert_one_line_naming(err.value, ("self",))
    with pytest.raises(ValueError) as err:
        _model("oss").radiance_lit(P_GOOD, N_GOOD, T_GOOD, V_GOOD, [oss.Light(), oss.Light(color=(1, nan, 1))])
    _assert_one_line_naming(err.value, ("lights[1]",))
    # Light.problem shows a name with control characters escaped.
    assert oss.Light(power=-1).problem("Key\nLight\x00") == \
        "light 'Key\\nLight\\x00' has power -1: expected a finite value >= 0"


# --- accepted extremes give finite results -------------------------------


def _random_directions(rng, n):
    v = rng.normal(size=(n, 3))
    v *= 10.0 ** rng.uniform(-140, 140, size=(n, 1))  # any length the models can normalise
    return v


@pytest.mark.parametrize("model", oss.MODELS)
def test_accepted_extremes_give_finite_non_negative_radiance(model):
    rng = np.random.default_rng(11)
    n = 4000
    for preset in ("skin1", "spectralon", "ketchup"):
        mdl = _model(model, preset)
        P = rng.uniform(-1, 1, size=(n, 3)) * 10.0 ** rng.uniform(-300, 300, size=(n, 1))
        N, V = _random_directions(rng, n), _random_directions(rng, n)
        T = np.where(rng.uniform(size=(n, 1)) < 0.1, 0.0, rng.normal(size=(n, 3)))  # zero T: the documented fallback
        thickness = np.where(rng.uniform(size=n) < 0.3, 0.0, 10.0 ** rng.uniform(-300, 300, size=n))
        for L, color, pos in ((1.0, (1, 1, 1), (0.3, 0.2, 1.5)), (1.7976931348623157e308, (0, 1e308, 1), (0, 0, 1e-9)),
                              (0.0, (0, 0, 0), (1e300, -1e300, 1e300)), (1e-300, (1e-300, 1, 0), tuple(P[0]))):
            out = mdl.radiance(P, N, T, V, pos, color, L, thickness)
            assert np.all(np.isfinite(out)) and np.all(out >= 0), (preset, L, color, pos)
        lights = [oss.Light("point", position=(0, 0, 1e-9), color=(0, 1, 1e308), power=1.7976931348623157e308),
                  oss.Light("spot", position=(1e300, 0, 0), direction=(-1, 0, 0), color=(1, 0, 1), power=1e300,
                            spot_size=math.pi, spot_blend=1.0),
                  oss.Light("sun", direction=(0.2, 0.3, -1), color=(1e308, 0, 1e308), power=1e308),
                  oss.Light("point", position=(0, 0, 1), power=0.0)]
        vis = rng.uniform(size=(n, len(lights)))
        vis[rng.uniform(size=vis.shape) < 0.2] = 0.0
        vis[rng.uniform(size=vis.shape) < 0.2] = 1.0
        out = mdl.radiance_lit(P, N, T, V, lights, visibility=vis, thickness=thickness)
        assert np.all(np.isfinite(out)) and np.all(out >= 0), preset


def test_formula_extremes_are_finite():
    for r in (0.0, 1e-300, 1.0, 1e300, inf, [0.0, inf, 1e308]):
        _finite(oss.R_d(r=r), f"R_d({r})")
    for cos in (-1.0, -0.0, 0.0, 1e-300, 1.0):
        _finite(oss.fresnel_dielectric(cos, 0.4), "fresnel_dielectric")
        _finite(oss.fresnel_transmittance(cos, 3.5, "schlick"), "fresnel_transmittance")
        _finite(oss.S_d(inf, cos, cos), "S_d")
    for dL in (0.0, 1e-300, 1e300, inf):
        _finite(oss.translucency(dL, rho_ts=10.0, dL_min=1e-3), "translucency")
    for g in (-1.0, -1e-300, 0.0, 1e-5, 1.0):
        _finite(oss.P(g), "P")
    rng = np.random.default_rng(3)
    for _ in range(2000):
        N, T, L, V = (tuple(v) for v in _random_directions(rng, 4))
        for variant in ("original", "duer", "balanced"):
            value = oss.f_ward(N=N, T=T, L=L, V=V, alpha_x=0.01, alpha_y=1.0, rho_s=1.0,
                               ward_variant=variant)
            assert math.isfinite(value) and value >= 0.0
