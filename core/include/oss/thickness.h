// Local thickness of a closed mesh, baked by ray casting (Embree 3).
//
// What it measures. The "local thickness" of translucency maps in real-time
// rendering: how far light travels through the body behind a surface point,
// computed like ambient occlusion with the normal inverted (Barre-Brisebois &
// Bouchard, "Approximating Translucency for a Fast, Cheap and Convincing
// Subsurface-Scattering Look", GDC 2011). In scene units.
//
// Definition. For an origin p with outward unit normal n (n is normalised
// here), `rays` rays leave p - eps * n in directions d_i spread over the cone
// of half angle `cone_angle` around -n. A ray's length is |x_i - p|, where x_i
// is its first hit at which it EXITS the body: dot(d_i, Ng) > 0, with Ng the
// geometric normal of the hit triangle, (v1 - v0) x (v2 - v0), outward for
// counter-clockwise winding as in Blender's meshes. Hits where the ray ENTERS
// a surface (dot <= 0: it faces the triangle; degenerate triangles count as
// this) are skipped and the ray goes on past them: an origin slightly outside
// the body (a subdivision control-cage vertex lies outside the limit surface
// in convex regions) then still measures the body behind it, plus its gap.
// A ray that exits nowhere within max_distance (an open mesh, or a body
// longer than max_distance) is ignored. The thickness is the mean length of
// the rays that exit; if none does, it is max_distance. So 0 < t <= max_distance.
//
// Directions: a spherical Fibonacci lattice (Swinbank & Purser 2006, "Fibonacci
// grids: A novel approach to global modelling", Q. J. R. Meteorol. Soc. 132;
// Keinert et al. 2015, "Spherical Fibonacci Mapping", ACM TOG 34(6))
// restricted to the cone: ray i of N has cos(theta_i) = 1 - u_i (1 - cos a),
// u_i = (i + s1) / N, phi_i = 2 pi frac(i / golden + s2), which is uniform in
// solid angle over the cone (Pharr, Jakob, Humphreys, "Physically Based
// Rendering", 3rd ed., sec. 13.6.4, "Sampling a Cone"). The lattice is
// randomly shifted per origin (Cranley & Patterson 1976, "Randomization of
// number theoretic methods for multiple integration", SIAM J. Numer. Anal.
// 13(6)) by (s1, s2) drawn from SplitMix64 (Steele, Lea & Flood 2014, "Fast
// splittable pseudorandom number generators", OOPSLA) of (seed, origin index):
// neighbouring origins do not share one pattern (no banding), and the result
// depends only on the inputs and the seed, never on the thread count.
//
// The cone's bias: through a slab of thickness h a ray at angle theta travels
// h / cos(theta), so the mean over a cone of half angle a is h * E[1/cos] =
// h * (-ln cos a) / (1 - cos a) = 1.0173 h at a = 15 deg; through a sphere of
// radius R a ray from the surface at theta from the centre travels the chord
// 2R cos(theta): 2R * E[cos] = 2R (1 + cos a) / 2 = 0.983 * 2R at 15 deg.
//
// Rays are cast with Embree 3 (Wald et al. 2014, "Embree: A Kernel Framework
// for Efficient CPU Ray Tracing", ACM TOG 33(4)) in single precision; the API
// is double. Origins are split over std::threads; each origin is computed
// alone, so results are bit-identical for any thread count.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

namespace oss {

struct ThicknessOptions {
  double cone_angle = 15.0;   // degrees, [0, 89]: half angle of the cone of rays around -n
  int rays = 32;              // [1, 4096]: rays per origin
  double max_distance = 0.0;  // scene units, >= 0: the longest ray; 0: the mesh's bounding-box diagonal
  std::uint64_t seed = 1;     // the lattice shifts; the same seed gives the same result
  int threads = 0;            // >= 0: worker threads; 0: std::thread::hardware_concurrency()
};

inline constexpr double kThicknessMaxConeAngle = 89.0;  // degrees; at 90 the cone is a hemisphere of grazing rays
inline constexpr int kThicknessMaxRays = 4096;          // more only costs time: the mean converges long before

// Throws std::invalid_argument naming the option and its range.
void validate(const ThicknessOptions& options);

// One thickness per origin (scene units), as defined above. `triangles` index
// `vertices`, counter-clockwise seen from outside. Throws std::invalid_argument
// (naming the argument and what is expected) for: no triangles, an index out
// of range, a non-finite vertex or origin, origins/normals of different sizes,
// a zero or non-finite normal, an option out of range; std::runtime_error when
// Embree fails.
std::vector<double> bake_thickness(const std::vector<glm::dvec3>& vertices,
                                   const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                   const std::vector<glm::dvec3>& origins, const std::vector<glm::dvec3>& normals,
                                   const ThicknessOptions& options = {});

}  // namespace oss
