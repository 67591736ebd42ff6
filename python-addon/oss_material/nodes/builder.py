"""A small expression builder over a shader node tree: each operation adds a
Math or Vector Math node and returns its output socket, so the models read
like their GLSL (glsl/shaders/). Operations on plain numbers are folded
in Python and add no node."""

import math

import bpy  # noqa: F401  (node trees are bpy data)


class Vec:
    """A vector-valued output socket."""
    __slots__ = ("socket",)

    def __init__(self, socket):
        self.socket = socket


def _is_num(x):
    return isinstance(x, (int, float))


class Graph:
    """`native`: the `oss` module, whose facts (the cut-offs, the parameter
    table's choices) the graphs read rather than restate."""

    def __init__(self, tree, native):
        self.tree = tree
        self.native = native
        self.count = 0

    def is_choice(self, value, param, choice):
        """1 where the Enum socket `value` holds `choice` of the table row
        `param` (its index in the core's table), else 0."""
        row = next(r for r in self.native.param_table() if r["name"] == param)
        return self.lt(self.abs(self.sub(value, float(row["choices"].index(choice)))), 0.5)

    # -- nodes and links ------------------------------------------------------
    def node(self, kind, **props):
        n = self.tree.nodes.new(kind)
        for k, v in props.items():
            setattr(n, k, v)
        # A plain grid: generated groups are read through their interface.
        n.location = (220 * (self.count // 25), -160 * (self.count % 25))
        n.hide = True
        self.count += 1
        return n

    def feed(self, socket, value):
        if isinstance(value, Vec):
            self.tree.links.new(value.socket, socket)
        elif _is_num(value):
            socket.default_value = float(value)
        elif isinstance(value, tuple):
            socket.default_value = value
        else:
            self.tree.links.new(value, socket)

    # -- scalar math ------------------------------------------------------------
    def math(self, op, a, b=0.0, c=0.0):
        n = self.node("ShaderNodeMath", operation=op)
        n.use_clamp = False
        for i, v in enumerate((a, b, c)):
            self.feed(n.inputs[i], v)
        return n.outputs[0]

    def add(self, a, b):
        return a + b if _is_num(a) and _is_num(b) else self.math("ADD", a, b)

    def sub(self, a, b):
        return a - b if _is_num(a) and _is_num(b) else self.math("SUBTRACT", a, b)

    def mul(self, a, b):
        if _is_num(a) and _is_num(b):
            return a * b
        if (_is_num(a) and a == 1.0):
            return b
        if (_is_num(b) and b == 1.0):
            return a
        return self.math("MULTIPLY", a, b)

    def div(self, a, b):
        # Blender's Divide is a safe divide (x / 0 = 0); callers keep divisors > 0.
        return a / b if _is_num(a) and _is_num(b) else self.math("DIVIDE", a, b)

    def prod(self, *xs):
        out = xs[0]
        for x in xs[1:]:
            out = self.mul(out, x)
        return out

    def sqrt(self, a):
        return math.sqrt(a) if _is_num(a) else self.math("SQRT", a)

    def inversesqrt(self, a):
        return 1.0 / math.sqrt(a) if _is_num(a) else self.math("INVERSE_SQRT", a)

    def exp(self, a):
        return math.exp(a) if _is_num(a) else self.math("EXPONENT", a)

    def abs(self, a):
        return abs(a) if _is_num(a) else self.math("ABSOLUTE", a)

    def max(self, a, b):
        return max(a, b) if _is_num(a) and _is_num(b) else self.math("MAXIMUM", a, b)

    def min(self, a, b):
        return min(a, b) if _is_num(a) and _is_num(b) else self.math("MINIMUM", a, b)

    def clamp01(self, a):
        return self.min(self.max(a, 0.0), 1.0)

    def gt(self, a, b):
        """1.0 where a > b, else 0.0."""
        return float(a > b) if _is_num(a) and _is_num(b) else self.math("GREATER_THAN", a, b)

    def lt(self, a, b):
        return float(a < b) if _is_num(a) and _is_num(b) else self.math("LESS_THAN", a, b)

    def select(self, cond, a, b):
        """cond (0 or 1) ? a : b, as cond*a + (1-cond)*b; a and b must be finite."""
        return self.add(self.mul(cond, a), self.mul(self.sub(1.0, cond), b))

    def neg(self, a):
        return self.sub(0.0, a)

    # -- vectors ------------------------------------------------------------------
    def vmath(self, op, a, b=(0.0, 0.0, 0.0), scale=None):
        n = self.node("ShaderNodeVectorMath", operation=op)
        self.feed(n.inputs[0], a)
        self.feed(n.inputs[1], b)
        if scale is not None:
            self.feed(n.inputs[3], scale)
        if op in ("DOT_PRODUCT", "LENGTH", "DISTANCE"):
            return n.outputs[1]
        return Vec(n.outputs[0])

    def vadd(self, a, b):
        return self.vmath("ADD", a, b)

    def vsub(self, a, b):
        return self.vmath("SUBTRACT", a, b)

    def vmul(self, a, b):
        return self.vmath("MULTIPLY", a, b)

    def scale(self, a, s):
        return self.vmath("SCALE", a, scale=s)

    def dot(self, a, b):
        return self.vmath("DOT_PRODUCT", a, b)

    def cross(self, a, b):
        return self.vmath("CROSS_PRODUCT", a, b)

    def length(self, a):
        return self.vmath("LENGTH", a)

    def normalize(self, a):
        # Blender's Normalize returns 0 for a zero vector (no NaN).
        return self.vmath("NORMALIZE", a)

    def split(self, v):
        n = self.node("ShaderNodeSeparateXYZ")
        self.feed(n.inputs[0], v)
        return n.outputs[0], n.outputs[1], n.outputs[2]

    def combine(self, x, y, z):
        n = self.node("ShaderNodeCombineXYZ")
        for i, v in enumerate((x, y, z)):
            self.feed(n.inputs[i], v)
        return Vec(n.outputs[0])

    def per_channel(self, fn, *vectors):
        """Applies a scalar function to each channel of the vectors."""
        parts = [self.split(v) if isinstance(v, Vec) or not isinstance(v, tuple) else v for v in vectors]
        return self.combine(*(fn(*(p[c] for p in parts)) for c in range(3)))
