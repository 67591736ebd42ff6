"""The scene-lit mode's light-loop helpers: the models as Blender BSDFs, so
that Blender's own light loop calls them once per light, with each light's
colour, power, falloff and shadows, and the world. Each model's graph is the
`scene` function of its module (nodes/oss.py, nodes/bssrdf.py,
nodes/brdf.py), built from the closures here. The per-light forms are the
core's `radiance_lit` (core/include/oss/models.h):

    OSS:    f_d rho_d / pi NoL+  +  f_d 20 rho_ts / pi exp(-sigma_tr t_mm) (-NoL)+  +  f_s f_ward NoL+
    BRDF:   albedo / pi NoL+  +  f_ward NoL+
    BSSRDF: (1 - Fdr) Ft(NoV) R_d / pi (NoL+ + R_d(t_mm) / R_d(0) (-NoL)+)

each times the light's irradiance E and visibility. The Lambert terms are
Diffuse BSDFs and the far-side terms Translucent BSDFs, both exact in EEVEE
and Cycles (their colours are per-pixel values computed here). Ward's lobe is
not a Blender BSDF; the closest one, and the approximation, are in `ward_lobe`.

Light through the body: a renderer's shadow ray from a point on the far side
toward the light meets the body's own lit side, so the far side of a closed
mesh would always be in shadow. The attenuation through the body therefore
rides on the shadow rays (`through_body`): for them the surface is a
Transparent BSDF of colour exp(-sigma_tr t_mm) (OSS) or R_d(t_mm) / R_d(0)
(BSSRDF), t the baked thickness where the ray crosses it, and the Translucent
BSDF carries the rest of the term (`far_side_gate` closes it where the
thickness lets almost nothing through). Where the light reaches the far side after
one crossing, this is the core's term with the thickness at the crossing; a
torso (t ~ 0.2 m) stays opaque, an ear lets red light through, and the body's
shadows on other objects are attenuated alike. Without a bake (t = 0) the body
is opaque to shadow rays. Cycles applies the colour per channel; EEVEE's
hashed shadow maps (the material's shadow mode) apply its mean, and EEVEE's
own graph gives the Translucent BSDF the hue back (eevee_graphs).

EEVEE's branch (issue 22, part 4): each BSDF closure costs EEVEE's light
loop a pass over the lights (bench/eevee_closure_cost.py), and EEVEE draws the
Anisotropic BSDF as an isotropic GGX lobe anyway. So each model also returns
a graph for EEVEE alone (the group's "EEVEE BSDF" output, wired by the
material to a Material Output whose target is EEVEE; Cycles' output keeps
the graph above): the Lambert term and Ward's lobe in one Principled BSDF
(`eevee_principled`). EEVEE's Specular BSDF would carry both colours
apart, but its lobe's reflectance is F0 A + B with F90 = 1 (split-sum A, B),
so a material with rho_s = 0 still gets B's lobe (measured on the test
scene: up to 29% over the Lambert term at grazing view). And the models
that read the thickness (OSS, the scaled BSSRDF) get one EEVEE graph for
each set of far-side closures the meshes need (EEVEE_GRAPHS): the
Translucent BSDF only where a bake may let light through or there is no
bake, the shadow rays' Transparent BSDF only where a bake lets light
through; the material picks one (material.eevee_graph). Blender 4.x keeps
the graph above for both engines (compat.EEVEE_BRANCH); there the material's
shadow mode alone follows the same choice."""

from .. import compat


