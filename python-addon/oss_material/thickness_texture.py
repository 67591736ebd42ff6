"""The thickness bake as a texture over a mesh's UVs (oss_material.gltf's
texture=True): the per-vertex bake interpolated at each texel centre as a
rasteriser interpolates the vertex attribute, the UV islands extended for
filtering at their seams. numpy over the mesh's loop triangles."""

import numpy as np

from .material import OssError

TEXTURE_MARGIN = 16  # texels the bake extends each UV island by (bilinear and mipmap filtering at seams)


def uv_index(obj, mesh):
    """The index of the mesh's active UV map (the exporter's TEXCOORD_<index>)."""
    uv = mesh.uv_layers.active
    if uv is None:
        raise OssError(f"'{obj.name}' has no UV map: texture=True writes the thickness as a texture over the mesh's "
                       f"active UV map (add one: UV > Unwrap, or export without the texture)")
    return [layer.name for layer in mesh.uv_layers].index(uv.name)


def raster(size, uv, tri, values):
    """A (size, size) float64 image over UV space (top row first: row r at
    glTF's v = (r + 0.5) / size, Blender's 1 - v) of the per-corner `values`
    interpolated over the triangles `tri` ((m, 3) indices into `uv` and
    `values`) at each texel centre, as a rasteriser interpolates a vertex
    attribute (barycentric, linear in UV); NaN outside every triangle."""
    out = np.full((size, size), np.nan)
    p = np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1) * size - 0.5  # texel-centre coordinates
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    keep = np.abs(area) > 1e-12
    tri, a, b, c, area = tri[keep], a[keep], b[keep], c[keep], area[keep]
    lo = np.clip(np.ceil(np.minimum(np.minimum(a, b), c) - 1e-9), 0, size - 1).astype(np.int64)
    hi = np.clip(np.floor(np.maximum(np.maximum(a, b), c) + 1e-9), 0, size - 1).astype(np.int64)
    extent = np.max(hi - lo, axis=1) + 1
    width = 1 << np.ceil(np.log2(np.maximum(extent, 1))).astype(np.int64)
    for w in np.unique(width):  # triangles in buckets of bounding boxes up to w x w texels
        idx = np.flatnonzero(width == w)
        step = max(1, (1 << 22) // int(w * w))
        grid = np.arange(w)
        for at in range(0, len(idx), step):
            k = idx[at:at + step]
            x = lo[k, 0, None, None] + grid[None, None, :]
            y = lo[k, 1, None, None] + grid[None, :, None]
            x, y = np.broadcast_arrays(x, y)
            ax, ay = a[k, 0, None, None], a[k, 1, None, None]
            bx, by = b[k, 0, None, None], b[k, 1, None, None]
            cx, cy = c[k, 0, None, None], c[k, 1, None, None]
            inv = 1.0 / area[k, None, None]
            wb = ((x - ax) * (cy - ay) - (y - ay) * (cx - ax)) * inv
            wc = ((bx - ax) * (y - ay) - (by - ay) * (x - ax)) * inv
            wa = 1.0 - wb - wc
            inside = (wa >= -1e-9) & (wb >= -1e-9) & (wc >= -1e-9) & (x <= hi[k, 0, None, None]) & \
                (y <= hi[k, 1, None, None])
            v = values[tri[k]]
            t = wa * v[:, 0, None, None] + wb * v[:, 1, None, None] + wc * v[:, 2, None, None]
            out[y[inside], x[inside]] = t[inside]
    return out


def dilate(image, margin):
    """`image` with its NaN texels within `margin` texels of a value filled
    (each pass: the mean of the filled 4-neighbours), the rest 0: the
    islands extended for bilinear and mipmap filtering at the UV seams."""
    image = image.copy()
    for _ in range(margin):
        empty = np.isnan(image)
        if not empty.any():
            break
        padded = np.pad(image, 1, constant_values=np.nan)
        near = np.stack([padded[:-2, 1:-1], padded[2:, 1:-1], padded[1:-1, :-2], padded[1:-1, 2:]])
        count = np.sum(~np.isnan(near), axis=0)
        total = np.nansum(near, axis=0)
        fill = empty & (count > 0)
        image[fill] = total[fill] / count[fill]
    return np.nan_to_num(image, nan=0.0)


def thickness_texture(mesh, values, size):
    """The thickness `values` (per vertex) of `mesh` over its active UV map,
    a (size, size) array, top row first, islands extended by TEXTURE_MARGIN."""
    mesh.calc_loop_triangles()
    tri = np.empty(3 * len(mesh.loop_triangles), dtype=np.int64)
    mesh.loop_triangles.foreach_get("loops", tri)
    corners = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", corners)
    uv = np.empty(2 * len(mesh.loops), dtype=np.float64)
    mesh.uv_layers.active.data.foreach_get("uv", uv)
    image = raster(size, uv.reshape(-1, 2), tri.reshape(-1, 3), values.astype(np.float64)[corners])
    return dilate(image, TEXTURE_MARGIN)
