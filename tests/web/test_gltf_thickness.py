"""Thickness in the browser (issue 23, part 2), the route of docs/threejs.md end
to end: Blender bakes and exports, three.js's GLTFLoader loads, the generated
material reads the bake.

1. In Blender 3.4 (tests/web/export_thickness.py): a sphere of radius
   R = 2 cm and a slab 2 mm thick, baked and exported in one call by the
   add-on (oss_material.gltf.export_gltf, Blender's own glTF exporter).
2. The .glb (its JSON and BIN chunks, parsed here): every primitive has a
   float SCALAR `_THICKNESS`; the sphere's values against the cone's mean
   chord 2R (1 + cos 15 deg) / 2 (each within 5% of 2R, their mean within
   0.5%), the slab's big faces' interior vertices against h x the cone's mean
   of 1 / cos (each within 0.5%), as tests/blender/test_thickness.py checks
   the bake itself.
3. In headless Chromium (web/page/gltf_thickness.js): the .glb loaded with
   GLTFLoader (which names the attribute `_thickness`), the scene-lit OSS
   module of `oss-glsl --target threejs` assigned to its meshes, a point light
   behind them. The render equals the core (`oss` module) at the position,
   normal and thickness the material's own vertex shader interpolates (a
   G-buffer pass), within 1e-4 relative (+1e-7 absolute) on 99.9% of the
   covered pixels and 1e-3 on all (points within a cosine of 0.02 of the
   light's or the view's horizon: finite only), as web.threejs_parity checks;
   the same meshes without the attribute equal the core at thickness 0, and
   the bake darkens them: the 2 mm slab glows red through, the 4 cm sphere
   goes dark.
4. The thickness texture (the same meshes exported again with texture=True,
   256 x 256 KHR_materials_volume textures over their UVs): in the file
   (check_texture), each texture decodes at the vertices' UVs to their
   _THICKNESS within the 8-bit step's half plus the bilinear filter's reach;
   in Chromium (check_map), GLTFLoader's MeshPhysicalMaterial (thicknessMap,
   thickness) given to createMaterial({ thicknessFrom }), the attribute
   deleted: the render equals the core at the thickness the map gives each
   pixel (within the tolerances above), and that thickness is within one
   step of the attribute's on 99% of the slab's faces' and the sphere's pixels.

Exit status 77 (CTest's skip) without Blender, Chromium or web/node_modules,
the reason printed.
"""

import argparse
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

import numpy as np

import oss

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import test_threejs as tj  # noqa: E402  (its core lights, comparison and tolerances)

