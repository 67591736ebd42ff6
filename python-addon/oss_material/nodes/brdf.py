"""The paper's BRDF comparison model as node graphs: Ward's lobe (paper eq. 1)
plus a Lambert term of the dipole's total diffuse reflectance R_d(alpha')
(Jensen 2001, eq. 6) times a texture colour (core: BrdfModel, models.h;
glsl/shaders/brdf/node_brdf.glsl, node_brdf_lit.glsl). It reads no thickness, so
its scene-lit group has one EEVEE graph ("full")."""

from .. import compat
from .models import INV_PI, R_d_total_channel, boundary_A, dipole_channel, f_ward, light_vector, usable_light
from .scene import add_shaders, color_bsdf, eevee_principled, nonnegative_color, ward_lobe


def _albedo(g, p):
    """R_d(alpha') times the texture colour, per channel."""
    A = boundary_A(g, p["eta"])
    return g.per_channel(lambda sa, ss, tex: g.mul(R_d_total_channel(g, dipole_channel(g, sa, ss, A)[0], A), tex),
                         p["sigma_a"], p["sigma_s"], p["texture_color"])


def exact(g, s, p):
    """Ward + Lambert(R_d(alpha') * texture), lit by the key light."""
    usable_light(g, p)
    L, _ = light_vector(g, s["P"], s["N"], p["light_position"])
    NoL = g.dot(s["N"], L)
    albedo = _albedo(g, p)
    fw = f_ward(g, s["N"], s["T"], L, s["V"], p["alpha_x"], p["alpha_y"], p["rho_s"], p["ward_variant"])
    lit = g.gt(NoL, 0.0)
    k = g.prod(lit, p["L"], NoL)
    return g.per_channel(lambda a, c: g.prod(c, k, g.add(g.mul(a, INV_PI), fw)), albedo, p["light_color"])


def scene(g, s, p):
    """In the light loop (core: BrdfModel::radiance_lit): albedo / pi NoL+ as a
    Diffuse BSDF, f_ward NoL+ through ward_lobe."""
    lambert = nonnegative_color(g, _albedo(g, p))
    lobe = ward_lobe(g, s, p)
    shader = add_shaders(g, color_bsdf(g, "ShaderNodeBsdfDiffuse", lambert, True), lobe)
    return (shader, {"full": eevee_principled(g, lambert, lobe)}) if compat.EEVEE_BRANCH else shader
