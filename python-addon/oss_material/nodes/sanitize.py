"""The group's inputs as the models read them: every value inside its
parameter's range, and NaN replaced by the parameter's default, in any
Blender and without the add-on. A socket's own range stops only what is typed
in the UI: a linked node, a driver or a script can bring NaN, +-1e30 or
+-Inf, and one NaN input renders the whole object NaN in EEVEE.

    sanitised(x) = clamp(x, lo, hi) / ok + (1 - ok) default,  ok = (x > -3.4e38)

ok is 0 for NaN (every comparison with NaN is false) and for -Inf; Blender's
Divide gives 0 for a zero divisor in both engines (its safe divide), so a NaN
never reaches the product. Valid values pass unchanged (x / 1 = x)."""

FLOAT_MAX = 3.4e38  # float32's largest finite value, about


def _scalar(g, x, lo, hi, default):
    ok = g.gt(x, -FLOAT_MAX)
    clamped = g.min(g.max(x, lo), hi)
    return g.add(g.div(clamped, ok), g.mul(g.sub(1.0, ok), default))


def _value(g, socket, spec, lo, hi, default):
    if spec.kind == "FLOAT":
        return _scalar(g, socket, lo, hi, float(default))
    return g.per_channel(lambda x, d: _scalar(g, x, lo, hi, d), socket, tuple(default)[:3])


def inputs(g, sockets, specs, ranges=None, defaults=None):
    """{name: sanitised socket} for the group input's sockets of `specs`
    (`sockets`: {spec name: the Group Input's output socket}),
    each within its spec's range or the (lo, hi) that `ranges` gives it, NaN
    replaced by its spec's default or the one `defaults` gives it."""
    out = {}
    for spec in specs:
        lo, hi = (ranges or {}).get(spec.name, (spec.min, spec.max))
        default = (defaults or {}).get(spec.name, spec.default)
        out[spec.name] = _value(g, sockets[spec.name], spec, lo, hi, default)
    return out
