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

# What an artist reads for the add-on's own inputs (the core's rows carry
# their own label, unit and group: oss.param_table()): {name: (label, unit,
# group)}, units written as the core writes them ("W^-1").
ADDON_LABELS = {
    "T": ("Tangent", "", "Specular"),
    "thickness": ("Thickness", "", "Translucency"),
    "light_position": ("Light position", "", "Light"),
    "light_color": ("Light colour", "", "Light"),
    "light_power": ("Light power", "W", "Light"),
    "L_per_W": ("Intensity per watt L/W", "W^-1", "Light"),
}
# Inputs the add-on drives (material.py): hidden on the node, shown in the
# panel read-only. Scripts address every input by its name (the table's
# identifier, spec.name), never by its label.
DRIVEN = ("mm_per_unit", "light_position", "light_color", "light_power")


def unit_label(unit):
    """'mm^-1' -> 'mm\u207b\u00b9', as the core's unit_label (oss.param_table()'s unit_label)."""
    return unit.replace("^-1", "\u207b\u00b9")


def socket_label(label, unit):
    """The name a socket shows: its label and, where it has one, its unit ("Absorption \u03c3a (mm\u207b\u00b9)")."""
    return f"{label} ({unit_label(unit)})" if unit else label


@dataclass(frozen=True)
class SocketSpec:
    name: str          # the identifier: the table's name, what scripts and files use
    kind: str          # "FLOAT", "VECTOR" (coefficients), "COLOR"
    default: object
    min: float
    max: float
    doc: str           # the tooltip
    label: str = ""    # what the UI shows ("Absorption \u03c3a")
    unit: str = ""     # as the core writes it ("mm^-1"); "" for dimensionless
    group: str = "Base"  # the panel (oss.PARAM_GROUPS)

    @property
    def socket_name(self):
        """The socket's name on the node: the label and its unit."""
        return socket_label(self.label or self.name, self.unit)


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
        ui = dict(label=row["label"], unit=row["unit"], group=row["group"])
        if row["type"] == "color":
            specs.append(SocketSpec(row["name"], _colour_like(row), tuple(row["default"]), lo, row["max"], doc, **ui))
        elif row["type"] == "enum":
            choices = row["choices"]
            doc += ": " + ", ".join(f"{i} {c}" for i, c in enumerate(choices))
            specs.append(SocketSpec(row["name"], "FLOAT", float(choices.index(row["default"])), 0.0,
                                    float(len(choices) - 1), doc, **ui))
        elif row["type"] == "bool":
            specs.append(SocketSpec(row["name"], "FLOAT", float(row["default"]), 0.0, 1.0, doc + ": 0 or 1", **ui))
        else:
            specs.append(SocketSpec(row["name"], "FLOAT", float(row["default"]), lo, row["max"], doc, **ui))
    return specs


def _addon_spec(name, kind, default, lo, hi, doc):
    label, unit, group = ADDON_LABELS[name]
    return SocketSpec(name, kind, default, lo, hi, doc + (f" ({unit})" if unit else ""), label, unit, group)


def light_sockets():
    return [_addon_spec(n, k, d, -1e6 if k == "VECTOR" else 0.0, 1e6, doc) for n, k, d, doc in LIGHT_SOCKETS]


def shading_sockets():
    return [_addon_spec(n, k, d, 0.0, 1e6, doc) for n, k, d, doc in SHADING_SOCKETS]


def tangent_socket():
    return _addon_spec("T", "VECTOR", (1.0, 0.0, 0.0), -1e6, 1e6,
                       "Tangent hint for Ward anisotropy (wire a Tangent node; made orthogonal to N)")


def grouped(specs, groups):
    """`specs` in the order the node and the panel show them: by group (in
    `groups`' order, oss.PARAM_GROUPS), the table's order within a group.
    Raises ValueError naming a spec whose group is not one of `groups`."""
    for spec in specs:
        if spec.group not in groups:
            raise ValueError(f"input '{spec.name}': group '{spec.group}' is not one of: {', '.join(groups)}")
    return sorted(specs, key=lambda spec: groups.index(spec.group))  # stable: table order within a group


# -- mean free path (the panel's "sensible units", README "Units") ----------
def mean_free_path_units(native, sigma_a, sigma_s, mm_per_unit):
    """The diffuse mean free path l_d = 1/sigma_tr (the core's
    mean_free_path) in scene units: mm / mm_per_unit, per channel."""
    return tuple(v / mm_per_unit for v in native.mean_free_path(sigma_a=sigma_a, sigma_s=sigma_s))


def coefficients_of_mean_free_path(native, mean_free_path, sigma_a, sigma_s, mm_per_unit):
    """(sigma_a, sigma_s') of a mean free path in scene units that keep the
    reduced albedo alpha' of (sigma_a, sigma_s') (the core's dipole_constants
    and mean_free_path_coefficients): the inverse of mean_free_path_units."""
    albedo = native.dipole_constants(sigma_a=sigma_a, sigma_s=sigma_s)["alpha"]
    out = native.mean_free_path_coefficients(mean_free_path=tuple(v * mm_per_unit for v in mean_free_path),
                                             albedo=albedo)
    return out["sigma_a"], out["sigma_s"]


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
