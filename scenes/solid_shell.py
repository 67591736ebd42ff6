"""The solids a subsurface medium needs, from scan meshes that are not
closed solids. bpy-free (numpy, scipy; closed_surface also scikit-image).

  outer_surface(vertices, triangles, up, voxel, rim) -> (vertices, triangles)
      the outer surface of a hollow shell (a scan hollowed for 3D printing,
      open at its base): the head
  closed_surface(vertices, triangles, voxel) -> (vertices, triangles)
      a closed 2-manifold near a surface with small holes, non-manifold
      edges and flipped triangles: the dragon (below outer_surface)

outer_surface:

The shell's cavity opens through its base, which stands on the plane of the
lowest vertex along axis `up`. Voxels of edge `voxel` (smaller than half the
wall) are marked where the surface passes (points sampled on every triangle
at a third of a voxel, so that consecutive samples fall in 26-adjacent
voxels; the scan's own small holes are closed first); the voxels below
the base's rim are blocked, which closes the opening; the air connected (6-adjacency, digital topology's
partner of a 26-connected wall: Kong and Rosenfeld 1989, "Digital topology:
introduction and survey") to the grid's border is the outside. A triangle is outer when a point a little way out
along its normal lies in the outside; the inner wall faces the sealed cavity
and the base's rim faces the blocked floor, so both are dropped. Of what is
left, the part holding the highest vertex is kept (separate parts such as
a pair of glasses go), and every hole is closed with a fan from its
centroid (the open base among them).
"""

import numpy as np

# Steps (in voxels) out along a triangle's normal at which it is tested: the
# first voxel beside the surface may itself be marked by the surface's
# samples where the surface runs oblique to the grid, so up to 3.5 voxels out.
_STEPS = (1.5, 2.5, 3.5)
_PAD = 4  # voxels of air around the shell, more than _STEPS reaches


def _triangle_samples(v, t, voxel, per_voxel):
    """Points on every triangle, no two neighbours further apart than
    voxel / per_voxel (a barycentric grid of n steps per triangle, n from its
    longest edge); yields arrays of points, one per n."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    longest = np.max([np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1),
                      np.linalg.norm(a - c, axis=1)], axis=0)
    steps = np.maximum(1, np.ceil(per_voxel * longest / voxel)).astype(int)
    for n in np.unique(steps):
        sel = steps == n
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = i + j <= n
        u, w = (i[keep] / n)[None, :, None], (j[keep] / n)[None, :, None]
        pa, pb, pc = a[sel][:, None, :], b[sel][:, None, :], c[sel][:, None, :]
        yield (pa + u * (pb - pa) + w * (pc - pa)).reshape(-1, 3)


def _surface_voxels(v, t, lo, voxel, shape):
    """Marks the voxels the triangles pass through (sampled at voxel / 3)."""
    grid = np.zeros(shape, dtype=bool)
    for points in _triangle_samples(v, t, voxel, 3.0):
        idx = np.floor((points - lo) / voxel).astype(int)
        grid[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    return grid


def _outside(v, t, up, voxel, rim):
    """(outside voxels, grid origin) of the shell, its base closed."""
    from scipy import ndimage
    lo = v.min(axis=0) - _PAD * voxel
    shape = tuple(np.ceil((v.max(axis=0) - lo) / voxel).astype(int) + _PAD + 1)
    wall = _surface_voxels(v, t, lo, voxel, shape)
    # The ground: every voxel reaching below the base's rim (its lowest
    # vertex + rim), so that the cavity's opening is closed however uneven
    # the rim is within `rim`. It costs the outer wall that height, which the
    # cap replaces.
    top = int(np.floor((v[:, up].min() + rim - lo[up]) / voxel))
    floor = [slice(None)] * 3
    floor[up] = slice(0, top + 1)
    wall[tuple(floor)] = True
    labels, _ = ndimage.label(~wall)  # 6-adjacency (the default structure)
    border = np.unique(np.concatenate([labels[0].ravel(), labels[-1].ravel(), labels[:, 0].ravel(),
                                       labels[:, -1].ravel(), labels[:, :, 0].ravel(), labels[:, :, -1].ravel()]))
    return np.isin(labels, border[border > 0]), lo


def _outer_triangles(v, t, up, voxel, rim):
    outside, lo = _outside(v, t, up, voxel, rim)
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    n = np.cross(b - a, c - a)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)  # no zero-area triangles (classic_meshes)
    centre = (a + b + c) / 3.0
    outer = np.zeros(len(t), dtype=bool)
    hi = np.array(outside.shape) - 1
    for k in _STEPS:
        idx = np.clip(np.floor((centre + k * voxel * n - lo) / voxel).astype(int), 0, hi)
        outer |= outside[idx[:, 0], idx[:, 1], idx[:, 2]]
    return t[outer]


def _part_of(t, vertex, count):
    """The triangles connected (through shared vertices) to `vertex`."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    rows = np.concatenate([t[:, 0], t[:, 1]])
    cols = np.concatenate([t[:, 1], t[:, 2]])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(count, count))
    _, label = connected_components(graph, directed=False)
    return t[label[t[:, 0]] == label[vertex]]


