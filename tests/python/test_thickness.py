"""oss.bake_thickness through the bindings: numpy round trip, the sphere's
analytic thickness, ValueError messages."""

import math

import numpy as np
import pytest

import oss


def icosphere(radius, levels):
    """(vertices (n, 3) float64, triangles (m, 3) int32), counter-clockwise from outside."""
    g = (1.0 + math.sqrt(5.0)) / 2.0
    v = [(-1, g, 0), (1, g, 0), (-1, -g, 0), (1, -g, 0), (0, -1, g), (0, 1, g),
         (0, -1, -g), (0, 1, -g), (g, 0, -1), (g, 0, 1), (-g, 0, -1), (-g, 0, 1)]
    v = [tuple(np.asarray(p, float) / np.linalg.norm(p)) for p in v]
    t = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        mid = {}

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = np.add(v[a], v[b])
                v.append(tuple(p / np.linalg.norm(p)))
                mid[key] = len(v) - 1
            return mid[key]

        nt = []
        for a, b, c in t:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            nt += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        t = nt
    return np.asarray(v) * radius, np.asarray(t, dtype=np.int32)


def test_sphere_is_the_cone_mean_of_2R():
    # The chord from a surface point at angle theta from the inward normal is
    # 2R cos(theta); over a 15 deg cone (uniform in solid angle) its mean is
    # 2R (1 + cos 15 deg) / 2 = 0.983 * 2R.
    R = 0.5
    v, t = icosphere(R, 4)
    thickness = oss.bake_thickness(v, t, v, v / R)
    assert isinstance(thickness, np.ndarray) and thickness.dtype == np.float64 and thickness.shape == (len(v),)
    assert np.all(np.abs(thickness / (2 * R) - 1) < 0.05)
    cone_mean = 2 * R * (1 + math.cos(math.radians(15))) / 2
    assert np.all(np.abs(thickness / cone_mean - 1) < 0.005)


def test_numpy_round_trip_and_options():
    v, t = icosphere(1.0, 2)
    origins = v[:5]
    a = oss.bake_thickness(v, t, origins, origins, cone_angle=0.0, rays=1)
    # Straight through the centre: the chord is the diameter (the facets lie
    # inside the sphere only where the ray meets them off a vertex).
    assert a == pytest.approx(2.0, abs=0.01)
    # Lists, int64 and float32 inputs, keyword and positional: the same values.
    b = oss.bake_thickness(v.astype(np.float32).tolist(), t.astype(np.int64), origins.tolist(), origins,
                           0.0, 1, 0.0, 1)
    assert np.allclose(a, b, rtol=1e-6)
    # The same seed gives the same values; another seed close ones.
    c1 = oss.bake_thickness(v, t, origins, origins, rays=8, seed=3)
    assert np.array_equal(c1, oss.bake_thickness(v, t, origins, origins, rays=8, seed=3))
    assert np.allclose(c1, oss.bake_thickness(v, t, origins, origins, rays=8, seed=4), rtol=0.02)
    # An open mesh (one triangle): max_distance.
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    assert oss.bake_thickness(tri, [[0, 1, 2]], [[0.2, 0.2, 0]], [[0, 0, 1]], max_distance=3.0).tolist() == [3.0]
    assert oss.bake_thickness(tri, [[0, 1, 2]], np.zeros((0, 3)), np.zeros((0, 3))).shape == (0,)


QUAD = (np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float), np.array([[0, 1, 2], [0, 2, 3]]))


@pytest.mark.parametrize("kwargs,message", [
    (dict(triangles=np.zeros((0, 3), int)), "mesh has no triangles"),
    (dict(triangles=[]), "mesh has no triangles"),
    (dict(triangles=[[0, 1, 4]]), r"triangles\[0\]\[2\] = 4 is out of range"),
    (dict(triangles=[[0, -1, 2]]), r"triangles\[0\]\[1\] = -1 is out of range"),
    (dict(triangles=[[0, 1.0, 2]]), "triangles: expected an \\(m, 3\\) array of integers"),
    (dict(triangles=[0, 1, 2]), r"triangles: expected shape \(m, 3\), got \(3,\)"),
    (dict(vertices=[[0, 0, math.nan]] * 4), r"vertices\[0\] = .* is not finite"),
    (dict(vertices=[[0, 0]] * 4), r"vertices: expected shape \(n, 3\), got \(4, 2\)"),
    (dict(vertices="abc"), "vertices: expected an \\(n, 3\\) array of numbers"),
    (dict(normals=[[0, 0, 1], [0, 0, 1]]), "origins and normals differ in size: 1 origins, 2 normals"),
    (dict(normals=[[0, 0, 0]]), r"normals\[0\] = .* is zero"),
    (dict(cone_angle=90.0), "cone_angle = 90 is out of range: expected 0 <= cone_angle <= 89"),
    (dict(cone_angle=math.nan), "cone_angle = nan is out of range"),
    (dict(rays=0), "rays = 0 is out of range: expected 1 <= rays <= 4096"),
    (dict(rays=5000), "rays = 5000 is out of range"),
    (dict(max_distance=-1.0), "max_distance = -1 is out of range"),
    (dict(max_distance=math.inf), "max_distance = inf is out of range"),
])
def test_value_errors_name_the_argument(kwargs, message):
    args = dict(vertices=QUAD[0], triangles=QUAD[1], origins=[[0.5, 0.5, 0]], normals=[[0, 0, 1]])
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        oss.bake_thickness(**args)


def test_validate_thickness_options():
    oss.validate_thickness_options(cone_angle=89.0, rays=4096)
    with pytest.raises(ValueError, match="rays = 0"):
        oss.validate_thickness_options(rays=0)
