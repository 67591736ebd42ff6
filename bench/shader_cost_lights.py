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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-glsl", default=os.path.join("build", "glsl", "oss-glsl"))
    ap.add_argument("--lights", type=int, default=8)
    args = ap.parse_args(argv)
    print(f"scene-lit fragment shader, vk450, --lights {args.lights}, highp, baked skin1; SPIR-V after spirv-opt -O")
    print(f"{'model':8s} {'thickness':>9s} {'total':>6s} {'per extra light':>15s} {'once per fragment':>17s}")
    with tempfile.TemporaryDirectory() as tmp:
        for model in MODELS:
            for thickness in (True, False):
                total, per = cost(args.oss_glsl, model, args.lights, thickness, tmp)
                print(f"{model:8s} {'yes' if thickness else 'no':>9s} {total:6d} {per:15d} {total - per:17d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