def _compact(v, t):
    used = np.zeros(len(v), dtype=bool)
    used[t.ravel()] = True
    return v[used], (np.cumsum(used) - 1)[t]


def _holes(t):
    """The boundary loops, each a list of vertices in the order of their
    triangles' edges (a hole of a surface oriented counter-clockwise from
    outside runs clockwise). Loops through a vertex with two boundary edges
    out of it are followed as they come; one that does not close is left."""
    half = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key = np.sort(half, axis=1)
    _, inverse, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    out = {}
    for a, b in half[count[inverse.ravel()] == 1]:
        out.setdefault(int(a), []).append(int(b))
    loops = []
    while out:
        start = next(iter(out))
        loop, a = [start], start
        while True:
            b = out[a].pop()
            if not out[a]:
                del out[a]
            if b == start:
                loops.append(loop)
                break
            if b not in out:
                break
            loop.append(b)
            a = b
    return loops


def _capped(v, t):
    """Closes every hole with a fan of triangles from its centroid."""
    new_v, new_t = [v], [t]
    count = len(v)
    for loop in _holes(t):
        if len(loop) < 3:
            continue
        new_v.append(v[loop].mean(axis=0)[None, :])
        ring = np.array(loop)
        # The hole's edge a -> b belongs to a triangle; the cap's triangle
        # runs b -> a, so that both face out.
        new_t.append(np.stack([np.roll(ring, -1), ring, np.full(len(ring), count)], axis=1))
        count += 1
    return np.concatenate(new_v), np.concatenate(new_t)


def outer_surface(vertices, triangles, up, voxel, rim):
    """The closed outer surface of a hollow shell open at its base (module
    docstring). `up`: the axis (0, 1, 2) the base stands on; `voxel`: the
    grid's edge in the mesh's units, under half the wall's thickness; `rim`:
    how far above the lowest vertex the base's rim reaches (its unevenness)."""
    v, t = np.asarray(vertices, dtype=np.float64), np.asarray(triangles, dtype=np.int64)
    v, t = _capped(v, t)  # the scan's own small holes first: the cavity leaks through them
    t = _outer_triangles(v, t, up, voxel, rim)
    t = _part_of(t, int(np.argmax(v[:, up])), len(v))
    v, t = _compact(v, t)
    return _capped(v, t)


