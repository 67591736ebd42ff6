"""The glsl330 snippet inside Blender's own GPU module: each model's
node_oss_<model> is compiled by the GPU module (a GPUShaderCreateInfo, the
way that 3.4, 4.x and 5.x all offer), drawn into an RGBA32F offscreen buffer
at known shading points (one pixel each), and the pixels are compared with
the core (the `oss` module). This is what "EEVEE-compatible"
means for the export: Blender's GLSL dialect and GPU module accept it and it
computes the core's numbers.

Run (the gpu module draws only with a window, so under Xvfb, without -b):
  xvfb-run -a blender --factory-startup --python-exit-code 1 --python gpu_snippet_parity.py -- \
      --oss-glsl build/glsl/oss-glsl --module build/plugin
"""

import argparse
import os
import subprocess
import sys
import traceback

REL_TOL, ABS_TOL, MIN_COS = 1e-4, 1e-7, 0.02
W, H = 64, 32
ADDON_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "python-addon")

# The shader's interface, declared through the GPU module (compat.gpu_shader:
# GPUShaderCreateInfo, the one way that every supported Blender offers), so
# the GLSL below holds bodies only, no in/out/uniform declarations.
ATTRIBUTES = [("VEC3", "a_position"), ("VEC3", "a_normal"), ("VEC3", "a_tangent"), ("VEC2", "a_pixel")]
VARYINGS = [("VEC3", "v_position"), ("VEC3", "v_normal"), ("VEC3", "v_tangent")]
CONSTANTS = [("VEC2", "u_viewport"), ("VEC3", "oss_camera_position"), ("VEC3", "oss_light_position"),
             ("VEC3", "oss_light_color"), ("FLOAT", "oss_light_L")]
OUTPUTS = [("VEC4", "frag_color")]

VERTEX = """
void main() {
  v_position = a_position;
  v_normal = a_normal;
  v_tangent = a_tangent;
  gl_Position = vec4((a_pixel + 0.5) / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
"""

FRAGMENT_MAIN = """
void main() {
  vec3 radiance;
  NODE(v_position, v_normal, v_tangent, oss_camera_position - v_position, oss_light_position,
       oss_light_color, oss_light_L, radiance);
  frag_color = vec4(radiance, 1.0);
}
"""


def args_after_dashes():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--oss-glsl", required=True)
    ap.add_argument("--module", required=True, help="folder holding the oss module")
    return ap.parse_args(argv)


def main():
    args = args_after_dashes()
    sys.path.insert(0, args.module)
    sys.path.insert(0, ADDON_DIR)
    import gpu
    import numpy as np
    import oss
    from oss_material import compat
    print(f"{compat.blender_name()}, GPU backend {compat.gpu_backend()}")

    rng = np.random.default_rng(3)
    n = W * H
    P = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
    N = rng.normal(size=(n, 3))
    N = (N / np.linalg.norm(N, axis=1, keepdims=True)).astype(np.float32)
    T = rng.normal(size=(n, 3)).astype(np.float32)
    pixel = np.stack([np.arange(n) % W, np.arange(n) // W], axis=1).astype(np.float32)
    camera = np.array([0.3, 0.5, 4.0], np.float32)
    light = np.array([0.5, 1.5, 2.0], np.float32)
    color, L = np.array([1.0, 0.9, 0.8], np.float32), np.float32(2.0)

    V = camera.astype(np.float64) - P
    Ld = light.astype(np.float64) - P
    cosv = np.einsum("ij,ij->i", N, V / np.linalg.norm(V, axis=1, keepdims=True))
    cosl = np.einsum("ij,ij->i", N, Ld / np.linalg.norm(Ld, axis=1, keepdims=True))
    conditioned = (np.abs(cosv) > MIN_COS) & (np.abs(cosl) > MIN_COS)

    material = oss.Material("skin1")
    failures = []
    for model in oss.MODELS:
        snippet = subprocess.run([args.oss_glsl, "--model", model, "--target", "glsl330", "--snippet",
                                  "--preset", "skin1"], check=True, capture_output=True, text=True).stdout
        shader = compat.gpu_shader(VERTEX, snippet + FRAGMENT_MAIN.replace("NODE", f"node_oss_{model}"),
                                   attributes=ATTRIBUTES, varyings=VARYINGS, constants=CONSTANTS, outputs=OUTPUTS)
        # The vertex buffer's own format, every attribute as F32: an attribute
        # that the compiler dropped (the tangent of an isotropic baked Ward
        # lobe) is then left unbound, where batch_for_shader would take its
        # type from the shader (none, for a dropped one).
        content = {"a_position": P, "a_normal": N, "a_tangent": T, "a_pixel": pixel}
        vertex_format = gpu.types.GPUVertFormat()
        for name, values in content.items():
            vertex_format.attr_add(id=name, comp_type="F32", len=values.shape[1], fetch_mode="FLOAT")
        vbo = gpu.types.GPUVertBuf(vertex_format, n)
        for name, values in content.items():
            vbo.attr_fill(name, values.tolist())
        batch = gpu.types.GPUBatch(type="POINTS", buf=vbo)
        offscreen = gpu.types.GPUOffScreen(W, H, format="RGBA32F")
        with offscreen.bind():
            fb = gpu.state.active_framebuffer_get()
            fb.clear(color=(-1.0, -1.0, -1.0, -1.0))
            shader.bind()
            shader.uniform_float("u_viewport", (W, H))
            shader.uniform_float("oss_camera_position", camera.tolist())
            shader.uniform_float("oss_light_position", light.tolist())
            shader.uniform_float("oss_light_color", color.tolist())
            shader.uniform_float("oss_light_L", float(L))
            batch.draw(shader)
            buf = fb.read_color(0, 0, W, H, 4, 0, "FLOAT")
        offscreen.free()
        px = np.array(buf.to_list(), dtype=np.float64).reshape(H * W, 4)[:, :3]
        want = oss.make_model(model, material).radiance(P.astype(np.float64), N.astype(np.float64),
                                                         T.astype(np.float64), V, light.astype(np.float64),
                                                         color.astype(np.float64), float(L))
        finite = np.all(np.isfinite(px)) and np.all(px >= 0)
        err = np.abs(px - want)[conditioned]
        ok = err <= REL_TOL * np.abs(want[conditioned]) + ABS_TOL
        rel = float(np.max(err / np.maximum(np.abs(want[conditioned]), 1e-3)))
        print(f"Blender GPU module, {model}: max rel error {rel:.2e} over {int(conditioned.sum())} points; "
              f"all finite and >= 0: {finite}")
        if not finite or not np.all(ok):
            failures.append(model)
    if failures:
        raise SystemExit(f"gpu_snippet_parity: mismatch with the core for {failures}")
    print("gpu_snippet_parity: all models match the core")


if __name__ == "__main__":
    # A windowed Blender 4.3 does not quit on wm.quit_blender() from a startup
    # script; os._exit quits every version, with the script's status.
    status = 0
    try:
        main()
    except SystemExit as exc:
        print(exc)
        status = 1
    except Exception:
        traceback.print_exc()
        status = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
