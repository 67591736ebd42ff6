"""Renders a scene description of oss_compare.mitsuba_export with Mitsuba 3's
volumetric path tracer with spectral MIS (volpathmis: unbiased, no bounce
limit, no Russian roulette), the cross-check of the Cycles reference. bpy-free; needs the
`mitsuba` package (make deps installs it into .venv)."""

import json
import os

import numpy as np


def _mitsuba():
    try:
        import mitsuba as mi
    except ImportError:
        raise RuntimeError("Mitsuba 3 is not installed: make deps puts it into .venv (tools/venv-requirements.txt)") \
            from None
    if mi.variant() is None:
        # scalar_rgb, the CPU variant that needs nothing else: the LLVM ones JIT
        # through the system's libLLVM, and Debian 12's (15) aborts on
        # instructions that drjit 1.5 emits (fminimum).
        mi.set_variant(os.environ.get("OSS_MITSUBA_VARIANT", "scalar_rgb"))
    return mi


def version():
    """(Mitsuba's version, the variant it renders with)."""
    mi = _mitsuba()
    return mi.__version__, mi.variant()


def scene_dict(description, folder, samples, seed=0):
    """The Mitsuba scene of a description: an isotropic homogeneous medium
    inside a smooth dielectric of index eta on every mesh, sphere emitters."""
    mi = _mitsuba()
    T = mi.ScalarTransform4f
    cam = description["camera"]
    origin = np.array(cam["origin"])
    medium = description["medium"]
    sigma_t = [a + s for a, s in zip(medium["sigma_a"], medium["sigma_s"])]
    # albedo sigma_s / sigma_t, 0 where the medium neither scatters nor absorbs
    albedo = [s / t if t > 0 else 0.0 for s, t in zip(medium["sigma_s"], sigma_t)]
    scale = max(max(sigma_t), 1e-30)  # a vacuum: any scale of a zero colour
    scene = {
        "type": "scene",
        # No Russian roulette: Mitsuba's (from rr_depth, 5 by default) keeps a
        # path with probability min(throughput * eta^2, 0.95), so a walk of n
        # scatterings survives 0.95^n and returns 1 / 0.95^n: unbiased, but a
        # dense medium's walks of thousands of events almost all end at 0 and
        # the mean falls short (a white furnace around an albedo-1 sphere of
        # optical radius 130: 0.66, at any scale; without it, 1.000). Paths
        # end by absorption or by leaving; Cycles' roulette follows the
        # throughput and keeps high-albedo walks.
        # volpathmis: spectral MIS over the channels (Miller et al. 2019). The
        # plain volpath samples distances in one channel and weights the
        # others by their transmittance ratio, heavy-tailed in a chromatic
        # medium: a white furnace around the bunny (sigma_s 2.2 to 3.0 mm^-1,
        # no absorption) returned 0.91 to 0.96 at eta 1, its median 0.89;
        # volpathmis 0.99 to 1.01.
        "integrator": {"type": "volpathmis", "max_depth": -1, "rr_depth": 2 ** 31 - 1},
        "sensor": {
            "type": "perspective", "fov": cam["fov"], "fov_axis": cam["fov_axis"],
            "to_world": T().look_at(origin=origin.tolist(), target=(origin + np.array(cam["forward"])).tolist(),
                                    up=cam["up"]),
            "sampler": {"type": "independent", "sample_count": samples, "seed": seed},
            "film": {"type": "hdrfilm", "width": cam["width"], "height": cam["height"],
                     "rfilter": {"type": "box"}, "pixel_format": "rgba"},
        },
        # An RGB value of Mitsuba's lies in [0, 1]: sigma_t is its colour times its largest channel (scale).
        "medium": {"type": "homogeneous", "scale": scale,
                   "sigma_t": {"type": "rgb", "value": [t / scale for t in sigma_t]},
                   "albedo": {"type": "rgb", "value": albedo}, "phase": {"type": "isotropic"}, "id": "medium"},
    }
    if any(description["background"]):
        scene["world"] = {"type": "constant", "radiance": {"type": "rgb", "value": description["background"]}}
    for k, mesh in enumerate(description["meshes"]):
        scene[f"mesh{k}"] = {"type": "obj", "filename": os.path.join(folder, mesh["file"]), "face_normals": False,
                             "bsdf": {"type": "dielectric", "int_ior": medium["eta"], "ext_ior": 1.0},
                             "interior": {"type": "ref", "id": "medium"}}
    for k, light in enumerate(description["lights"]):
        # A null BSDF: rays pass through the sphere as through Blender's lights,
        # which occlude nothing. Without it Mitsuba gives an emitter shape a
        # diffuse surface that shades the medium from the world and the other
        # lights (a 5 cm sphere beside the 10 cm bunny: 0.905 of Cycles).
        scene[f"light{k}"] = {"type": "sphere", "center": light["center"], "radius": light["radius"],
                              "bsdf": {"type": "null"},
                              "emitter": {"type": "area", "radiance": {"type": "rgb", "value": light["radiance"]}}}
    return scene


def render(folder, samples, seed=0):
    """(h, w, 4) linear RGBA of folder/scene.json at `samples` per pixel."""
    mi = _mitsuba()
    with open(os.path.join(folder, "scene.json")) as f:
        description = json.load(f)
    scene = mi.load_dict(scene_dict(description, folder, samples, seed))
    return np.array(mi.render(scene, seed=seed, spp=samples), dtype=np.float32)


def main(argv):
    """python -m oss_compare.mitsuba_render FOLDER SAMPLES SEEDS: FOLDER/mitsuba-SEED.exr for seeds 1 to
    SEEDS (Mitsuba's seeds 0 to SEEDS - 1); prints Mitsuba's version and variant last."""
    folder, samples, seeds = argv[0], int(argv[1]), int(argv[2])
    mi = _mitsuba()
    for seed in range(1, seeds + 1):
        px = render(folder, samples, seed=seed - 1)
        path = os.path.join(folder, f"mitsuba-{seed}.exr")
        tmp = os.path.join(folder, f".mitsuba-{seed}.tmp-{os.getpid()}.exr")
        mi.Bitmap(px, mi.Bitmap.PixelFormat.RGBA).write(tmp)
        os.replace(tmp, path)
        print(f"Mitsuba seed {seed} of {seeds}: {path}", flush=True)
    print(*version())


if __name__ == "__main__":
    import sys
    try:
        main(sys.argv[1:])
    except RuntimeError as exc:
        print(f"oss_compare.mitsuba_render: error: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
        sys.exit(2)
