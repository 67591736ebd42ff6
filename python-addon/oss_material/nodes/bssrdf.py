"""The scaled dipole BSSRDF (paper Sec. 3.2) as node graphs: Jensen's dipole
R_d(r) (paper eq. 3) at r = k |x - x_light| between two Fresnel
transmittances (core: BssrdfModel, models.h; glsl/shaders/bssrdf/node_bssrdf.glsl,
node_bssrdf_lit.glsl). Scene-lit, it reads the baked thickness: its far side
is R_d(t_mm) / R_d(0), so its EEVEE graph is chosen from the meshes
(eevee_graph.py) with the values below."""

from .. import compat
from .models import (INV_PI, Fdr, R_d_channel, R_d_total_channel, boundary_A, dipole_channel,
                     fresnel_transmittance, light_vector, thickness_mm, usable_light)
from .scene import add_shaders, color_bsdf, eevee_graphs, far_side_gate, through_body

# The inputs that its far-side closures read (eevee_graph.py chooses the
# EEVEE graph from them and the meshes' bakes).
FAR_SIDE_INPUTS = ("sigma_a", "sigma_s", "eta")


def far_side_transmittance(native, values, t_mm):
    """The largest channel's R_d(t_mm) / R_d(0), from the core's dipole: what
    far_side_gate and through_body let through `t_mm` of the body."""
    kw = dict(sigma_a=tuple(values["sigma_a"]), sigma_s=tuple(values["sigma_s"]), eta=values["eta"])
    return max(a / b if b > 0.0 else 1.0 for a, b in zip(native.R_d(r=t_mm, **kw), native.R_d(r=0.0, **kw)))


def translucent_without_bake(values):
    """Whether a mesh without a bake needs the Translucent BSDF: always (its
    colour, the front's R_d times 1 at t = 0, is not 0)."""
    return True


def exact(g, s, p):
    """Ft(|NoL|) R_d(r) Ft(NoV) / pi, r = k |x - x_light|, lit by the key light."""
    usable_light(g, p)
    L, dist = light_vector(g, s["P"], s["N"], p["light_position"])
    r = g.mul(p["k"], dist)
    A = boundary_A(g, p["eta"])
    ft = g.mul(fresnel_transmittance(g, g.abs(g.dot(s["N"], L)), p["eta"], p["fresnel"]),
               fresnel_transmittance(g, g.dot(s["N"], s["V"]), p["eta"], p["fresnel"]))
    scale = g.prod(INV_PI, ft, p["L"])

    def channel(sa, ss, c):
        return g.prod(c, scale, R_d_channel(g, *dipole_channel(g, sa, ss, A), r))

    return g.per_channel(channel, p["sigma_a"], p["sigma_s"], p["light_color"])


def scene(g, s, p):
    """In the light loop (core: BssrdfModel::radiance_lit):
    (1 - Fdr) Ft(NoV) R_d / pi (NoL+ + R_d(t_mm) / R_d(0) (-NoL)+), the front
    a Diffuse BSDF, the far side a Translucent BSDF and through_body."""
    A = boundary_A(g, p["eta"])
    fdr = Fdr(g, p["eta"])
    NoV = g.dot(s["N"], s["V"])
    front_k = g.mul(g.sub(1.0, fdr), fresnel_transmittance(g, NoV, p["eta"], p["fresnel"]))
    t_mm = thickness_mm(g, p, s["thickness"])
    front = g.per_channel(
        lambda sa, ss: g.mul(front_k, R_d_total_channel(g, dipole_channel(g, sa, ss, A)[0], A)),
        p["sigma_a"], p["sigma_s"])

    def profile(sa, ss):
        # The falloff R_d(t)/R_d(0), alpha' cancelled (core R_d_falloff).
        _, sigma_tr, z_r, z_v = dipole_channel(g, sa, ss, A)
        return g.div(R_d_channel(g, 1.0, sigma_tr, z_r, z_v, t_mm),
                     R_d_channel(g, 1.0, sigma_tr, z_r, z_v, 0.0))

    transmit = g.per_channel(profile, p["sigma_a"], p["sigma_s"])
    back = g.scale(front, far_side_gate(g, transmit, t_mm))
    diffuse = color_bsdf(g, "ShaderNodeBsdfDiffuse", front)
    translucent = color_bsdf(g, "ShaderNodeBsdfTranslucent", back)
    both = add_shaders(g, diffuse, translucent)
    shader = through_body(g, both, transmit, t_mm)
    # EEVEE's lit side is Cycles' one Diffuse BSDF.
    return (shader, eevee_graphs(g, diffuse, back, transmit, t_mm)) if compat.EEVEE_BRANCH else shader
