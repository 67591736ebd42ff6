// Every row of the parameter table is read: perturbing a row's value changes
// the radiance of every model that reads it in each mode (oss/params.h,
// param_read), at some shading point; and a model outside the mask does not
// change. A row that the code forgot (or a mask that claims too little) fails
// here. The same walk runs on the exported GLSL (tests/glsl/test_gles_ranges.cpp).
#include <gtest/gtest.h>

#include <functional>

#include "oss/models.h"
#include "range_walk.h"
#include "sampling.h"

namespace oss {
namespace {

// Shading points that exercise every term: lit and far side, near (dL below
// dL_min) and far lights, no thickness and a thin part, grazing to head-on
// views.
struct Shading {
  std::vector<ShadingPoint> points;
  std::vector<PointLight> key_lights;
  std::vector<Light> scene_lights;
};

Shading shading_setup() {
  Shading s;
  for (double view : {0.0, 0.7, 1.3})
    for (double thickness : {0.0, 0.004})
      s.points.push_back({Vec3(0.0), Vec3(0.0, 0.0, 1.0), Vec3(1.0, 0.3, 0.0), test::spherical(view, 0.4), thickness});
  for (double angle : {0.2, 0.9, 2.4})
    for (double dist : {0.3, 2.0})
      s.key_lights.push_back({dist * test::spherical(angle, 1.1), Vec3(1.0, 0.9, 0.8), 2.0});
  Light front, back;
  front.position = 2.0 * test::spherical(0.5, 2.0);
  back.position = 2.0 * test::spherical(2.6, 0.3);
  s.scene_lights = {front, back};
  return s;
}

// Every radiance value of a model over the setup, in a mode.
std::vector<double> radiances(Model model, const Material& m, unsigned mode, const Shading& s) {
  std::function<Vec3(const ShadingPoint&, const PointLight&)> exact;
  std::function<Vec3(const ShadingPoint&, const SceneLights&)> lit;
  switch (model) {
    case Model::brdf:
      exact = [b = BrdfModel(m)](auto& p, auto& l) { return b.radiance(p, l); };
      lit = [b = BrdfModel(m)](auto& p, auto& l) { return b.radiance_lit(p, l); };
      break;
    case Model::bssrdf:
      exact = [b = BssrdfModel(m)](auto& p, auto& l) { return b.radiance(p, l); };
      lit = [b = BssrdfModel(m)](auto& p, auto& l) { return b.radiance_lit(p, l); };
      break;
    case Model::oss:
      exact = [b = OssModel(m)](auto& p, auto& l) { return b.radiance(p, l); };
      lit = [b = OssModel(m)](auto& p, auto& l) { return b.radiance_lit(p, l); };
      break;
  }
  std::vector<double> out;
  for (const ShadingPoint& p : s.points) {
    if (mode == kModeExact) {
      for (const PointLight& l : s.key_lights)
        for (int c = 0; c < 3; ++c) out.push_back(exact(p, l)[c]);
    } else {
      const Vec3 v = lit(p, SceneLights{s.scene_lights.data(), s.scene_lights.size(), nullptr});
      for (int c = 0; c < 3; ++c) out.push_back(v[c]);
    }
  }
  return out;
}

TEST(TableRows, EveryRowChangesEveryModelOfItsMaskInEveryModeItLists) {
  const Shading s = shading_setup();
  const Material base = make_material();
  int checked = 0;
  for (const ParamInfo& p : param_table()) {
    const Material changed = make_material({}, {{std::string(p.name), test::perturbed(p)}});
    for (Model model : {Model::brdf, Model::bssrdf, Model::oss})
      for (unsigned mode : {kModeExact, kModeScene}) {
        // A row others follow (eta_t and eta_b follow eta) reaches their models.
        bool reads = param_read(p, model, mode);
        for (const ParamInfo& q : param_table())
          if (q.follows == p.name) reads |= param_read(q, model, mode);
        const bool differs = radiances(model, base, mode, s) != radiances(model, changed, mode, s);
        EXPECT_EQ(differs, reads) << p.name << " in " << model_name(model)
                                  << (mode == kModeExact ? " exact" : " scene-lit") << ": the table says it is "
                                  << (reads ? "read" : "not read") << ", the radiance "
                                  << (differs ? "changes" : "does not change");
        ++checked;
      }
  }
  EXPECT_EQ(checked, static_cast<int>(param_table().size()) * 6);
}

}  // namespace
}  // namespace oss