# --- closed_surface: the zero level set of the surface's signed distance,
# sampled on a grid and polygonised by marching cubes (scikit-image's
# measure.marching_cubes, Lewiner et al. 2003, whose output on a grid whose
# border lies outside is closed, 2-manifold and free of self-intersections).
# The distance is exact (the closest point on the nearest triangle, Ericson,
# "Real-Time Collision Detection", 5.1.5) at the grid points near the
# surface, and signed by the angle-weighted pseudo-normal at that point
# (Baerentzen and Aanaes 2005: the face's normal, the sum of an edge's faces'
# normals, or a vertex's normals weighted by the faces' angles at it). The
# other grid points take the sign of a flood from the grid's border over the
# points not near the surface (capped first, so that the flood cannot pass
# the holes). Where a defect (a flipped triangle, an edge of three faces)
# gives a wrong sign, the grid keeps only the outside connected to its
# border and the largest solid part, so that no bubble or cavity is left.

_CANDIDATES = 16  # the triangles, nearest by centroid, whose exact distance is taken


def _closest(p, a, b, c):
    """(closest points on the triangles abc to the points p, region): region 0
    is the face, 1-3 the vertices a, b, c, 4-6 the edges ab, bc, ca."""
    ab, ac = b - a, c - a
    d1, d2 = (ab * (p - a)).sum(-1), (ac * (p - a)).sum(-1)
    d3, d4 = (ab * (p - b)).sum(-1), (ac * (p - b)).sum(-1)
    d5, d6 = (ab * (p - c)).sum(-1), (ac * (p - c)).sum(-1)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        q = a + ab * (vb / denom)[..., None] + ac * (vc / denom)[..., None]
        region = np.zeros(p.shape[:-1], dtype=np.int8)
        cases = [((vc <= 0) & (d1 >= 0) & (d3 <= 0), lambda: a + ab * (d1 / (d1 - d3))[..., None], 4),
                 ((vb <= 0) & (d2 >= 0) & (d6 <= 0), lambda: a + ac * (d2 / (d2 - d6))[..., None], 6),
                 ((va <= 0) & (d4 >= d3) & (d5 >= d6),
                  lambda: b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[..., None], 5),
                 ((d1 <= 0) & (d2 <= 0), lambda: a, 1), ((d3 >= 0) & (d4 <= d3), lambda: b, 2),
                 ((d6 >= 0) & (d5 <= d6), lambda: c, 3)]
        for mask, point, code in cases:  # in order: the vertices take precedence over the edges
            q[mask] = np.broadcast_to(point(), q.shape)[mask]
            region[mask] = code
    return q, region


def signed_distance(points, vertices, triangles, chunk=40000):
    """The distance from each point to the surface, negative inside (by the
    angle-weighted pseudo-normal at its closest point)."""
    from scipy.spatial import cKDTree
    v, t = vertices, triangles
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    n = np.cross(b - a, c - a)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)

    def angle(p, q, r):
        u, w = q - p, r - p
        cos = (u * w).sum(-1) / np.maximum(np.linalg.norm(u, axis=-1) * np.linalg.norm(w, axis=-1), 1e-300)
        return np.arccos(np.clip(cos, -1.0, 1.0))

    angles = np.stack([angle(a, b, c), angle(b, c, a), angle(c, a, b)], axis=1)
    vertex_n = np.zeros_like(v)
    for j in range(3):
        np.add.at(vertex_n, t[:, j], angles[:, j, None] * n)
    half = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    _, edge = np.unique(np.sort(half, axis=1), axis=0, return_inverse=True)
    edge = edge.ravel()
    edge_n = np.zeros((edge.max() + 1, 3))
    np.add.at(edge_n, edge, np.tile(n, (3, 1)))
    edge = edge.reshape(3, -1).T  # per triangle: its edges ab, bc, ca
    tree = cKDTree((a + b + c) / 3.0)
    k = min(_CANDIDATES, len(t))
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        p = points[s:s + chunk]
        cand = tree.query(p, k=k)[1].reshape(len(p), k)
        q, region = _closest(np.broadcast_to(p[:, None, :], (len(p), k, 3)), a[cand], b[cand], c[cand])
        d = np.linalg.norm(p[:, None, :] - q, axis=-1)
        r = np.arange(len(p))
        i = np.argmin(d, axis=1)
        f, g, qq = cand[r, i], region[r, i], q[r, i]
        pn = n[f]
        for code, j in ((1, 0), (2, 1), (3, 2)):
            m = g == code
            pn[m] = vertex_n[t[f[m], j]]
        for code, j in ((4, 0), (5, 1), (6, 2)):
            m = g == code
            pn[m] = edge_n[edge[f[m], j]]
        out[s:s + chunk] = np.where(((p - qq) * pn).sum(-1) >= 0.0, 1.0, -1.0) * d[r, i]
    return out


