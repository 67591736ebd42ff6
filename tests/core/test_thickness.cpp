// The thickness bake against analytic thicknesses: a slab (h / cos over the
// cone), a sphere (the chord 2R cos), an open mesh (max_distance), origins
// outside the body (a control cage), determinism, and every validation error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "oss/thickness.h"

namespace oss {
namespace {

using Tri = std::array<std::uint32_t, 3>;
constexpr double kPi = 3.14159265358979323846;

struct Mesh {
  std::vector<glm::dvec3> v;
  std::vector<Tri> t;
};

// An axis-aligned box [lo, hi], 12 triangles wound counter-clockwise seen
// from outside.
Mesh box(const glm::dvec3& lo, const glm::dvec3& hi) {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.v.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Each face as a quad (a, b, c, d) counter-clockwise from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.t.push_back({std::uint32_t(q[0]), std::uint32_t(q[1]), std::uint32_t(q[2])});
    m.t.push_back({std::uint32_t(q[0]), std::uint32_t(q[2]), std::uint32_t(q[3])});
  }
  return m;
}

// An icosphere of radius r: the icosahedron subdivided `levels` times, every
// vertex pushed onto the sphere; counter-clockwise from outside.
Mesh icosphere(double r, int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  Mesh m;
  m.v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  m.t = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : m.v) p = glm::normalize(p);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.v.push_back(glm::normalize(m.v[a] + m.v[b]));
      const auto id = static_cast<std::uint32_t>(m.v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<Tri> next;
    for (const Tri& t : m.t) {
      const std::uint32_t a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({t[0], a, c});
      next.push_back({t[1], b, a});
      next.push_back({t[2], c, b});
      next.push_back({a, b, c});
    }
    m.t = std::move(next);
  }
  for (auto& p : m.v) p *= r;
  return m;
}

// The cone's means (see thickness.h): E[1/cos] and E[cos] over a cone of
// half angle a, uniform in solid angle.
double mean_inv_cos(double deg) {
  const double c = std::cos(deg * kPi / 180.0);
  return deg == 0.0 ? 1.0 : -std::log(c) / (1.0 - c);
}
double mean_cos(double deg) { return (1.0 + std::cos(deg * kPi / 180.0)) / 2.0; }