def ward_lobe(g, s, p, color=None):
    """Ward's lobe through Blender's Anisotropic BSDF (Beckmann), whose
    microfacet BRDF is D G / (4 NoL NoV) with the same exponent as Ward's
    (Walter et al. 2007, eq. 25; Ward 1992, eq. 5a), D = exp(...) / (pi ax ay
    cos^4 theta_h). So, with a Blender colour c:
        Ward original / Blender = (rho_s / c) cos^4(theta_h) sqrt(NoL NoV) / G
        Ward Duer     / Blender = (rho_s / c) cos^4(theta_h) / G
        Ward balanced / Blender = (rho_s / c) NoL NoV / (cos^2(theta_d) G).
    The light-dependent factors cannot enter a light loop. At the lobe's peak
    (the mirror direction, NoL = NoV = cos theta_d) and with G ~ 1 they are
    cos^4(theta_h) if c = rho_s NoV (original) or c = rho_s (the others); and
    cos^4(theta_h) = 1 / (1 + tan^2 theta_h)^2, with tan^2 theta_h ~ ax ay
    over the lobe (Beckmann's mean slope), is replaced by its lobe value
    1 / (1 + ax ay)^2. Measured on the test scene (tests/blender), this brings
    Cycles' highlight energy from 1.18x Ward's to 0.99x (isotropic 0.3).

    Cycles' roughness r and anisotropy a give alpha_x alpha_y = r^4 and alpha_y / alpha_x = 1 / (1 - a)^2 (a >= 0), or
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
    original = g.is_choice(p["ward_variant"], "ward_variant", "original")
    c_v = g.select(original, NoV, 1.0)
    cos4 = g.div(1.0, g.prod(g.add(1.0, g.mul(ax, ay)), g.add(1.0, g.mul(ax, ay))))
    scale = g.prod(p["rho_s"], c_v, cos4)
    bsdf = g.node(compat.ANISOTROPIC_BSDF, distribution="BECKMANN")
    # color None: white (the BRDF model); else a colour socket (OSS's f_s).
    g.feed(bsdf.inputs["Color"],
           nonnegative_color(g, g.combine(scale, scale, scale) if color is None else g.scale(color, scale)))
    g.feed(bsdf.inputs["Roughness"], roughness)
    g.feed(bsdf.inputs["Anisotropy"], anisotropy)
    g.feed(bsdf.inputs["Tangent"], s["T"])
    return bsdf.outputs[0]


def eevee_principled(g, lambert, lobe):
    """EEVEE only: the Lambert term (colour `lambert`, l) and Ward's lobe
    (the Anisotropic BSDF `lobe` of ward_lobe, colour c, which EEVEE draws as
    an isotropic GGX lobe of the same roughness times its split-sum
    reflectance c (A + B)) in one Principled BSDF. EEVEE 3.x's Principled
    (node_bsdf_principled, GGX) with Specular 0 and Metallic m draws a Lambert
    term of colour (1 - m) b and the same GGX lobe with F0 = F90 = m b, that
    is m b (A + B): the Anisotropic BSDF's form. With b = l + c and
    m = sum(c) / sum(b), both terms keep their energy summed over the
    channels exactly, and each channel exactly where c is proportional to l
    (c = 0 included: rho_s = 0 leaves the Lambert term exact); otherwise the
    lobe takes b's hue and the Lambert term gives up the difference,
    c_i - m b_i per channel (measured by tests/blender/test_scene_lit.py)."""
    color, roughness = (_fed(lobe.node.inputs[name]) for name in ("Color", "Roughness"))
    base = g.vadd(lambert, color)
    m = g.div(_channel_sum(g, color), _channel_sum(g, base))  # Blender's safe divide: 0 / 0 = 0
    bsdf = g.node("ShaderNodeBsdfPrincipled", distribution="GGX")
    g.feed(bsdf.inputs["Base Color"], base)
    g.feed(bsdf.inputs["Metallic"], g.clamp01(m))
    g.feed(bsdf.inputs["Specular"], 0.0)
    g.feed(bsdf.inputs["Roughness"], roughness)
    return bsdf.outputs[0]


def _channel_sum(g, v):
    x, y, z = g.split(v)
    return g.add(g.add(x, y), z)


def _fed(socket):
    """What feeds an input: the linked output, or its own value."""
    return socket.links[0].from_socket if socket.links else (
        tuple(socket.default_value)[:3] if hasattr(socket.default_value, "__len__") else socket.default_value)


def nonnegative_color(g, color):
    """A BSDF colour never below 0: a value typed or linked out of the
    parameters' ranges must not make negative light."""
    return g.vmath("MAXIMUM", color, (0.0, 0.0, 0.0))


def color_bsdf(g, kind, color, nonnegative=False):
    """A BSDF of `color` (already >= 0 when `nonnegative`)."""
    n = g.node(kind)
    g.feed(n.inputs["Color"], color if nonnegative else nonnegative_color(g, color))
    return n.outputs[0]


# Below this transmittance (the largest channel's) the far side of a baked
# body gets no light: the shadow rays would bring less than 1e-4 of the term
# (Cycles), and EEVEE's shadow maps, biased, let the Translucent BSDF through
# just past the terminator of a thick part (seen as a lit seam on a torso).
OPAQUE_TRANSMITTANCE = 1e-4


def far_side_gate(g, transmittance, t_mm):
    """0 where a baked thickness lets less than OPAQUE_TRANSMITTANCE through,
    1 elsewhere (no bake included: there the shadows decide)."""
    x, y, z = g.split(transmittance)
    opaque = g.mul(g.gt(t_mm, 0.0), g.lt(g.max(g.max(x, y), z), OPAQUE_TRANSMITTANCE))
    return g.sub(1.0, opaque)


