"""OSS, the paper's subsurface model, as node graphs: f_d (paper eq. 5) times
the diffuse and translucency terms, and f_s times Ward's lobe (paper eqs. 1
and 6; core: OssModel, oss.h and models.h; glsl/shaders/oss/node_oss.glsl,
node_oss_lit.glsl). Both modes read the baked thickness: the translucency
crosses the body times exp(-sigma_tr t_mm), so its scene-lit EEVEE graph is
chosen from the meshes (eevee_graph.py) with the values below."""

import math

from .. import compat
from .models import (Fdr, P_hg, f_d_channel, f_ward, light_vector, thickness_mm, thickness_transmittance,
                     translucency, usable_light)
from .scene import add_shaders, color_bsdf, eevee_graphs, eevee_principled, far_side_gate, nonnegative_color, \
    through_body, ward_lobe

# The inputs that its far-side closures read (eevee_graph.py chooses the
# EEVEE graph from them and the meshes' bakes).
FAR_SIDE_INPUTS = ("sigma_a", "sigma_s", "rho_ts")


def far_side_transmittance(native, values, t_mm):
    """The largest channel's exp(-sigma_tr t_mm), sigma_tr from the core's
    dipole constants: what far_side_gate and through_body let through `t_mm`
    of the body."""
    sigma_tr = native.dipole_constants(sigma_a=tuple(values["sigma_a"]), sigma_s=tuple(values["sigma_s"]))["sigma_tr"]
    return max(math.exp(-s * t_mm) for s in sigma_tr)


def translucent_without_bake(values):
    """Whether a mesh without a bake needs the Translucent BSDF: where
    rho_ts > 0 (rho_ts = 0 makes its colour 0)."""
    return values["rho_ts"] > 0.0


def exact(g, s, p):
    """Paper eqs. (5) and (6), lit by the key light; dL in metres
    (dist * mm_per_unit / 1000) and the translucency through the thickness
    times exp(-sigma_tr t_mm) (oss.h)."""
    usable_light(g, p)
    L, dist = light_vector(g, s["P"], s["N"], p["light_position"])
    dL = g.mul(dist, g.mul(p["mm_per_unit"], 1e-3))
    t_mm = thickness_mm(g, p, s["thickness"])
    NoL = g.dot(s["N"], L)
    cos_l = g.max(NoL, 0.0)
    P = P_hg(g, p["g"])
    Fdr_t, Fdr_b = Fdr(g, p["eta_t"]), Fdr(g, p["eta_b"])
    fw = g.mul(g.gt(NoL, 0.0),
               f_ward(g, s["N"], s["T"], L, s["V"], p["alpha_x"], p["alpha_y"], p["rho_s"], p["ward_variant"]))
    transl = translucency(g, p["rho_ts"], dL, p["dL_min"])
    diffuse_scale = g.select(g.gt(p["L_all"], 0.5), p["L"], 1.0)
    spec_k = g.prod(p["L"], cos_l, fw)

    def channel(sa, ss, fs, c):
        fd = f_d_channel(g, sa, ss, P, p["d"], Fdr_t, Fdr_b)
        transmit = thickness_transmittance(g, sa, ss, t_mm)
        diffuse_k = g.mul(g.add(g.mul(p["rho_d"], cos_l), g.mul(transl, transmit)), diffuse_scale)
        return g.mul(c, g.add(g.mul(fd, diffuse_k), g.mul(fs, spec_k)))

    return g.per_channel(channel, p["sigma_a"], p["sigma_s"], p["f_s"], p["light_color"])


def scene(g, s, p):
    """In the light loop (core: OssModel::radiance_lit): f_d rho_d / pi NoL+ as
    a Diffuse BSDF, f_d 20 rho_ts / pi exp(-sigma_tr t_mm) (-NoL)+ as a
    Translucent BSDF and through_body, f_s f_ward NoL+ through ward_lobe."""
    P = P_hg(g, p["g"])
    Fdr_t, Fdr_b = Fdr(g, p["eta_t"]), Fdr(g, p["eta_b"])
    t_mm = thickness_mm(g, p, s["thickness"])
    fd = g.per_channel(lambda sa, ss: f_d_channel(g, sa, ss, P, p["d"], Fdr_t, Fdr_b), p["sigma_a"], p["sigma_s"])
    transmit = g.per_channel(lambda sa, ss: thickness_transmittance(g, sa, ss, t_mm), p["sigma_a"], p["sigma_s"])
    far = g.prod(20.0, p["rho_ts"], far_side_gate(g, transmit, t_mm))
    lambert = nonnegative_color(g, g.scale(fd, p["rho_d"]))
    translucent = color_bsdf(g, "ShaderNodeBsdfTranslucent", g.scale(fd, far))
    lobe = ward_lobe(g, s, p, p["f_s"])
    shader = add_shaders(g, color_bsdf(g, "ShaderNodeBsdfDiffuse", lambert, True), translucent, lobe)
    if not compat.EEVEE_BRANCH:
        return through_body(g, shader, transmit, t_mm)
    return through_body(g, shader, transmit, t_mm), \
        eevee_graphs(g, eevee_principled(g, lambert, lobe), g.scale(fd, far), transmit, t_mm)