TEST(Thickness, SlabTopFaceIsH) {
  // 20 x 20 x h: from the central part of the top face every ray exits
  // through the bottom face, at h / cos(theta). The 1/cos bias of a 15 deg
  // cone is +1.7% (E[1/cos] = -ln(cos a) / (1 - cos a)): rays along the cone
  // cross the slab obliquely. Within 5% of h as the task asks, and within
  // 0.5% of the exact cone mean h * E[1/cos] (the 32-ray lattice's error).
  const double h = 0.1;
  const Mesh m = box({-10, -10, 0}, {10, 10, h});
  std::vector<glm::dvec3> origins, normals;
  for (int i = 0; i < 50; ++i) {
    origins.push_back({-5.0 + 0.2 * i, 3.0 - 0.13 * i, h});
    normals.push_back({0, 0, 1});
  }
  const ThicknessOptions opt;  // 15 deg, 32 rays
  const auto t = bake_thickness(m.v, m.t, origins, normals, opt);
  ASSERT_EQ(t.size(), origins.size());
  double worst = 0.0, worst_cone = 0.0;
  for (double x : t) {
    worst = std::max(worst, std::abs(x / h - 1.0));
    worst_cone = std::max(worst_cone, std::abs(x / (h * mean_inv_cos(15.0)) - 1.0));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(worst_cone, 0.005);
  RecordProperty("slab_max_rel_error_vs_h", std::to_string(worst));
  RecordProperty("slab_max_rel_error_vs_cone_mean", std::to_string(worst_cone));
  std::printf("slab: largest |t/h - 1| = %.4f, |t/(h E[1/cos]) - 1| = %.2e\n", worst, worst_cone);

  // With a zero cone every ray goes straight down: exactly h (to float rounding).
  ThicknessOptions straight;
  straight.cone_angle = 0.0;
  for (double x : bake_thickness(m.v, m.t, origins, normals, straight)) EXPECT_NEAR(x, h, 1e-6);
}

TEST(Thickness, OriginsOutsideTheBodyPassTheEnteringHit) {
  // A control-cage vertex lies outside the limit surface: the ray enters the
  // top face (skipped), crosses the slab and exits the bottom face, so the
  // length is the gap plus h, not 0 (the entering hit) nor max_distance.
  const double h = 0.1, gap = 0.02;
  const Mesh m = box({-10, -10, 0}, {10, 10, h});
  ThicknessOptions straight;
  straight.cone_angle = 0.0;
  const auto t = bake_thickness(m.v, m.t, {{1.0, 2.0, h + gap}}, {{0, 0, 1}}, straight);
  EXPECT_NEAR(t[0], h + gap, 1e-6);
}

TEST(Thickness, SphereVerticesAre2R) {
  // Radius R = 0.75, 20480 triangles. A ray from a surface point at angle
  // theta from the inward normal travels the chord 2R cos(theta): the cone's
  // mean is 2R (1 + cos a) / 2 = 0.983 * 2R at 15 deg (-1.7%). Within 5% of
  // 2R, and within 0.5% of the cone mean (the facets of the polyhedron lie
  // inside the sphere by at most R (1 - cos(edge angle / 2)) ~ 3e-4 R here).
  const double R = 0.75;
  const Mesh m = icosphere(R, 5);
  std::vector<glm::dvec3> normals;
  for (const auto& p : m.v) normals.push_back(p / R);
  const auto t = bake_thickness(m.v, m.t, m.v, normals, {});
  double worst = 0.0, worst_cone = 0.0, mean = 0.0;
  for (double x : t) {
    worst = std::max(worst, std::abs(x / (2 * R) - 1.0));
    worst_cone = std::max(worst_cone, std::abs(x / (2 * R * mean_cos(15.0)) - 1.0));
    mean += x / static_cast<double>(t.size());
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(worst_cone, 0.005);
  std::printf("sphere (%zu vertices): mean t/2R = %.5f, largest |t/2R - 1| = %.4f, |t/(2R E[cos]) - 1| = %.2e\n",
              m.v.size(), mean / (2 * R), worst, worst_cone);

  // The winding is the outward convention: a sphere wound inside out has
  // every hit "entering", so every ray misses and the result is max_distance.
  Mesh flipped = m;
  for (auto& tri : flipped.t) std::swap(tri[1], tri[2]);
  ThicknessOptions opt;
  opt.max_distance = 10.0;
  for (double x : bake_thickness(flipped.v, flipped.t, {m.v[0]}, {normals[0]}, opt)) EXPECT_EQ(x, 10.0);
}

TEST(Thickness, WideConeOnTheSphere) {
  // 60 deg cone, 1024 rays: E[cos] = 0.75, still a chord 2R cos(theta).
  const double R = 1.0;
  const Mesh m = icosphere(R, 4);
  ThicknessOptions opt;
  opt.cone_angle = 60.0;
  opt.rays = 1024;
  const auto t = bake_thickness(m.v, m.t, {m.v[3], m.v[100]}, {m.v[3], m.v[100]}, opt);
  for (double x : t) EXPECT_NEAR(x / (2 * R * mean_cos(60.0)), 1.0, 0.005);
}

TEST(Thickness, OpenMeshGivesMaxDistance) {
  // One quad facing +z: the rays from its face go down and exit nowhere.
  const std::vector<glm::dvec3> v = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<Tri> t = {{0, 1, 2}, {0, 2, 3}};
  ThicknessOptions opt;
  opt.max_distance = 2.5;
  EXPECT_EQ(bake_thickness(v, t, {{0.5, 0.5, 0}}, {{0, 0, 1}}, opt), std::vector<double>{2.5});
  // max_distance = 0: the bounding-box diagonal, sqrt(2).
  EXPECT_DOUBLE_EQ(bake_thickness(v, t, {{0.3, 0.6, 0}}, {{0, 0, 1}}, {})[0], std::sqrt(2.0));
  // A ray from below through the back of the quad exits it: distance 0.2.
  ThicknessOptions straight;
  straight.cone_angle = 0.0;
  EXPECT_NEAR(bake_thickness(v, t, {{0.5, 0.5, -0.2}}, {{0, 0, -1}}, straight)[0], 0.2, 1e-6);
  // Nothing is empty: no origins, no results.
  EXPECT_TRUE(bake_thickness(v, t, {}, {}, {}).empty());
}

TEST(Thickness, DeterministicForASeedAndAnyThreadCount) {
  const Mesh m = icosphere(1.0, 3);
  std::vector<glm::dvec3> normals(m.v);
  ThicknessOptions opt;
  opt.rays = 8;  // few rays: the seed's shift matters
  opt.threads = 1;
  const auto one = bake_thickness(m.v, m.t, m.v, normals, opt);
  EXPECT_EQ(bake_thickness(m.v, m.t, m.v, normals, opt), one);
  for (int threads : {2, 3, 7, 0}) {
    opt.threads = threads;
    EXPECT_EQ(bake_thickness(m.v, m.t, m.v, normals, opt), one) << threads << " threads";
  }
  opt.seed = 2;
  const auto other = bake_thickness(m.v, m.t, m.v, normals, opt);
  EXPECT_NE(other, one);
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_NEAR(other[i], one[i], 0.02);
}

// Expects bake_thickness to throw std::invalid_argument whose message holds
// every fragment.
template <class F>
void expect_rejected(F&& call, std::initializer_list<const char*> fragments) {
  try {
    call();
    ADD_FAILURE() << "accepted; expected: " << *fragments.begin();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

TEST(Thickness, ValidationNamesTheParameter) {
  const Mesh m = box({0, 0, 0}, {1, 1, 1});
  const std::vector<glm::dvec3> p = {{0.5, 0.5, 1}}, n = {{0, 0, 1}};
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto with = [&](auto edit) {
    return [&, edit] {
      ThicknessOptions o;
      edit(o);
      bake_thickness(m.v, m.t, p, n, o);
    };
  };
  expect_rejected([&] { bake_thickness(m.v, {}, p, n, {}); }, {"mesh has no triangles: ", "triangles"});
  expect_rejected([&] { bake_thickness(m.v, {{0, 1, 8}}, p, n, {}); }, {"triangles[0][2] = 8", "< 8"});
  auto bad_v = m.v;
  bad_v[3].y = nan;
  expect_rejected([&] { bake_thickness(bad_v, m.t, p, n, {}); }, {"vertices[3]", "not finite"});
  bad_v[3].y = inf;
  expect_rejected([&] { bake_thickness(bad_v, m.t, p, n, {}); }, {"vertices[3]", "not finite"});
  expect_rejected([&] { bake_thickness(m.v, m.t, p, {}, {}); }, {"origins and normals", "1 origins, 0 normals"});
  expect_rejected([&] { bake_thickness(m.v, m.t, {{nan, 0, 0}}, n, {}); }, {"origins[0]", "not finite"});
  expect_rejected([&] { bake_thickness(m.v, m.t, p, {{0, 0, 0}}, {}); }, {"normals[0]", "zero"});
  expect_rejected([&] { bake_thickness(m.v, m.t, p, {{0, nan, 1}}, {}); }, {"normals[0]", "not finite"});
  expect_rejected(with([](ThicknessOptions& o) { o.cone_angle = 90; }), {"cone_angle = 90", "0 <= cone_angle <= 89"});
  expect_rejected(with([](ThicknessOptions& o) { o.cone_angle = -1; }), {"cone_angle = -1", "0 <= cone_angle <= 89"});
  expect_rejected(with([&](ThicknessOptions& o) { o.cone_angle = nan; }), {"cone_angle = nan"});
  expect_rejected(with([](ThicknessOptions& o) { o.rays = 0; }), {"rays = 0", "1 <= rays <= 4096"});
  expect_rejected(with([](ThicknessOptions& o) { o.rays = 4097; }), {"rays = 4097", "1 <= rays <= 4096"});
  expect_rejected(with([](ThicknessOptions& o) { o.max_distance = -1; }), {"max_distance = -1", ">= 0"});
  expect_rejected(with([&](ThicknessOptions& o) { o.max_distance = nan; }), {"max_distance = nan"});
  expect_rejected(with([&](ThicknessOptions& o) { o.max_distance = inf; }), {"max_distance = inf"});
  expect_rejected(with([](ThicknessOptions& o) { o.threads = -1; }), {"threads = -1"});
  expect_rejected([&] { bake_thickness({{1, 1, 1}}, {{0, 0, 0}}, p, n, {}); }, {"vertices span 0", "non-zero extent"});
  expect_rejected(
      [&] {
        bake_thickness({{0, 0, 0}, {1e35, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, p, n, {});
      },
      {"vertices span 1e+35", "below 1e30"});
  // The limits themselves are accepted.
  ThicknessOptions edge;
  edge.cone_angle = 89;
  edge.rays = 4096;
  EXPECT_NO_THROW(bake_thickness(m.v, m.t, p, n, edge));
  edge.rays = 1;
  edge.cone_angle = 0;
  EXPECT_NO_THROW(bake_thickness(m.v, m.t, p, n, edge));
}

}  // namespace
}  // namespace oss