def through_body(g, shader, transmittance, t_mm):
    """For shadow rays, a Transparent BSDF of colour `transmittance` where the
    body has a thickness (t > 0); elsewhere, and for every other ray, `shader`."""
    transparent = g.node("ShaderNodeBsdfTransparent")
    g.feed(transparent.inputs["Color"], g.scale(transmittance, g.gt(t_mm, 0.0)))
    light_path = g.node("ShaderNodeLightPath")
    mix = g.node("ShaderNodeMixShader")
    g.tree.links.new(light_path.outputs["Is Shadow Ray"], mix.inputs["Fac"])
    g.tree.links.new(shader, mix.inputs[1])
    g.tree.links.new(transparent.outputs[0], mix.inputs[2])
    return mix.outputs[0]


# EEVEE's graphs of a model that reads the thickness (OSS, the scaled BSSRDF),
# each with only the closures that the meshes under the material need
# (material.eevee_graph decides which; the group has one output each,
# nodes/group.py EEVEE_OUTPUTS, and EEVEE compiles only the nodes that reach
# the Material Output it renders):
#   "full"    the lit side + the Translucent BSDF, through_body's Transparent
#             BSDF for the shadow rays (with hashed shadows): a mesh with a
#             bake that lets light through somewhere, or meshes not known;
#   "opaque"  the lit side + the Translucent BSDF, no Transparent BSDF
#             (opaque shadows): no mesh has a bake. Exact: where t = 0 the
#             Transparent BSDF's colour is 0 (through_body), so the body is
#             opaque to shadow rays with it or without it;
#   "front"   the lit side alone (one closure, opaque shadows): every mesh
#             has a bake whose thinnest point closes far_side_gate, so the
#             Translucent BSDF's colour is 0 on every pixel, and the shadow
#             rays' transmittance is below OPAQUE_TRANSMITTANCE everywhere
#             (the light through the body that the Transparent BSDF would let
#             past is below 1e-4 of the term's, as far_side_gate's rule).
# Without a bake the Translucent BSDF stays: there its colour is the core's
# far-side term at t = 0 (transmittance 1), and Blender's shadows decide
# where it shows. On a closed mesh the shadows hide it but for EEVEE's
# shadow-map seam past the terminator; on an open mesh (a leaf, a plane of
# skin), under a light without shadows, or on an object that casts none, it
# is the whole far-side light; and neither the lights' settings nor the
# mesh's closedness are fixed when the material is assigned. Measured by
# tests/blender/test_scene_lit.py (test_translucent_closure_without_a_bake,
# EEVEE 3.4): on the closed test sphere it adds 3.2e-4 (OSS) and 2.2e-3
# (BSSRDF) of the frame's light, on 56 and 57 pixels; on the floor lit from
# below, all of that side's light (without it: 0).
EEVEE_GRAPHS = ("full", "opaque", "front")


def eevee_graphs(g, lit_side, translucent_colour, transmit, t_mm):
    """{graph name: shader} of EEVEE_GRAPHS, from the lit side's closure, the
    Translucent BSDF's colour and the shadow rays' transmittance
    (through_body). EEVEE's hashed shadow maps pass the mean of the
    transmittance's channels, grey, so EEVEE's Translucent BSDF takes the
    crossing's hue, `crossing_hue`: a lamp's light through the body arrives
    with each channel in the core's ratios, at mean / max of its level. The
    factor is 1 in the largest channel and below it in the others, not
    transmit / mean (the core's level too), because EEVEE lights the
    Translucent BSDF with the world unshadowed by the body: there a factor
    above 1 would brighten light that the truth attenuates (measured on the
    bunny's marble: +0.03 in red, 1.7x the truth's back-lit red, against
    +0.01 before). So every channel of both the lamps' and the world's far-side
    light is as close to the core's as without the factor, or closer. The
    crossing's thickness is taken as the far-side point's own (the bake is
    the chord through the point); the factor is 1 without a bake (t = 0)."""
    translucent = color_bsdf(g, "ShaderNodeBsdfTranslucent", g.vmul(translucent_colour, crossing_hue(g, transmit)))
    both = add_shaders(g, lit_side, translucent)
    return {"full": through_body(g, both, transmit, t_mm), "opaque": both, "front": lit_side}


def crossing_hue(g, transmit):
    """transmit / max(transmit), per channel (Blender's safe divide: 0 where
    every channel is 0, where far_side_gate has closed the term anyway)."""
    x, y, z = g.split(transmit)
    top = g.max(g.max(x, y), z)
    return g.vmath("DIVIDE", transmit, g.combine(top, top, top))


def add_shaders(g, *shaders):
    out = shaders[0]
    for sh in shaders[1:]:
        n = g.node("ShaderNodeAddShader")
        g.tree.links.new(out, n.inputs[0])
        g.tree.links.new(sh, n.inputs[1])
        out = n.outputs[0]
    return out
