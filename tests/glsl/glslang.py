"""Validation of generated shaders with the Khronos tools, shared by the
GLSL tests: glslangValidator on one file (stage from the extension); vk450
also compiled to SPIR-V and checked by spirv-val."""

import subprocess


def validate(path, target):
    if target == "vk450":
        spv = str(path) + ".spv"
        p = subprocess.run(["glslangValidator", "-V", "-o", spv, str(path)], capture_output=True, text=True)
        assert p.returncode == 0, p.stdout + p.stderr
        v = subprocess.run(["spirv-val", spv], capture_output=True, text=True)
        assert v.returncode == 0, v.stdout + v.stderr
    else:
        p = subprocess.run(["glslangValidator", str(path)], capture_output=True, text=True)
        assert p.returncode == 0, p.stdout + p.stderr
