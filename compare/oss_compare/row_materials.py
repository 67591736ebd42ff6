"""The materials of oss-compare's rows, built in Blender (the worker's
`Materials`): the paper's models through the add-on's node (scene-lit or
exact, a preset file's values on its sockets), Principled with and without
subsurface, and the ground truth, the exact medium inside a smooth
dielectric boundary (docs/reference.md). Blender side only."""

import math

import bpy
from oss_material import compat

SHADOW_RAYS_NODE = "shadow rays"  # the ground truth's Mix Shader: the Glass, or for shadow rays the Transparent


class Materials:
    """The comparison set for one preset; each material is made once."""

    def __init__(self, native, preset, light, mm_per_unit, light_radius, texture, preset_files=None,
                 reference="shadow-rays"):
        self.native, self.preset, self.light, self.texture = native, preset, light, texture
        self.reference = reference  # the ground truth's method (job.REFERENCES)
        self.preset_files = preset_files or {}  # {row: the values of its preset file} (job.preset_file_materials)
        self.mm_per_unit, self.light_radius = mm_per_unit, light_radius
        self.optics = native.Material(preset)
        self.cache = {}

    def get(self, model):
        if model not in self.cache:
            self.cache[model] = getattr(self, "_" + model.replace("-", "_"))() if model in (
                "principled", "principled-sss", "groundtruth") else self._oss(model)
        return self.cache[model]

    def _grey(self, tree):
        """The paper's grey-level texture: procedural noise between 0.45 and 0.9."""
        noise = tree.nodes.new("ShaderNodeTexNoise")
        noise.inputs["Scale"].default_value = 40.0
        ramp = tree.nodes.new("ShaderNodeValToRGB")
        ramp.color_ramp.elements[0].color = (0.45, 0.45, 0.45, 1.0)
        ramp.color_ramp.elements[1].color = (0.9, 0.9, 0.9, 1.0)
        tree.links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
        return ramp.outputs["Color"]

    def _oss(self, name):
        from oss_material import material as materials
        from .job import row_model
        model, mode = row_model(name.removesuffix("-fitted"))  # oss-fitted, oss-exact-fitted: their preset files
        mat = materials.new_material(self.native, model, self.preset, self.light, name=f"cmp {name}", mode=mode)
        node = materials.find_node(mat)
        if name in self.preset_files:  # --preset-file: the file's values on this model's sockets
            from oss_material import params
            fitted = self.native.Material(**self.preset_files[name]["values"])
            values = params.socket_values(self.native, model, fitted, mode)
            values.pop("mm_per_unit", None)  # driven by the scene's unit scale
            materials.set_values(node, values)
        if mode == "scene":
            if self.texture == "grey":  # only brdf passes the job's check
                mat.node_tree.links.new(self._grey(mat.node_tree), materials.socket(node, "texture_color"))
            return mat
        # The -exact models are the paper's equations to the letter: thickness
        # 0 (no attenuation of OSS's translucency), whatever the mesh holds, so
        # that they render the same with or without the bake of this process.
        thickness = materials.socket(node, "thickness")  # by identifier: the socket is named by its label
        for link in list(thickness.links):
            mat.node_tree.links.remove(link)
        thickness.default_value = 0.0
        materials.socket(node, "L_per_W").default_value = self.exact_L_per_W()
        if self.texture == "grey":
            t = mat.node_tree
            mix = t.nodes.new("ShaderNodeMixRGB")
            mix.blend_type, mix.inputs["Fac"].default_value = "MULTIPLY", 1.0
            t.links.new(node.outputs["Radiance"], mix.inputs["Color1"])
            t.links.new(self._grey(t), mix.inputs["Color2"])
            emission = t.nodes.new("ShaderNodeEmission")
            t.links.new(mix.outputs[0], emission.inputs["Color"])
            t.links.new(emission.outputs[0], t.nodes["Material Output"].inputs["Surface"])
        return mat

    def exact_L_per_W(self):
        """The exact models' L = light power / (4 pi R^2): the irradiance at
        the light's orbit, as the physically based materials receive it there."""
        return 1.0 / (4.0 * math.pi * self.light_radius ** 2)

    def _albedo(self):
        return self.native.R_d_total(sigma_a=self.optics.sigma_a, sigma_s=self.optics.sigma_s, eta=self.optics.eta)

    def _principled(self, sss=False):
        mat = bpy.data.materials.new("cmp principled" + ("-sss" if sss else ""))
        compat.enable_nodes(mat)
        bsdf = mat.node_tree.nodes["Principled BSDF"]
        albedo = self._albedo()
        bsdf.inputs["Base Color"].default_value = (*albedo, 1.0)
        if self.texture == "grey":
            t = mat.node_tree
            mix = t.nodes.new("ShaderNodeMixRGB")
            mix.blend_type, mix.inputs["Fac"].default_value = "MULTIPLY", 1.0
            mix.inputs["Color1"].default_value = (*albedo, 1.0)
            t.links.new(self._grey(t), mix.inputs["Color2"])
            t.links.new(mix.outputs[0], bsdf.inputs["Base Color"])
        bsdf.inputs["Roughness"].default_value = self.optics.alpha_x
        bsdf.inputs["IOR"].default_value = self.optics.eta
        if sss:
            c = self.native.dipole_constants(sigma_a=self.optics.sigma_a, sigma_s=self.optics.sigma_s,
                                             eta=self.optics.eta)
            # Mean free path 1/sigma_tr (mm) in scene units.
            radius = [1.0 / max(s, 1e-6) / self.mm_per_unit for s in c["sigma_tr"]]
            compat.principled_subsurface(bsdf, radius, albedo)
        return mat

    def _principled_sss(self):
        return self._principled(sss=True)

    def _fresnel_shadows(self, t, glass):
        """The boundary as shadow rays see it: a Transparent BSDF of colour
        (1 - F) / eta^2, F the dielectric Fresnel reflectance (index eta) of light that
        arrives from outside at the crossing's angle, so that a volume
        scattering point inside receives the light by next-event estimation
        (with the volume's attenuation along the shadow ray) instead of only
        by paths that leave through the sharp boundary and hit the light by
        chance, the source of the reference's fireflies. It ignores the bending
        of the light at its entry; the light is made invisible to rays after a
        transmission (light_setup), so that no path counts it twice."""
        geo = t.nodes.new("ShaderNodeNewGeometry")
        ior = t.nodes.new("ShaderNodeMath")  # Cycles' Fresnel node uses 1/IOR on back faces: give it 1/eta there
        ior.operation = "MULTIPLY_ADD"      # eta + backfacing * (1/eta - eta)
        ior.inputs[1].default_value = 1.0 / self.optics.eta - self.optics.eta
        ior.inputs[2].default_value = self.optics.eta
        t.links.new(geo.outputs["Backfacing"], ior.inputs[0])
        fresnel = t.nodes.new("ShaderNodeFresnel")
        t.links.new(ior.outputs[0], fresnel.inputs["IOR"])
        transmit = t.nodes.new("ShaderNodeInvert")  # 1 - F
        transmit.inputs["Fac"].default_value = 1.0
        t.links.new(fresnel.outputs[0], transmit.inputs["Color"])
        # (1 - F) / eta^2: Cycles' camera paths leave out the radiance scaling
        # (n_out / n_in)^2 of a refraction (Veach 1997, sec. 5.2), which cancels
        # between a path's refraction into the medium and its refraction out;
        # this path enters without one, so its exit's 1 / eta^2 is put here.
        scale = t.nodes.new("ShaderNodeVectorMath")
        scale.operation = "SCALE"
        scale.inputs["Scale"].default_value = 1.0 / self.optics.eta ** 2
        t.links.new(transmit.outputs[0], scale.inputs[0])
        transparent = t.nodes.new("ShaderNodeBsdfTransparent")
        t.links.new(scale.outputs[0], transparent.inputs["Color"])
        path = t.nodes.new("ShaderNodeLightPath")
        mix = t.nodes.new("ShaderNodeMixShader")
        mix.name = SHADOW_RAYS_NODE
        t.links.new(path.outputs["Is Shadow Ray"], mix.inputs["Fac"])
        t.links.new(glass, mix.inputs[1])
        t.links.new(transparent.outputs[0], mix.inputs[2])
        return mix.outputs[0]

    def _groundtruth(self):
        """The exact medium: a smooth dielectric boundary of index eta around a
        volume with sigma_a and sigma_s (reduced, isotropic), per scene unit."""
        mat = bpy.data.materials.new("cmp groundtruth")
        compat.enable_nodes(mat)
        t = mat.node_tree
        t.nodes.clear()
        out = t.nodes.new("ShaderNodeOutputMaterial")
        glass = t.nodes.new("ShaderNodeBsdfGlass")
        compat.sharp_glass(glass)
        glass.inputs["IOR"].default_value = self.optics.eta
        glass.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        t.links.new(self._fresnel_shadows(t, glass.outputs[0]), out.inputs["Surface"])
        sa = [x * self.mm_per_unit for x in self.optics.sigma_a]
        ss = [x * self.mm_per_unit for x in self.optics.sigma_s]
        add = t.nodes.new("ShaderNodeAddShader")
        # Cycles: Volume Scatter has sigma_s = density * color; Volume
        # Absorption has sigma_a = density * (1 - color).
        scatter = t.nodes.new("ShaderNodeVolumeScatter")
        ds = max(max(ss), 1e-9)
        scatter.inputs["Density"].default_value = ds
        scatter.inputs["Color"].default_value = (*[s / ds for s in ss], 1.0)
        scatter.inputs["Anisotropy"].default_value = 0.0
        absorb = t.nodes.new("ShaderNodeVolumeAbsorption")
        da = max(max(sa), 1e-9)
        absorb.inputs["Density"].default_value = da
        absorb.inputs["Color"].default_value = (*[1.0 - a / da for a in sa], 1.0)
        t.links.new(absorb.outputs[0], add.inputs[0])
        t.links.new(scatter.outputs[0], add.inputs[1])
        t.links.new(add.outputs[0], out.inputs["Volume"])
        if self.reference == "plain":
            plain_boundary(mat)
        return mat


def plain_boundary(mat):
    """The Glass for every ray, shadow rays too (they stop at the boundary)."""
    mix = mat.node_tree.nodes[SHADOW_RAYS_NODE]
    for link in list(mix.inputs["Fac"].links):
        mat.node_tree.links.remove(link)
    mix.inputs["Fac"].default_value = 0.0