SKIP = 77
PRESET = "skin1"
RASTER = 128
FOV = 40.0
OFFSET = [0.0, 0.0, -0.2]  # the glTF scene in the camera's view space (m)
LIGHTS = [{"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 0.05, "position": [0.0, 0.01, -0.35]}]
E_COS_15 = (1.0 + math.cos(math.radians(15.0))) / 2.0
E_INV_COS_15 = -math.log(math.cos(math.radians(15.0))) / (1.0 - math.cos(math.radians(15.0)))
SPHERE_R, SPHERE_X = 0.02, -0.035  # as export_thickness.py builds them (Blender's x is glTF's x)
SLAB_HALF, SLAB_H, SLAB_X = 0.03, 0.002, 0.035

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}
VOLUME = "KHR_materials_volume"


def skip(reason):
    print(f"SKIP: {reason}")
    sys.exit(SKIP)


def read_png_grey8(png):
    """The (h, w) uint8 array of an 8-bit greyscale PNG, filter 0 on every row
    (as oss_material.gltf writes it), top row first."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    at, idat, head = 8, b"", None
    while at < len(png):
        n, kind = struct.unpack_from(">I4s", png, at)
        body = png[at + 8:at + 8 + n]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + n
    w, h, depth, colour, _c, _f, interlace = head
    assert (depth, colour, interlace) == (8, 0, 0), head
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, w + 1)
    assert np.all(rows[:, 0] == 0), "a PNG filter other than 0"
    return rows[:, 1:]


def read_glb(path, textures=None):
    """{node name: {glTF attribute: (n, k) float array}} in the scene's space
    (the nodes' translation and scale applied to POSITION); with a dict
    `textures`, each node's KHR_materials_volume thickness texture into it:
    {node name: (image (h, w) uint8, thicknessFactor, the node's scale)}."""
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and length == len(data), (magic, version, length)
    size, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    doc = json.loads(data[20:20 + size])
    bin_at = 20 + size
    bin_size, kind = struct.unpack_from("<I4s", data, bin_at)
    assert kind == b"BIN\x00"
    blob = data[bin_at + 8:bin_at + 8 + bin_size]

    def accessor(i):
        acc = doc["accessors"][i]
        view = doc["bufferViews"][acc["bufferView"]]
        k = COMPONENTS[acc["type"]]
        assert acc["componentType"] == 5126 and view.get("byteStride", 4 * k) == 4 * k, acc
        at = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        return np.frombuffer(blob, np.float32, acc["count"] * k, at).reshape(-1, k).astype(np.float64), acc

    out = {}
    for node in doc["nodes"]:
        if "mesh" not in node:
            continue
        assert "rotation" not in node and "matrix" not in node, node
        attrs = {}
        for prim in doc["meshes"][node["mesh"]]["primitives"]:
            for name, i in prim["attributes"].items():
                values, acc = accessor(i)
                if name == "_THICKNESS":
                    assert acc["type"] == "SCALAR", acc
                attrs.setdefault(name, []).append(values)
        attrs = {k: np.concatenate(v) for k, v in attrs.items()}
        attrs["POSITION"] = attrs["POSITION"] * node.get("scale", [1, 1, 1]) + node.get("translation", [0, 0, 0])
        out[node["name"]] = attrs
        if textures is not None:
            for prim in doc["meshes"][node["mesh"]]["primitives"]:
                volume = doc["materials"][prim["material"]]["extensions"][VOLUME]
                assert volume["thicknessTexture"].get("texCoord", 0) == 0, volume
                image = doc["images"][doc["textures"][volume["thicknessTexture"]["index"]]["source"]]
                view = doc["bufferViews"][image["bufferView"]]
                assert image["mimeType"] == "image/png", image
                png = blob[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]]
                scale = float(np.prod(node.get("scale", [1, 1, 1]))) ** (1 / 3)
                textures[node["name"]] = (read_png_grey8(png), volume["thicknessFactor"], scale)
            assert VOLUME in doc.get("extensionsUsed", []), doc.get("extensionsUsed")
    return out


def check_glb(path, failures):
    nodes = read_glb(path)
    for name in ("Sphere", "Slab"):
        if "_THICKNESS" not in nodes.get(name, {}):
            failures.append(f"{name}: no _THICKNESS in {path} ({sorted(nodes.get(name, {}))})")
            return
    # glTF is Y up: Blender's (x, y, z) is glTF's (x, z, -y).
    s = nodes["Sphere"]
    r = np.linalg.norm(s["POSITION"] - [SPHERE_X, 0.0, 0.0], axis=1)
    t = s["_THICKNESS"][:, 0]
    assert np.all(np.abs(r - SPHERE_R) < 1e-6), "the sphere is not where export_thickness.py puts it"
    worst, mean = np.abs(t / (2 * SPHERE_R) - 1).max(), t.mean() / (2 * SPHERE_R * E_COS_15)
    print(f"glb sphere: {len(t)} vertices, _THICKNESS mean {t.mean() * 1000:.4f} mm (cone mean "
          f"{2 * SPHERE_R * E_COS_15 * 1000:.4f}, ratio {mean:.5f}), largest |t / 2R - 1| {worst:.4f}")
    if not (worst < 0.05 and abs(mean - 1) < 0.005):
        failures.append(f"sphere thickness: largest |t / 2R - 1| {worst:.4f} (limit 0.05), mean / cone mean "
                        f"{mean:.5f} (limit 0.5%)")
    b = nodes["Slab"]
    p, t = b["POSITION"], b["_THICKNESS"][:, 0]
    face = (np.abs(np.abs(p[:, 2]) - SLAB_H / 2) < 1e-7) & (np.abs(p[:, 0] - SLAB_X) < 0.999 * SLAB_HALF) & \
        (np.abs(p[:, 1]) < 0.999 * SLAB_HALF)
    ratio = t[face] / (SLAB_H * E_INV_COS_15)
    print(f"glb slab: {face.sum()} interior vertices of its big faces, t / (h x cone mean of 1/cos) "
          f"{ratio.min():.5f} .. {ratio.max():.5f}")
    if face.sum() != 98 or not np.all(np.abs(ratio - 1) < 0.005):
        failures.append(f"slab thickness: {face.sum()} interior vertices (98 expected), t / (h E) "
                        f"{ratio.min():.5f} .. {ratio.max():.5f} (limit 0.5%)")


def bilinear(image, uv):
    """`image` (top row first, glTF's v down) at glTF UVs `uv` ((n, 2)), as a
    GPU's bilinear filter with clamping to the edge samples it."""
    h, w = image.shape
    x = np.clip(uv[:, 0] * w - 0.5, 0, w - 1)
    y = np.clip(uv[:, 1] * h - 0.5, 0, h - 1)
    x0, y0 = np.minimum(np.floor(x).astype(int), w - 2), np.minimum(np.floor(y).astype(int), h - 2)
    fx, fy = x - x0, y - y0
    img = image.astype(np.float64)
    return ((1 - fy) * ((1 - fx) * img[y0, x0] + fx * img[y0, x0 + 1])
            + fy * ((1 - fx) * img[y0 + 1, x0] + fx * img[y0 + 1, x0 + 1]))


def check_texture(path, failures):
    """The texture=True export: each node's thickness texture, bilinear at
    its vertices' UVs, decodes to the vertex attribute _THICKNESS of the same
    file within half the 8-bit step (q / 2, q = thicknessFactor / 255) plus
    the bilinear filter's reach: at a vertex the four texels lie within one
    texel diagonal (sqrt 2 / size in UV) of it, in its triangles or the
    margin that extends them, so the filter moves the value by at most that
    times the largest UV gradient of the thickness over the vertex's
    triangles. The slab's and sphere's analytic checks hold within those
    limits widened by q / 2. Returns {node name: q in scene units}."""
    textures = {}
    nodes = read_glb(path, textures)
    steps, decoded = {}, {}
    for name in ("Sphere", "Slab"):
        image, factor, scale = textures[name]
        a = nodes[name]
        t, uv = a["_THICKNESS"][:, 0], a["TEXCOORD_0"]
        got = bilinear(image, uv) / 255.0 * factor * scale
        q = factor * scale / 255.0
        steps[name] = q
        # The largest UV gradient of the thickness over each vertex's triangles (the file's indices).
        grad = vertex_uv_gradient(path, name, uv, t)
        limit = q / 2 + grad * np.sqrt(2) / image.shape[0] + 1e-9
        err = np.abs(got - t)
        print(f"texture {name}: {image.shape[1]} x {image.shape[0]}, thicknessFactor {factor * 1000:.4f} mm (step q "
              f"{q * 1000:.4f} mm); at the {len(t)} vertices |texture - _THICKNESS| largest {err.max() * 1000:.4f} mm, "
              f"mean {err.mean() * 1000:.4f} mm, largest / limit {np.max(err / limit):.3f}; where the filter's "
              f"reach is under q / 2: largest {err[grad * np.sqrt(2) / image.shape[0] < q / 2].max() * 1000:.4f} mm")
        if not np.all(err <= limit):
            failures.append(f"texture {name}: |texture - _THICKNESS| up to {err.max() * 1000:.4f} mm, "
                            f"{np.sum(err > limit)} vertices over q / 2 + the filter's reach")
        decoded[name] = (got, limit)
    # The analytic checks of check_glb, each widened by the texture's limit.
    got, limit = decoded["Sphere"]
    worst = np.abs(got / (2 * SPHERE_R) - 1).max()
    print(f"texture sphere: largest |t / 2R - 1| {worst:.4f} (limit 0.05 + {limit.max() / (2 * SPHERE_R):.4f})")
    if not worst < 0.05 + limit.max() / (2 * SPHERE_R):
        failures.append(f"texture sphere: largest |t / 2R - 1| {worst:.4f}")
    got, limit = decoded["Slab"]
    p = nodes["Slab"]["POSITION"]
    face = (np.abs(np.abs(p[:, 2]) - SLAB_H / 2) < 1e-7) & (np.abs(p[:, 0] - SLAB_X) < 0.999 * SLAB_HALF) & \
        (np.abs(p[:, 1]) < 0.999 * SLAB_HALF)
    ratio = got[face] / (SLAB_H * E_INV_COS_15)
    widen = limit[face].max() / (SLAB_H * E_INV_COS_15)
    print(f"texture slab: interior vertices of its big faces, t / (h x cone mean of 1/cos) {ratio.min():.5f} .. "
          f"{ratio.max():.5f} (limit 0.005 + {widen:.5f})")
    if face.sum() != 98 or not np.all(np.abs(ratio - 1) < 0.005 + widen):
        failures.append(f"texture slab: t / (h E) {ratio.min():.5f} .. {ratio.max():.5f}")
    return steps


def vertex_uv_gradient(path, name, uv, t):
    """Per vertex of node `name` (its primitives' vertices concatenated, as
    read_glb), the largest |grad t| in UV units over the triangles using it."""
    with open(path, "rb") as f:
        data = f.read()
    size = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + size])
    blob = data[20 + size + 8:]
    node = next(n for n in doc["nodes"] if n.get("name") == name)
    grads, base = np.zeros(len(t)), 0
    for prim in doc["meshes"][node["mesh"]]["primitives"]:
        acc = doc["accessors"][prim["indices"]]
        view = doc["bufferViews"][acc["bufferView"]]
        dtype = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32}[acc["componentType"]]
        idx = np.frombuffer(blob, dtype, acc["count"], view.get("byteOffset", 0) + acc.get("byteOffset", 0))
        tri = idx.reshape(-1, 3).astype(np.int64) + base
        p, v = uv[tri], t[tri]
        e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        ok = np.abs(det) > 1e-14
        d1, d2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        gx = np.where(ok, (d1 * e2[:, 1] - d2 * e1[:, 1]) / np.where(ok, det, 1), 0)
        gy = np.where(ok, (d2 * e1[:, 0] - d1 * e2[:, 0]) / np.where(ok, det, 1), 0)
        g = np.hypot(gx, gy)
        for k in range(3):
            np.maximum.at(grads, tri[:, k], g)
        base += doc["accessors"][prim["attributes"]["POSITION"]]["count"]
    return grads


