"""SPIR-V cost per extra light of the scene-lit shaders: each model's `vk450
--lights N` fragment shader (skin1, highp, baked; with the thickness
attribute, the default export, and with --no-thickness), compiled with
glslangValidator -V and optimised with spirv-opt -O, as bench/shader_cost.py
does. The light loop stays a loop in the optimised SPIR-V (its bound is
OSS_MAX_LIGHTS, its exit oss_light_count), so the static count does not grow
with N; what one more light costs is one trip of the loop: the instructions
of the loop's blocks (from its header to its merge block, structural
markers excluded, as shader_cost.py counts). Also printed: the instructions
outside the loop (paid once per fragment) and the total.

A trip of the loop includes the light's own evaluation from the light arrays
(scene_light.glsl's oss_scene_light: type, falloff, spot mask, usability).
An engine that evaluates its lights itself (three.js's RE_Direct) calls only
the model's per-light entry node_oss_<model>_light(point, L, E, radiance):
its cost is measured as the difference between a host shader that calls it
for two lights and one that calls it for one (L and E read from a uniform
block, the per-point node_oss_<model>_lit_point once), both optimised the same
way: the model's own instructions per extra light, comparable to Filament's
24 SPIR-V instructions (and 1 texture fetch) that its subsurface model adds
per light over its standard one.

    /usr/bin/python3 bench/shader_cost_lights.py [--oss-glsl build/glsl/oss-glsl] [--lights 8]
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

MODELS = ["brdf", "bssrdf", "oss"]
STRUCTURAL = {"OpFunction", "OpFunctionEnd", "OpLabel", "OpSelectionMerge", "OpLoopMerge"}


def blocks(dis):
    """The function bodies' blocks: (label id, [opcodes], merge label or None)."""
    out, cur, inside = [], None, False
    for line in dis.splitlines():
        m = re.search(r"\b(Op\w+)", line)
        if not m:
            continue
        op = m.group(1)
        if op == "OpFunction":
            inside = True
        if not inside:
            continue
        if op == "OpLabel":
            cur = [re.match(r"\s*(%\w+)", line).group(1), [], None]
            out.append(cur)
        elif cur is not None:
            cur[1].append(op)
            if op == "OpLoopMerge":
                cur[2] = line.split("OpLoopMerge")[1].split()[0]
        if op == "OpFunctionEnd":
            inside, cur = False, None
    return out


def cost(oss_glsl, model, lights, thickness, tmp):
    frag = os.path.join(tmp, f"{model}_{lights}_{int(thickness)}.frag")
    cmd = [oss_glsl, "--model", model, "--target", "vk450", "--preset", "skin1", "--lights", str(lights), "-o", frag]
    if not thickness:
        cmd.append("--no-thickness")
    subprocess.run(cmd, check=True)
    spv, opt = frag + ".spv", frag + ".opt.spv"
    subprocess.run(["glslangValidator", "-V", "-o", spv, frag], check=True, capture_output=True)
    subprocess.run(["spirv-opt", "-O", spv, "-o", opt], check=True)
    dis = subprocess.run(["spirv-dis", "--raw-id", opt], check=True, capture_output=True, text=True).stdout
    bl = blocks(dis)
    count = lambda ops: sum(1 for op in ops if op not in STRUCTURAL)
    total = sum(count(b[1]) for b in bl)
    loops = [i for i, b in enumerate(bl) if b[2]]
    if len(loops) != 1:
        raise RuntimeError(f"{model}: expected one loop in the optimised SPIR-V, found {len(loops)}")
    head = loops[0]
    merge = bl[head][2]
    end = next(i for i in range(head, len(bl)) if bl[i][0] == merge)
    per_light = sum(count(b[1]) for b in bl[head:end])
    return total, per_light


def count(spv_text):
    return sum(1 for b in blocks(spv_text) for op in b[1] if op not in STRUCTURAL)


def entry_cost(oss_glsl, model, lights, thickness, tmp):
    """Instructions of the per-light entry: a host shader calling it for `lights` lights."""
    cmd = [oss_glsl, "--model", model, "--target", "vk450", "--preset", "skin1", "--lights", "1", "--snippet"]
    if not thickness:
        cmd.append("--no-thickness")
    snippet = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    calls = "".join(f"  node_oss_{model}_light(point, oss_bench_L[{j}].xyz, oss_bench_E[{j}].xyz, r);\n"
                    for j in range(lights))
    host = ("#version 450\n" + snippet +
            "layout(std140, set = 0, binding = 5) uniform OssBench { vec4 oss_bench_L[8]; vec4 oss_bench_E[8]; };\n"
            "layout(location = 0) in vec3 v_position;\nlayout(location = 1) in vec3 v_normal;\n"
            "layout(location = 2) in vec3 v_tangent;\nlayout(location = 4) in float v_thickness;\n"
            "layout(location = 0) out vec4 c;\n"
            "void main() {\n  OssLitPoint point;\n"
            f"  node_oss_{model}_lit_point(v_position, v_normal, v_tangent, -v_position, v_thickness, point);\n"
            "  vec3 r = vec3(0.0);\n" + calls + "  c = vec4(r, 1.0);\n}\n")
    frag = os.path.join(tmp, f"entry_{model}_{lights}_{int(thickness)}.frag")
    with open(frag, "w") as f:
        f.write(host)
    spv, opt = frag + ".spv", frag + ".opt.spv"
    subprocess.run(["glslangValidator", "-V", "-o", spv, frag], check=True, capture_output=True)
    subprocess.run(["spirv-opt", "-O", spv, "-o", opt], check=True)
    dis = subprocess.run(["spirv-dis", "--raw-id", opt], check=True, capture_output=True, text=True).stdout
    return count(dis)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-glsl", default=os.path.join("build", "glsl", "oss-glsl"))
    ap.add_argument("--lights", type=int, default=8)
    args = ap.parse_args(argv)
    print(f"scene-lit fragment shader, vk450, --lights {args.lights}, highp, baked skin1; SPIR-V after spirv-opt -O")
    print("per extra light: one trip of the light loop (the light's evaluation from the arrays included);"
          " per-light entry: node_oss_<model>_light alone (L and E given, as three.js's RE_Direct gives them)")
    print(f"{'model':8s} {'thickness':>9s} {'total':>6s} {'per extra light':>15s} {'once per fragment':>17s}"
          f" {'per-light entry':>15s}")
    with tempfile.TemporaryDirectory() as tmp:
        for model in MODELS:
            for thickness in (True, False):
                total, per = cost(args.oss_glsl, model, args.lights, thickness, tmp)
                entry = entry_cost(args.oss_glsl, model, 2, thickness, tmp) - \
                    entry_cost(args.oss_glsl, model, 1, thickness, tmp)
                print(f"{model:8s} {'yes' if thickness else 'no':>9s} {total:6d} {per:15d} {total - per:17d}"
                      f" {entry:15d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
