"""What EEVEE's frame time is made of, for the scene-lit OSS: the add-on's
material against the same node graph with parts of it taken out, and
against Principled without and with subsurface and the exact OSS, all
rendered interleaved frame by frame in one Blender process (ratios from one
session). The character close up (as bench/compare_timing.py; --scene
picks a classic scene instead: bunny, dragon or head), EEVEE, 16 samples,
with the thickness bake. Each variant is the OSS material's node
group, copied and edited:

  oss before (one graph)  the graph before EEVEE's branch, as Cycles
                          renders it: Diffuse + Translucent + Anisotropic
                          BSDFs, the Transparent BSDF of the shadow rays,
                          hashed shadows
  before, opaque shadows  without the shadow rays' Transparent BSDF
  before: diffuse + aniso. ... and without the Translucent BSDF
  before: diffuse + transl. ... without the Anisotropic BSDF instead
  diffuse only            one Diffuse BSDF: the cheapest material that
                          Blender's light loop lights (lights, shadows, world)
  emission only           the Diffuse BSDF's colour emitted: the same math,
                          no light loop (the frame's fixed cost)
  eevee full graph        EEVEE's own output (nodes/scene.py, EEVEE's
                          branch), its full graph (scene.EEVEE_GRAPHS): one
                          Principled BSDF (Lambert + the lobe) + Translucent +
                          the shadow rays' Transparent BSDF, hashed shadows
                          (the add-on's material before graph version 9)
  new, opaque shadows     ... without the shadow rays' Transparent BSDF
  new, no translucent     ... and without the Translucent BSDF
  new, specular node      EEVEE's branch with an EEVEE Specular BSDF in
                          place of its Principled BSDF (its cost)
  new, constant far side  EEVEE's full graph with constant colours for the
                          Translucent and Transparent BSDFs (without the
                          node math that feeds them: its cost)
  new, far-side diffuse   EEVEE's branch with a Diffuse BSDF of reversed
                          normal in place of its Translucent BSDF (the same
                          light through another closure: its cost)
  eevee opaque graph      the group's "opaque" output: Principled +
                          Translucent, opaque shadows (meshes without a bake)
  oss (add-on's graph)    the add-on's material as the assign and bake
                          operators leave it: the graph its meshes need
                          (eevee_graph.refresh_eevee_graph; on this baked
                          character "front", the Principled BSDF alone,
                          opaque shadows: printed)

With --preset-file (a scene-lit OSS preset file, such as make demo's
out/demo-closeup/fit/oss-fitted.json) every variant has its values.
--rows renders only the rows named (labels separated by ";", Principled with
subsurface always), for more frames of fewer rows.
Prints the median seconds per frame and each row's ratio to Principled with
subsurface.

    PYTHONPATH=build/plugin blender -b --factory-startup --python-use-system-env --python-exit-code 1 \\
        --python bench/eevee_closure_cost.py -- [--resolution 960x540] [--frames 1,31,61,91] [--preset-file F]
        [--rows "eevee full graph;oss (add-on's graph);principled"] [--scene head]
"""

import argparse
import json
import os
import statistics
import sys
import time

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="eevee_closure_cost.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--resolution", default="960x540")
    ap.add_argument("--frames", default="1,31,61,91")
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--preset-file", dest="preset_file", help="a scene-lit OSS preset file")
    ap.add_argument("--rows", help="the rows to render, labels separated by \";\" (default: all)")
    ap.add_argument("--scene", default="character", choices=("character", "bunny", "dragon", "head"),
                    help="oss-compare's scene: character (its close-up, the default), bunny, dragon or head")
    return ap.parse_args(argv)


def first(tree, *kinds):
    return next((n for n in tree.nodes if n.bl_idname in kinds), None)


def opaque_shadows(mat, tree, compat):
    """The shadow rays' Mix (nodes/scene.py through_body) bypassed."""
    for mix in [n for n in tree.nodes if n.bl_idname == "ShaderNodeMixShader" and n.inputs["Fac"].links
                and n.inputs["Fac"].links[0].from_node.bl_idname == "ShaderNodeLightPath"]:
        src = mix.inputs[1].links[0].from_socket
        for link in list(mix.outputs[0].links):
            tree.links.new(src, link.to_socket)
        tree.nodes.remove(mix)
    compat.set_shadows_read_shader(mat, False)


def one_graph(mat):
    """The material as before EEVEE's branch: its EEVEE output removed, so
    that EEVEE renders Cycles' graph (material.py wire_eevee_output)."""
    from oss_material import material as materials
    eevee = mat.node_tree.nodes.get(materials.EEVEE_OUTPUT_NAME)
    if eevee is not None:
        mat.node_tree.nodes.remove(eevee)
    for n in mat.node_tree.nodes:
        if n.bl_idname == "ShaderNodeOutputMaterial":
            n.target = "ALL"


def without(*kinds):
    def edit(mat, tree, compat):
        opaque_shadows(mat, tree, compat)
        for n in [n for n in tree.nodes if n.bl_idname in kinds]:
            tree.nodes.remove(n)  # its Add Shader input is left unlinked: no closure
    return edit