def check_map(work, report, model, lights, vis, grazing, cov, P, N, t, slab, steps, means, failures):
    """The texture route in Chromium: GLTFLoader's MeshPhysicalMaterial with
    KHR_materials_volume's map (linear data: NoColorSpace, glTF's flipY
    false), the module's createMaterial({ thicknessFrom }), the attribute
    deleted. The render equals the core at the thickness the map gives each
    pixel (its G-buffer pass) within the tolerances of the attribute's
    render; that thickness equals the attribute's interpolation within half
    the 8-bit step plus what the texture filter (bilinear, mipmaps over the
    seams' margin) moves, measured and bounded on the big faces of the slab
    and on the sphere; the slab still glows red and the sphere stays dark."""
    texture = {m["name"]: m for m in report.get("texture_meshes", [])}
    print("texture meshes: " + ", ".join(f"{n} ({m['material']}, thickness {m['thickness'] * 1000:.4f} mm, map "
                                         f"{m['map']}, colorSpace '{m['colorSpace']}', flipY {m['flipY']})"
                                         for n, m in sorted(texture.items())))
    if sorted(texture) != ["Slab", "Sphere"] or not all(m["map"] and m["colorSpace"] == "" and m["flipY"] is False
                                                        for m in texture.values()):
        failures.append(f"GLTFLoader's texture meshes: {texture}")
        return
    gm, img = read(work, "gbuf_map"), read(work, "map")
    if not np.array_equal(gm[:, :3], read(work, "gbuf_position")[:, :3]):
        failures.append("the texture export's geometry does not rasterise as the attribute export's")
    tm = gm[cov, 3]
    ref = np.asarray(model.radiance_lit(P, N, np.zeros_like(P), -P, lights, visibility=vis, thickness=tm))
    rel, _bad, checked = tj.compare("map", img[cov, :3], ref, grazing, rel=tj.RASTER_REL)
    q999 = np.quantile(rel, 0.999)
    print(f"map: {cov.sum()} pixels ({checked} checked), thickness {tm.min() * 1000:.3f} .. {tm.max() * 1000:.3f} mm; "
          f"against the core at the map's thickness: 99.9% quantile {q999:.1e}, largest {rel.max():.1e}")
    if not (q999 <= tj.RASTER_REL and rel.max() <= tj.RASTER_MAX_REL):
        failures.append(f"map: 99.9% quantile {q999:.2e} (limit {tj.RASTER_REL:g}), largest {rel.max():.2e} "
                        f"(limit {tj.RASTER_MAX_REL:g})")
    if np.abs(img[~cov, :3]).max() != 0.0:
        failures.append("map: light outside the meshes")
    # The map's thickness against the attribute's, per pixel; the slab's big faces
    # 3 mm (4 texels of its 256-texel map) inside their edges, where the 19 mm rim's
    # values do not reach through the filter.
    face = slab & (np.abs(P[:, 0] - SLAB_X) < SLAB_HALF - 0.003) & (np.abs(P[:, 1] - OFFSET[1]) < SLAB_HALF - 0.003)
    lit = read(work, "lit")[cov, :3]
    for part, m, q in (("slab faces", face, steps["Slab"]), ("sphere", ~slab, steps["Sphere"])):
        d = np.abs(tm[m] - t[m])
        r = np.abs(img[cov][m, :3] - lit[m]) / np.maximum(lit[m], 1e-30)
        print(f"map {part}: {m.sum()} pixels, |t_map - t_attribute| mean {d.mean() * 1000:.4f} mm, 99% "
              f"{np.quantile(d, 0.99) * 1000:.4f} mm, largest {d.max() * 1000:.4f} mm (q / 2 = {q / 2 * 1000:.4f} mm); "
              f"radiance against the attribute's render: median {np.median(r):.2e}, 99% {np.quantile(r, 0.99):.2e} "
              f"relative")
        if not np.quantile(d, 0.99) <= q:
            failures.append(f"map {part}: 99% of |t_map - t_attribute| {np.quantile(d, 0.99) * 1000:.4f} mm, over "
                            f"the step q {q * 1000:.4f} mm")
    slab_map, sphere_map = img[cov][slab, :3].mean(axis=0), img[cov][~slab, :3].mean(axis=0)
    print(f"map: mean radiance slab {np.array2string(slab_map, precision=3)} (attribute "
          f"{np.array2string(means['lit']['slab'], precision=3)}), sphere {np.array2string(sphere_map, precision=3)}")
    if not (slab_map[0] > 2 * slab_map[1] > 4 * slab_map[2] and slab_map[0] > 10 * sphere_map[0]):
        failures.append(f"map: the back-lit render does not show the attenuation: slab {slab_map}, sphere {sphere_map}")


