"""The scene-lit mode: the three models as Blender BSDFs, so that Blender's own
light loop calls them once per light, with each light's colour, power,
falloff and shadows, and the world. The per-light forms are the core's
`radiance_lit` (core/include/oss/models.h):

    OSS:    f_d rho_d / pi NoL+  +  f_d 20 rho_ts / pi exp(-sigma_tr t_mm) (-NoL)+  +  f_s f_ward NoL+
    BRDF:   albedo / pi NoL+  +  f_ward NoL+
    BSSRDF: (1 - Fdr) Ft(NoV) R_d / pi (NoL+ + R_d(t_mm) / R_d(0) (-NoL)+)

each times the light's irradiance E and visibility. The Lambert terms are
Diffuse BSDFs and the far-side terms Translucent BSDFs, both exact in EEVEE
and Cycles (their colours are per-pixel values computed here). Ward's lobe is
not a Blender BSDF; the closest one, and the approximation, are in `ward_lobe`.
"""

import math

from . import models
from .. import compat

INV_PI = 1.0 / math.pi


def ward_lobe(g, s, p, color=None):
    """Ward's lobe through Blender's Anisotropic BSDF (Beckmann), whose
    microfacet BRDF is D G / (4 NoL NoV) with the same exponent as Ward's
    (Walter et al. 2007, eq. 25; Ward 1992, eq. 5a), D = exp(...) / (pi ax ay
    cos^4 theta_h). So, with a Blender colour c:
        Ward original / Blender = (rho_s / c) cos^4(theta_h) sqrt(NoL NoV) / G
        Ward Duer     / Blender = (rho_s / c) cos^4(theta_h) / G
        Ward balanced / Blender = (rho_s / c) NoL NoV / (cos^2(theta_d) G).
    The light-dependent factors cannot enter a light loop; at the lobe's peak
    (the mirror direction, theta_h = 0, NoL = NoV = cos theta_d) and with
    G ~ 1 they are 1 if c = rho_s NoV (original) or c = rho_s (the others),
    which is what we use. Cycles' roughness r and anisotropy a give
    alpha_x alpha_y = r^4 and alpha_y / alpha_x = 1 / (1 - a)^2 (a >= 0), or
    alpha_x / alpha_y = 1 / (1 + a)^2 (a < 0); the inverse is below. EEVEE has
    no anisotropic or Beckmann lobe: it draws an isotropic GGX lobe of the same
    roughness. The errors of both are measured by tests/blender."""
    ax, ay = p["alpha_x"], p["alpha_y"]
    roughness = g.sqrt(g.sqrt(g.mul(ax, ay)))
    wide_y = g.gt(ay, ax)  # a > 0 stretches the lobe along the bitangent
    a_pos = g.sub(1.0, g.sqrt(g.div(ax, g.max(ay, 1e-12))))
    a_neg = g.sub(g.sqrt(g.div(ay, g.max(ax, 1e-12))), 1.0)
    anisotropy = g.select(wide_y, a_pos, a_neg)
    NoV = g.max(g.dot(s["N"], s["V"]), 0.0)
    original = g.lt(p["ward_variant"], 0.5)
    c_v = g.select(original, NoV, 1.0)
    scale = g.mul(p["rho_s"], c_v)
    bsdf = g.node(compat.ANISOTROPIC_BSDF, distribution="BECKMANN")
    # color None: white (the BRDF model); else a colour socket (OSS's f_s).
    g.feed(bsdf.inputs["Color"], g.combine(scale, scale, scale) if color is None else g.scale(color, scale))
    g.feed(bsdf.inputs["Roughness"], roughness)
    g.feed(bsdf.inputs["Anisotropy"], anisotropy)
    g.feed(bsdf.inputs["Tangent"], s["T"])
    return bsdf.outputs[0]


def _bsdf(g, kind, color):
    n = g.node(kind)
    g.feed(n.inputs["Color"], color)
    return n.outputs[0]


def _add(g, *shaders):
    out = shaders[0]
    for sh in shaders[1:]:
        n = g.node("ShaderNodeAddShader")
        g.tree.links.new(out, n.inputs[0])
        g.tree.links.new(sh, n.inputs[1])
        out = n.outputs[0]
    return out


def oss(g, s, p):
    """OSS in the light loop (core: OssModel::radiance_lit)."""
    P = models.P_hg(g, p["g"])
    Fdr_t, Fdr_b = models.Fdr(g, p["eta_t"]), models.Fdr(g, p["eta_b"])
    t_mm = models.thickness_mm(g, p, s["thickness"])
    fd = g.per_channel(lambda sa, ss: models.f_d_channel(g, sa, ss, P, p["d"], Fdr_t, Fdr_b),
                       p["sigma_a"], p["sigma_s"])
    translucent = g.per_channel(
        lambda f, sa, ss: g.prod(f, 20.0, p["rho_ts"], models.thickness_transmittance(g, sa, ss, t_mm)),
        fd, p["sigma_a"], p["sigma_s"])
    return _add(g,
                _bsdf(g, "ShaderNodeBsdfDiffuse", g.scale(fd, p["rho_d"])),
                _bsdf(g, "ShaderNodeBsdfTranslucent", translucent),
                ward_lobe(g, s, p, p["f_s"]))


def brdf(g, s, p):
    """The BRDF model in the light loop (core: BrdfModel::radiance_lit)."""
    A = models.boundary_A(g, p["eta"])
    albedo = g.per_channel(
        lambda sa, ss, tex: g.mul(models.R_d_total_channel(g, models.dipole_channel(g, sa, ss, A)[0], A), tex),
        p["sigma_a"], p["sigma_s"], p["texture_color"])
    return _add(g, _bsdf(g, "ShaderNodeBsdfDiffuse", albedo), ward_lobe(g, s, p))


def bssrdf(g, s, p):
    """The scaled dipole in the light loop (core: BssrdfModel::radiance_lit)."""
    A = models.boundary_A(g, p["eta"])
    Fdr = models.Fdr(g, p["eta"])
    NoV = g.dot(s["N"], s["V"])
    front_k = g.mul(g.sub(1.0, Fdr), models.fresnel_transmittance(g, NoV, p["eta"], p["fresnel"]))
    t_mm = models.thickness_mm(g, p, s["thickness"])
    front = g.per_channel(
        lambda sa, ss: g.mul(front_k, models.R_d_total_channel(g, models.dipole_channel(g, sa, ss, A)[0], A)),
        p["sigma_a"], p["sigma_s"])

    def back(fr, sa, ss):
        consts = models.dipole_channel(g, sa, ss, A)
        return g.mul(fr, g.div(models.R_d_channel(g, *consts, t_mm), models.R_d_channel(g, *consts, 0.0)))

    return _add(g,
                _bsdf(g, "ShaderNodeBsdfDiffuse", front),
                _bsdf(g, "ShaderNodeBsdfTranslucent", g.per_channel(back, front, p["sigma_a"], p["sigma_s"])))


MODELS = {"brdf": brdf, "bssrdf": bssrdf, "oss": oss}
