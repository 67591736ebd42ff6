"""The node group's input sockets, made from the core's parameter table
(bpy-free, so plain tests can import it). Nothing here is retyped by hand:
names, defaults, ranges and tooltips come from `oss.param_table()`."""

import math
from dataclasses import dataclass

# Choices of Enum parameters become float sockets holding the choice index.
# Light inputs are not material parameters: they are driven from a light
# (the exact mode only).
LIGHT_SOCKETS = (
    ("light_position", "VECTOR", (0.0, 0.0, 1.0), "Position of the key light, world space (driven)"),
    ("light_color", "COLOR", (1.0, 1.0, 1.0), "Colour of the key light (driven)"),
    ("light_power", "FLOAT", 1000.0, "Power of the key light in W (driven)"),
    ("L_per_W", "FLOAT", 0.001, "Light intensity L per watt of light power: L = light_power * L_per_W"),
)


# Per-point shading inputs of both modes, wired in the material.
SHADING_SOCKETS = (
    ("thickness", "FLOAT", 0.0,
     "Local thickness of the body in scene units (wire the OSS Thickness attribute of the thickness bake; "
     "0: no attenuation, the paper's form)"),
)


@dataclass(frozen=True)
class SocketSpec:
    name: str
    kind: str          # "FLOAT", "VECTOR" (coefficients), "COLOR"
    default: object
    min: float
    max: float
    doc: str


def _colour_like(row):
    # Coefficients in mm^-1 are not colours: vector sockets carry their range.
    return "VECTOR" if row["unit"] else "COLOR"


def material_sockets(native, model, mode="exact"):
    """The sockets of one model's group in a mode ('exact' or 'scene'), in table order."""
    specs = []
    for row in native.param_table():
        if model not in row["read_by"][mode]:  # the core's param_read
            continue
        doc = row["doc"] + (f" ({row['unit']})" if row["unit"] else "")
        lo = row["min"] + (1e-6 if row["min_exclusive"] else 0.0)
        if row["type"] == "color":
            specs.append(SocketSpec(row["name"], _colour_like(row), tuple(row["default"]), lo, row["max"], doc))
        elif row["type"] == "enum":
            choices = row["choices"]
            doc += ": " + ", ".join(f"{i} {c}" for i, c in enumerate(choices))
            specs.append(SocketSpec(row["name"], "FLOAT", float(choices.index(row["default"])), 0.0,
                                    float(len(choices) - 1), doc))
        elif row["type"] == "bool":
            specs.append(SocketSpec(row["name"], "FLOAT", float(row["default"]), 0.0, 1.0, doc + ": 0 or 1"))
        else:
            specs.append(SocketSpec(row["name"], "FLOAT", float(row["default"]), lo, row["max"], doc))
    return specs


def light_sockets():
    return [SocketSpec(n, k, d, -1e6 if k == "VECTOR" else 0.0, 1e6, doc) for n, k, d, doc in LIGHT_SOCKETS]


def shading_sockets():
    return [SocketSpec(n, k, d, 0.0, 1e6, doc) for n, k, d, doc in SHADING_SOCKETS]


def socket_values(native, model, material, mode="exact"):
    """{socket name: value} for an oss.Material (enums as indices, bools as 0/1)."""
    table = {row["name"]: row for row in native.param_table()}
    values = {}
    for spec in material_sockets(native, model, mode):
        v = material.get(spec.name)
        row = table[spec.name]
        if row["type"] == "enum":
            v = float(row["choices"].index(v))
        elif row["type"] == "bool":
            v = 1.0 if v else 0.0
        values[spec.name] = v
    return values


def material_from_sockets(native, model, values):
    """An oss.Material from socket values; raises ValueError naming a bad value."""
    table = {row["name"]: row for row in native.param_table()}
    kwargs = {}
    for name, v in values.items():
        row = table[name]
        if any(not math.isfinite(x) for x in (tuple(v) if isinstance(v, (tuple, list)) else (v,))):
            raise ValueError(f"parameter '{name}' = {v}: expected a finite value (the render uses the default)")
        if row["type"] == "enum":
            index = int(round(v))
            if not 0 <= index < len(row["choices"]) or abs(v - index) > 1e-6:
                raise ValueError(f"parameter '{name}' = {v}: expected one of " +
                                 ", ".join(f"{i} ({c})" for i, c in enumerate(row["choices"])))
            v = row["choices"][index]
        elif row["type"] == "bool":
            if v not in (0.0, 1.0):
                raise ValueError(f"parameter '{name}' = {v}: expected 0 or 1")
            v = bool(v)
        elif row["type"] == "color":
            v = tuple(v)[:3]
        kwargs[name] = v
    return native.Material(**kwargs)
