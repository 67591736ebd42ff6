"""Shader cost report, the analogue of the paper's Tables 2 and 3: for each
model, the instruction count of the fragment shader's optimised SPIR-V
(glslangValidator -V, then spirv-opt -O), its texture fetches, uniforms and
compiled size in bytes; and the targets: OSS at most 1.15x the BRDF model's
instructions and at most 0.8x the scaled BSSRDF's, with no texture fetch.
The table measures the paper's models (--no-thickness: eq. (6) without our
thickness transmittance); the last line, what the thickness attribute adds.

    /usr/bin/python3 bench/shader_cost.py [--oss-glsl build/glsl/oss-glsl]
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

MODELS = ["brdf", "bssrdf", "oss"]


def spirv_stats(oss_glsl, model, workdir, uniforms, isotropic=False, thickness=False):
    frag = os.path.join(workdir, f"{model}{'_u' if uniforms else ''}{'_i' if isotropic else ''}"
                                 f"{'_t' if thickness else ''}.frag")
    cmd = [oss_glsl, "--model", model, "--target", "vk450", "--preset", "skin1", "-o", frag]
    if not thickness:
        cmd.append("--no-thickness")
    if uniforms:
        cmd.append("--uniforms")
    if isotropic and model != "bssrdf":
        cmd.append("--isotropic")
    subprocess.run(cmd, check=True)
    spv, opt = frag + ".spv", frag + ".opt.spv"
    subprocess.run(["glslangValidator", "-V", "-o", spv, frag], check=True, capture_output=True)
    subprocess.run(["spirv-opt", "-O", spv, "-o", opt], check=True)
    subprocess.run(["spirv-val", opt], check=True)
    dis = subprocess.run(["spirv-dis", "--raw-id", opt], check=True, capture_output=True, text=True).stdout
    body, inside = [], False
    for line in dis.splitlines():
        op = re.search(r"\b(Op\w+)", line)
        if not op:
            continue
        if op.group(1) == "OpFunction":
            inside = True
        if inside:
            body.append(op.group(1))
        if op.group(1) == "OpFunctionEnd":
            inside = False
    # Executable instructions: the function bodies without structural markers.
    structural = {"OpFunction", "OpFunctionEnd", "OpLabel", "OpSelectionMerge", "OpLoopMerge"}
    instructions = sum(1 for op in body if op not in structural)
    fetches = sum(1 for op in body if op.startswith("OpImage") and "Sample" in op or op == "OpImageFetch")
    ext = sum(1 for line in dis.splitlines() if "OpExtInst" in line and "%" in line)
    inputs = subprocess.run([oss_glsl, "--model", model, "--preset", "skin1", "--list-uniforms"], check=True,
                            capture_output=True, text=True).stdout.strip().splitlines()
    return dict(instructions=instructions, fetches=fetches, ext=ext, size=os.path.getsize(opt),
                material_uniforms=len(inputs) if uniforms else 0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-glsl", default=os.path.join("build", "glsl", "oss-glsl"))
    args = ap.parse_args(argv)
    if not os.access(args.oss_glsl, os.X_OK):
        ap.error(f"--oss-glsl {args.oss_glsl}: not an executable (run make first)")
    frame_uniforms = 4 + 3  # transforms/camera (4) + light position, colour, L (3)
    with tempfile.TemporaryDirectory() as tmp:
        rows = {m: (spirv_stats(args.oss_glsl, m, tmp, False), spirv_stats(args.oss_glsl, m, tmp, True),
                    spirv_stats(args.oss_glsl, m, tmp, True, isotropic=True))
                for m in MODELS}
        thick = (spirv_stats(args.oss_glsl, "oss", tmp, False, thickness=True),
                 spirv_stats(args.oss_glsl, "oss", tmp, True, thickness=True))
    print("fragment shader, vk450, point light, highp, skin1; SPIR-V after spirv-opt -O")
    print(f"{'model':8s} {'instr (baked)':>13s} {'instr (uniforms)':>16s} {'(unif., iso.)':>13s} {'ext. math':>9s} "
          f"{'fetches':>7s} {'uniforms':>13s} {'bytes (baked)':>13s} {'bytes (unif.)':>13s}")
    for m in MODELS:
        b, u, iso = rows[m]
        print(f"{m:8s} {b['instructions']:13d} {u['instructions']:16d} {iso['instructions']:13d} {b['ext']:9d} "
              f"{b['fetches']:7d} {frame_uniforms:>4d} + {u['material_uniforms']:<6d} {b['size']:13d} {u['size']:13d}")
    for mode, i in (("baked", 0), ("uniforms", 1), ("uniforms --isotropic", 2)):
        br, bs, o = (rows[m][i]["instructions"] for m in MODELS)
        r1, r2 = o / br, o / bs
        met = r1 <= 1.15 and r2 <= 0.80 and rows["oss"][i]["fetches"] == 0
        print(f"{mode:20s}: OSS / BRDF = {r1:.2f}x (target <= 1.15x), OSS / BSSRDF = {r2:.2f}x (target <= 0.80x), "
              f"OSS texture fetches {rows['oss'][i]['fetches']}: {'met' if met else 'NOT met'}")
    tb, tu = (t["instructions"] for t in thick)
    print(f"OSS with the thickness attribute (the default export): {tb} instructions baked "
          f"(+{tb - rows['oss'][0]['instructions']}, {tb / rows['brdf'][0]['instructions']:.2f}x the BRDF model), "
          f"{tu} with uniforms (+{tu - rows['oss'][1]['instructions']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
