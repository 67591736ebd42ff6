// The range property test of the core: every parameter-table row at the
// boundaries of its range (oss/params.h; range_walk.h), alone and paired with
// every other row, gives every model a finite, non-negative radiance in both
// modes, for shading geometry from head-on to grazing and behind, lights from
// the shaded point itself to the largest doubles, and thickness from 0 to
// infinity. A combination of rows the models reject must be rejected with
// std::invalid_argument (only sigma_a + sigma_s < kMinExtinction in a channel
// is, oss/dipole.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <functional>
#include <limits>

#include "oss/models.h"
#include "range_walk.h"
#include "sampling.h"

namespace oss {
namespace {

struct Geometry {
  std::vector<ShadingPoint> points;
  std::vector<PointLight> lights;          // the exact mode's key lights
  std::vector<std::vector<Light>> scenes;  // the scene-lit mode's light sets
};

// full: the single-row walk; otherwise the smaller set of the pair walk.
Geometry geometry(bool full) {
  const double grazing = kPi / 2 - 1e-8;
  const std::vector<double> view_angles =
      full ? std::vector<double>{0.0, 0.8, 1.5, grazing, kPi / 2, 2.0} : std::vector<double>{0.4, grazing};
  const std::vector<double> light_angles =
      full ? std::vector<double>{0.0, 0.5, 1.0, grazing, kPi / 2, 2.0, kPi} : std::vector<double>{0.0, grazing, kPi};
  const std::vector<double> distances = full ? std::vector<double>{0.0, 1e-9, 1e-3, 1.0, 1e3, 1e30, 1e200, DBL_MAX / 4}
                                             : std::vector<double>{0.0, 1.0, 1e200};
  const std::vector<double> thickness =
      full ? std::vector<double>{0.0, 1e-3, 1.0, 1e30, std::numeric_limits<double>::infinity()}
           : std::vector<double>{0.0, 1.0};
  const std::vector<Vec3> positions =
      full ? std::vector<Vec3>{Vec3(0.0), Vec3(FLT_MAX, 0.0, 0.0)} : std::vector<Vec3>{Vec3(0.0)};
  Geometry g;
  for (const Vec3& P : positions)
    for (double tv : view_angles)
      for (double t : thickness)
        for (const Vec3& T : {Vec3(1.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.0)})  // the second is parallel to N
          g.points.push_back({P, Vec3(0.0, 0.0, 1.0), T, test::spherical(tv, 0.3), t});
  for (double tl : light_angles)
    for (double d : distances)
      for (double L : {1.0, 1e30}) g.lights.push_back({d * test::spherical(tl, 2.0), Vec3(1.0, 0.9, 0.8), L});
  for (double d : distances) {
    const Vec3 above = d * test::spherical(0.3, 1.0), below = d * test::spherical(2.5, 1.0);
    Light point, spot, sun;
    point.position = above;
    spot.type = LightType::spot;
    spot.position = below;
    spot.direction = -below;
    sun.type = LightType::sun;
    sun.direction = Vec3(0.2, 0.1, -1.0);
    for (double power : {1000.0, static_cast<double>(FLT_MAX), DBL_MAX}) {
      point.power = spot.power = sun.power = power;
      g.scenes.push_back({point, spot, sun});
    }
  }
  return g;
}

struct Tally {
  long evaluated = 0, rejected = 0, bad = 0;
  std::string first_bad;
  std::vector<std::string> bad_materials;  // the first few, for the failure message
};

bool good(const Vec3& v) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(v[c]) || v[c] < 0.0) return false;
  return true;
}