def _source(socket):
    return socket.links[0].from_socket if socket.links else None


def specular_node(mat, tree, compat):
    """EEVEE's branch with its Principled BSDF replaced by a Specular BSDF
    (Base Color = the Lambert colour, Specular = the lobe's colour: F0, with
    F90 = 1), the other option of issue 22 part 4, for its cost."""
    principled = first(tree, "ShaderNodeBsdfPrincipled")
    add = principled.inputs["Base Color"].links[0].from_node  # lambert + lobe colour (scene.eevee_principled)
    spec = tree.nodes.new("ShaderNodeEeveeSpecular")
    tree.links.new(_source(add.inputs[0]), spec.inputs["Base Color"])
    tree.links.new(_source(add.inputs[1]), spec.inputs["Specular"])
    tree.links.new(_source(principled.inputs["Roughness"]), spec.inputs["Roughness"])
    spec.inputs["Clear Coat"].default_value = 0.0
    for link in list(principled.outputs[0].links):
        tree.links.new(spec.outputs[0], link.to_socket)
    tree.nodes.remove(principled)


def far_side_diffuse(mat, tree, compat):
    """EEVEE's branch with its Translucent BSDF replaced by a Diffuse BSDF
    whose normal is the surface's reversed: the same light, (-NoL)+ / pi
    times the colour, through a Diffuse closure (its cost)."""
    geometry = tree.nodes.new("ShaderNodeNewGeometry")
    flip = tree.nodes.new("ShaderNodeVectorMath")
    flip.operation = "SCALE"
    flip.inputs["Scale"].default_value = -1.0
    tree.links.new(geometry.outputs["Normal"], flip.inputs[0])
    for translucent in [n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfTranslucent"]:
        diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
        tree.links.new(_source(translucent.inputs["Color"]), diffuse.inputs["Color"])
        tree.links.new(flip.outputs["Vector"], diffuse.inputs["Normal"])
        for link in list(translucent.outputs[0].links):
            tree.links.new(diffuse.outputs[0], link.to_socket)
        tree.nodes.remove(translucent)


def constant_far_side(mat, tree, compat):
    """EEVEE's branch with its Translucent BSDF's colour and the shadow
    rays' transmittance unlinked (constants): the closures without the
    node math that feeds them (the far side's math, its cost)."""
    for n in tree.nodes:
        if n.bl_idname in ("ShaderNodeBsdfTranslucent", "ShaderNodeBsdfTransparent") and n.inputs["Color"].links:
            tree.links.remove(n.inputs["Color"].links[0])
            n.inputs["Color"].default_value = (0.05, 0.02, 0.01, 1.0)


def emission_only(mat, tree, compat):
    opaque_shadows(mat, tree, compat)
    diffuse = first(tree, "ShaderNodeBsdfDiffuse")
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(diffuse.inputs["Color"].links[0].from_socket, emission.inputs["Color"])
    tree.links.new(emission.outputs[0], diffuse.outputs[0].links[0].to_socket)
    for n in [n for n in tree.nodes if n.bl_idname in ("ShaderNodeBsdfDiffuse", "ShaderNodeBsdfTranslucent",
                                                        compat.ANISOTROPIC_BSDF)]:
        tree.nodes.remove(n)


def main():
    args = parse_args()
    sys.path[:0] = [os.path.join(ROOT, d) for d in ("compare", "python-addon", "scenes")]
    import character
    import classic
    import oss_material
    from oss_material import compat, eevee_graph, material as materials
    from oss_material.native import load
    from oss_compare import row_materials, worker
    worker.compat = compat
    native = load()
    oss_material.register()
    res = tuple(int(x) for x in args.resolution.split("x"))
    frames = [int(f) for f in args.frames.split(",")]
    objs = worker._load_scene({"scene": args.scene, "camera": "closeup", "resolution": res, "frames": frames},
                              character)
    scene = objs["scene"]
    scene.render.engine = compat.EEVEE
    scene.eevee.taa_render_samples = args.samples
    files = {"oss": json.load(open(args.preset_file))} if args.preset_file else None
    mm_per_unit = character.MM_PER_UNIT if args.scene == "character" else classic.MM_PER_UNIT
    mats = row_materials.Materials(native, objs.get("preset", "skin1"), objs["light"], mm_per_unit,
                                   objs["light_radius"], None, files)
    targets = objs["meshes"]
    for obj in targets:
        obj.data.materials.clear()
        obj.data.materials.append(None)
    worker.bake_thickness(targets, "eevee", 1000.0 * scene.unit_settings.scale_length)

    def variant(label, edit, new=False):
        """The OSS material copied, with its own copy of the group, edited;
        unless `new`, as before EEVEE's branch (one_graph)."""
        mat = mats.get("oss").copy()
        mat.name = f"bench {label}"
        mat.pop(materials.MESHES_KEY, None)  # its edits stay: not followed by eevee_graph.follow_edits
        if not new:
            one_graph(mat)
        node = materials.find_node(mat)
        node.node_tree = node.node_tree.copy()
        edit(mat, node.node_tree, compat)
        return mat

    def keep(mat, tree, compat):
        pass

    def graph(label, name):
        """The add-on's material with its EEVEE graph set to `name`
        (scene.EEVEE_GRAPHS), its shadow mode with it."""
        mat = mats.get("oss").copy()
        mat.name = f"bench {label}"
        mat.pop(materials.MESHES_KEY, None)  # not followed by the add-on's handler (eevee_graph.follow_edits)
        mat[materials.EEVEE_GRAPH_KEY] = name
        materials.wire_eevee_output(mat, materials.find_node(mat))
        compat.set_shadows_read_shader(mat, name == "full")
        return mat

    def addon_graph():
        """The add-on's material, its graph picked for these meshes as the
        assign operator does (eevee_graph.refresh_eevee_graph)."""
        mat = mats.get("oss")
        for obj in targets:
            obj.material_slots[0].material = mat
        chosen = eevee_graph.refresh_eevee_graph(native, mat)
        rec = mat.get(materials.MESHES_KEY)
        print(f"the add-on's EEVEE graph for the baked character: {chosen} (thinnest bake "
              f"{rec['thinnest'] if rec else None} scene units), shadows read the shader: "
              f"{compat.shadows_read_shader(mat)}")
        return mat

    makers = {"oss before (one graph)": lambda: variant("before", keep),
              "before, opaque shadows": lambda: variant("opaque", opaque_shadows),
              "before: diffuse + aniso.": lambda: variant("no translucent", without("ShaderNodeBsdfTranslucent")),
              "before: diffuse + transl.": lambda: variant("no anisotropic", without(compat.ANISOTROPIC_BSDF)),
              "diffuse only": lambda: variant("diffuse", without("ShaderNodeBsdfTranslucent",
                                                                 compat.ANISOTROPIC_BSDF)),
              "emission only": lambda: variant("emission", emission_only),
              "eevee full graph": lambda: graph("full graph", "full"),
              "new, opaque shadows": lambda: variant("new opaque", opaque_shadows, new=True),
              "new, no translucent": lambda: variant("new no translucent", without("ShaderNodeBsdfTranslucent"),
                                                     new=True),
              "new, specular node": lambda: variant("specular node", specular_node, new=True),
              "new, far-side diffuse": lambda: variant("far-side diffuse", far_side_diffuse, new=True),
              "new, constant far side": lambda: variant("constant far side", constant_far_side, new=True),
              "eevee opaque graph": lambda: graph("opaque graph", "opaque"),
              "oss (add-on's graph)": addon_graph,
              "oss-exact": lambda: mats.get("oss-exact"),
              "principled": lambda: mats.get("principled"),
              "principled-sss": lambda: mats.get("principled-sss")}
    wanted = set(makers) if not args.rows else {w.strip() for w in args.rows.split(";")} | {"principled-sss"}
    unknown = wanted - set(makers)
    if unknown:
        raise SystemExit(f"unknown rows: {', '.join(sorted(unknown))} (rows: {', '.join(makers)})")
    # The copies first: the add-on's material is refreshed last, so that the
    # full graph's copies are made from it as assigned (graph "full").
    rows = {label: make() for label, make in makers.items() if label in wanted and label != "oss (add-on's graph)"}
    if "oss (add-on's graph)" in wanted:
        rows["oss (add-on's graph)"] = addon_graph()
    r = scene.render
    for mat in rows.values():  # shader compilation, apart, on a tiny render
        for obj in targets:
            obj.material_slots[0].material = mat
        size = (r.resolution_x, r.resolution_y)
        r.resolution_x, r.resolution_y = 32, 18
        scene.frame_set(frames[0])
        bpy.ops.render.render(write_still=False)
        r.resolution_x, r.resolution_y = size
    times = {k: [] for k in rows}
    for frame in frames:
        scene.frame_set(frame)
        for label, mat in rows.items():
            for obj in targets:
                obj.material_slots[0].material = mat
            t0 = time.perf_counter()
            bpy.ops.render.render(write_still=False)
            times[label].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    view = "close-up" if args.scene == "character" else args.scene
    print(f"\n{compat.blender_name()}, EEVEE, {view} {args.resolution}, {args.samples} samples, frames "
          f"{args.frames}, one process" + (f", OSS values of {args.preset_file}" if args.preset_file else "")
          + ": median seconds per frame, and / principled-sss")
    for label in rows:
        print(f"  {label:24s} {med[label]:7.3f} s  {med[label] / med['principled-sss']:5.2f}x")
    if "diffuse only" in med and "emission only" in med:
        print(f"  one Blender-lit closure (diffuse only) costs {med['diffuse only'] - med['emission only']:.3f} s "
              f"over the emitted graph; principled-sss {med['principled-sss'] - med['emission only']:.3f} s")
    oss_material.unregister()


if __name__ == "__main__":
    main()