def _caps(v, t):
    """The mesh with every boundary (the edges of one triangle, grouped into
    connected sets) fanned from its centroid, orientation ignored: only to
    seal the flood's wall."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    key = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    edges, count = np.unique(key, axis=0, return_counts=True)
    e = edges[count == 1]
    if not len(e):
        return v, t
    _, label = connected_components(coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(len(v), len(v))),
                                    directed=False)
    part = np.unique(label[e[:, 0]], return_inverse=True)[1].ravel()
    centre = np.zeros((part.max() + 1, 3))
    np.add.at(centre, part, v[e[:, 0]] + v[e[:, 1]])
    centre /= 2.0 * np.bincount(part)[:, None]
    return np.concatenate([v, centre]), np.concatenate([t, np.stack([e[:, 0], e[:, 1], len(v) + part], axis=1)])


def _near_points(v, t, lo, voxel, shape):
    """Marks the grid points nearest to samples of the triangles (at half a
    voxel apart), and their 26 neighbours: every point within a voxel of the
    surface."""
    from scipy import ndimage
    near = np.zeros(shape, dtype=bool)
    for points in _triangle_samples(v, t, voxel, 2.0):
        idx = np.rint((points - lo) / voxel).astype(int)
        near[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    return ndimage.binary_dilation(near, structure=np.ones((3, 3, 3), dtype=bool))


def closed_surface(vertices, triangles, voxel):
    """A closed, consistently outward-oriented 2-manifold near the surface
    (vertices, triangles) (see above): marching cubes on its signed distance
    sampled every `voxel` (the mesh's units). Concavities whose opening is
    under about three voxels fill in (the flood does not enter them)."""
    from scipy import ndimage
    from skimage import measure
    v, t = np.asarray(vertices, dtype=np.float64), np.asarray(triangles, dtype=np.int64)
    lo = v.min(axis=0) - 3 * voxel
    shape = tuple(np.ceil((v.max(axis=0) - lo) / voxel).astype(int) + 4)
    near = _near_points(*_caps(v, t), lo, voxel, shape)
    labels, _ = ndimage.label(~near)  # 6-adjacency
    field = np.where(labels == labels[0, 0, 0], 4.0 * voxel, -4.0 * voxel)
    idx = np.argwhere(near)
    field[near] = signed_distance(lo + idx * voxel, v, t)
    # The outside connected to the border (6-adjacency) and the largest
    # solid part (26-adjacency, its digital partner: Kong and Rosenfeld 1989).
    labels, _ = ndimage.label(field > 0.0)
    outside = labels == labels[0, 0, 0]
    labels, _ = ndimage.label(~outside, structure=np.ones((3, 3, 3), dtype=bool))
    solid = labels == np.argmax(np.bincount(labels.ravel())[1:]) + 1
    field = np.where(solid, -np.maximum(np.abs(field), 1e-9 * voxel), np.abs(field))
    mv, mt, _, _ = measure.marching_cubes(field, 0.0, spacing=(voxel,) * 3, allow_degenerate=False)
    mv, mt = mv.astype(np.float64) + lo, mt.astype(np.int64)
    # Marching cubes may split the solid where it touches itself along a
    # grid edge only: the part holding the highest vertex is the surface.
    return _compact(mv, _part_of(mt, int(np.argmax(mv[:, 1])), len(mv)))
