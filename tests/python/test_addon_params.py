"""The add-on's bpy-free parameter layer (python-addon/oss_material/params.py):
node sockets made from the core's table, and socket values to and from an
oss.Material."""

import os
import sys

import pytest

import oss

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python-addon", "oss_material"))
import params  # noqa: E402  (bpy-free: imported as a plain module)


@pytest.mark.parametrize("model", oss.MODELS)
@pytest.mark.parametrize("mode", ["exact", "scene"])
def test_sockets_come_from_the_table(model, mode):
    table = {r["name"]: r for r in oss.param_table()}
    specs = params.material_sockets(oss, model, mode)
    assert [s.name for s in specs] == [r["name"] for r in oss.param_table() if model in r["read_by"][mode]]
    for s in specs:
        row = table[s.name]
        assert row["doc"] in s.doc and s.max == row["max"]
        if row["type"] == "enum":
            assert s.kind == "FLOAT" and s.max == len(row["choices"]) - 1
        elif row["type"] == "color":
            assert s.kind == ("VECTOR" if row["unit"] else "COLOR") and s.default == tuple(row["default"])
        else:
            assert s.default == float(row["default"])
    assert [s.name for s in params.light_sockets()] == ["light_position", "light_color", "light_power", "L_per_W"]


@pytest.mark.parametrize("model", oss.MODELS)
def test_socket_values_round_trip(model):
    m = oss.Material("ketchup", ward_variant="balanced", fresnel="schlick", L_all=True, d=2.0)
    values = params.socket_values(oss, model, m)
    back = params.material_from_sockets(oss, model, values)
    for name in values:
        assert back.get(name) == pytest.approx(m.get(name)), name


def test_bad_socket_values_name_the_parameter():
    values = params.socket_values(oss, "oss", oss.Material())
    with pytest.raises(ValueError, match=r"'ward_variant' = 1.5: expected one of 0 \(original\), 1 \(duer\)"):
        params.material_from_sockets(oss, "oss", values | {"ward_variant": 1.5})
    with pytest.raises(ValueError, match="'L_all' = 0.5: expected 0 or 1"):
        params.material_from_sockets(oss, "oss", values | {"L_all": 0.5})
    with pytest.raises(ValueError, match="'rho_s' = 3 is out of range"):
        params.material_from_sockets(oss, "oss", values | {"rho_s": 3.0})