def read(work, name):
    return tj.read(work, name, RASTER, RASTER)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--oss-glsl", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--screenshot")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    args = ap.parse_args()
    if not shutil.which(args.blender):
        skip(f"no Blender ({args.blender})")
    node = tj.browser_prerequisites(args.chromium)

    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    t0 = time.time()
    glb, glb_tex = os.path.join(work, "thickness.glb"), os.path.join(work, "thickness_texture.glb")
    subprocess.run([args.blender, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
                    "--python", os.path.join(HERE, "export_thickness.py"), "--", glb, glb_tex],
                   check=True, stdout=subprocess.DEVNULL)
    t_blender = time.time() - t0
    failures = []
    check_glb(glb, failures)
    steps = check_texture(glb_tex, failures)

    subprocess.run([args.oss_glsl, "--target", "threejs", "--model", "oss", "--preset", PRESET, "--lights", "2",
                    "-o", os.path.join(work, "skin.js")], check=True)
    with open(os.path.join(work, "config.json"), "w") as f:
        json.dump({"module": "skin.js", "gltf": "thickness.glb", "gltf_texture": "thickness_texture.glb",
                   "raster": RASTER, "fov": FOV, "offset": OFFSET,
                   "lights": LIGHTS}, f, indent=1)
    report = tj.run_page(node, work, args.chromium, RASTER, RASTER, args.screenshot,
                         page="page/index.html?module=gltf_thickness")
    print(f"browser {report['browser']}, three r{report['three']}, {report['unmasked_renderer']}; meshes "
          + ", ".join(f"{m['name']} ({m['vertices']} vertices: {', '.join(m['attributes'])})"
                      for m in report["meshes"]))
    if sorted(m["name"] for m in report["meshes"]) != ["Slab", "Sphere"] or \
            not all("_thickness" in m["attributes"] for m in report["meshes"]):
        failures.append("GLTFLoader's meshes lack the attribute _thickness")

    gp, gn = read(work, "gbuf_position"), read(work, "gbuf_normal")
    cov = gn[:, 3] > 0.5
    P, N, t = gp[cov, :3], tj.unit(gn[cov, :3]), gp[cov, 3]
    model = oss.make_model("oss", oss.Material(PRESET))
    lights, vis, _edge = tj.core_lights(LIGHTS, P)
    grazing = np.abs(np.sum(N * tj.unit(-P), axis=1)) < tj.MIN_COS
    for d in tj.light_dirs(LIGHTS, P):
        grazing |= np.abs(np.sum(N * d, axis=1)) < tj.MIN_COS
    # The slab: the pixels whose interpolated position is on its big faces.
    slab = np.abs(P[:, 0] - SLAB_X) < SLAB_HALF
    means = {}
    for name, thickness in (("lit", t), ("flat", np.zeros_like(t))):
        img = read(work, name)
        ref = np.asarray(model.radiance_lit(P, N, np.zeros_like(P), -P, lights, visibility=vis, thickness=thickness))
        rel, _bad, checked = tj.compare(name, img[cov, :3], ref, grazing, rel=tj.RASTER_REL)
        q = np.quantile(rel, 0.999)
        print(f"{name}: {cov.sum()} pixels ({checked} checked), thickness {thickness.min() * 1000:.3f} .. "
              f"{thickness.max() * 1000:.3f} mm; against the core: 99.9% quantile {q:.1e}, largest {rel.max():.1e}")
        if cov.sum() < 2000 or not (q <= tj.RASTER_REL and rel.max() <= tj.RASTER_MAX_REL):
            failures.append(f"{name}: {cov.sum()} pixels, 99.9% quantile {q:.2e} (limit {tj.RASTER_REL:g}), "
                            f"largest {rel.max():.2e} (limit {tj.RASTER_MAX_REL:g})")
        if np.abs(img[~cov, :3]).max() != 0.0:
            failures.append(f"{name}: light outside the meshes")
        means[name] = {part: img[cov][m, :3].mean(axis=0) for part, m in (("slab", slab), ("sphere", ~slab))}
    for part in ("slab", "sphere"):
        lit, flat = means["lit"][part], means["flat"][part]
        print(f"{part}: mean radiance with _THICKNESS {np.array2string(lit, precision=3)}, without "
              f"{np.array2string(flat, precision=3)} (red {lit[0] / flat[0]:.3f}x, blue {lit[2] / flat[2]:.2e}x)")
    slab_lit, sphere_lit = means["lit"]["slab"], means["lit"]["sphere"]
    # The bake attenuates: the slab (2 mm) keeps a red glow, the sphere (4 cm) goes dark.
    if not (slab_lit[0] > 2 * slab_lit[1] > 4 * slab_lit[2] and slab_lit[0] > 10 * sphere_lit[0]
            and np.all(means["flat"]["sphere"] > 10 * sphere_lit)):
        failures.append(f"the back-lit render does not show the attenuation: slab {slab_lit}, sphere {sphere_lit}")
    check_map(work, report, model, lights, vis, grazing, cov, P, N, t, slab, steps, means, failures)
    print(f"total {time.time() - t0:.1f} s (Blender {t_blender:.1f} s)")
    tj.finish(failures)


if __name__ == "__main__":
    main()