template <class ModelT>
void check_model(const char* model, const Material& m, const test::WalkedMaterial& w, const Geometry& g, Tally& tally) {
  const ModelT model_object(m);
  auto report = [&](const Vec3& v, std::size_t point, const char* where, std::size_t light) {
    ++tally.evaluated;
    if (good(v)) return;
    const std::string which = std::string(model) + ", " + w.what;
    if (tally.bad_materials.size() < 12 && (tally.bad_materials.empty() || tally.bad_materials.back() != which))
      tally.bad_materials.push_back(which);
    if (++tally.bad == 1) {
      char buf[400];
      std::snprintf(buf, sizeof buf, "%s, %s: %s point %zu light %zu gave (%g, %g, %g)", model, w.what.c_str(), where,
                    point, light, v.x, v.y, v.z);
      tally.first_bad = buf;
    }
  };
  for (std::size_t i = 0; i < g.points.size(); ++i) {
    for (std::size_t j = 0; j < g.lights.size(); ++j)
      report(model_object.radiance(g.points[i], g.lights[j]), i, "exact", j);
    for (std::size_t j = 0; j < g.scenes.size(); ++j)
      report(model_object.radiance_lit(g.points[i], SceneLights{g.scenes[j].data(), g.scenes[j].size(), nullptr}), i,
             "scene-lit", j);
  }
}

// Walks the materials; `pairs`: a rejection by the models is allowed (and
// must be the extinction check), otherwise every material must build.
Tally walk(const std::vector<test::WalkedMaterial>& materials, const Geometry& g, bool pairs) {
  Tally tally;
  for (const auto& w : materials) {
    Material m;
    try {
      m = make_material({}, w.overrides);
    } catch (const std::invalid_argument& e) {
      ADD_FAILURE() << w.what << ": a value inside the range was rejected: " << e.what();
      continue;
    }
    try {
      check_model<BrdfModel>("brdf", m, w, g, tally);
      check_model<BssrdfModel>("bssrdf", m, w, g, tally);
      check_model<OssModel>("oss", m, w, g, tally);
    } catch (const std::invalid_argument& e) {
      ++tally.rejected;
      const std::string msg = e.what();
      EXPECT_TRUE(pairs) << w.what << ": rejected by a model: " << msg;
      EXPECT_NE(msg.find("'sigma_a' + 'sigma_s'"), std::string::npos) << w.what << ": " << msg;
      const Vec3 sigma_t = m.sigma_a + m.sigma_s;
      EXPECT_LT(std::min({sigma_t.x, sigma_t.y, sigma_t.z}), kMinExtinction) << w.what << ": " << msg;
    }
  }
  return tally;
}

std::string listed(const Tally& t) {
  std::string s = t.first_bad + "\nmaterials with bad values (the first few):";
  for (const auto& m : t.bad_materials) s += "\n  " + m;
  return s;
}

TEST(Ranges, EveryRowAtItsBoundariesGivesFiniteNonNegativeRadiance) {
  const auto materials = test::single_walk();
  const Tally t = walk(materials, geometry(true), false);
  std::printf("single-row walk: %zu materials, %ld radiance values, %ld non-finite or negative\n", materials.size(),
              t.evaluated, t.bad);
  EXPECT_EQ(t.bad, 0) << listed(t);
  EXPECT_GT(t.evaluated, 1000000);
}

TEST(Ranges, EveryPairOfRowsAtTheirBoundariesGivesFiniteNonNegativeRadiance) {
  const auto materials = test::pair_walk();
  const Tally t = walk(materials, geometry(false), true);
  std::printf(
      "pair walk: %zu materials (%ld rejected: sigma_a + sigma_s below kMinExtinction), %ld radiance values, %ld "
      "non-finite or "
      "negative\n",
      materials.size(), t.rejected, t.evaluated, t.bad);
  EXPECT_EQ(t.bad, 0) << listed(t);
  EXPECT_GT(t.evaluated, 1000000);
}

TEST(Ranges, TheWalkReachesEveryRowsEnds) {
  // The walk itself: each Float or Color row contributes its min (or the
  // double above an exclusive min) and its max.
  for (const ParamInfo& p : param_table()) {
    if (p.type != ParamType::Float && p.type != ParamType::Color) continue;
    const auto v = test::boundary_values(p);
    EXPECT_EQ(v[0], p.min_exclusive ? std::nextafter(p.min, p.max) : p.min) << p.name;
    EXPECT_EQ(v[2], p.max) << p.name;
    for (double x : v) EXPECT_NO_THROW(make_material({}, {{std::string(p.name), x}})) << p.name << " = " << x;
  }
}

}  // namespace
}  // namespace oss
