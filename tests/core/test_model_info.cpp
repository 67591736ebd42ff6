// The model registry (oss/model_info.h): one row per Model, in enum order,
// and the lists that derive from it agree with the models themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>

#include "oss/fit.h"
#include "oss/model_info.h"
#include "oss/models.h"
#include "oss/presets.h"

using namespace oss;

namespace {

// The message of the std::invalid_argument that f throws ("no error": none).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(ModelInfo, OneRowPerModelInEnumOrderWithDistinctNamesAndMenuPlaces) {
  const auto& table = model_table();
  ASSERT_EQ(table.size(), std::size(kModels));
  std::set<std::string_view> names;
  std::set<int> places;
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(table[i].model, kModels[i]);
    EXPECT_EQ(&model_info(kModels[i]), &table[i]);
    EXPECT_EQ(model_name(kModels[i]), table[i].name);
    EXPECT_EQ(model_from_name(table[i].name), kModels[i]);
    EXPECT_FALSE(table[i].title.empty());
    EXPECT_FALSE(table[i].description.empty());
    names.insert(table[i].name);
    places.insert(table[i].menu_position);
  }
  EXPECT_EQ(names.size(), table.size());
  EXPECT_EQ(places, (std::set<int>{0, 1, 2}));
  EXPECT_EQ(model_info(Model::oss).menu_position, 0);  // the add-on's default comes first
  EXPECT_EQ(model_names_text(), "brdf, bssrdf, oss");
}

TEST(ModelInfo, UnknownNameListsTheRegistrysNames) {
  EXPECT_EQ(error_of([] { (void)model_from_name("lambert"); }),
            "unknown model 'lambert': expected one of: brdf, bssrdf, oss");
}

TEST(ModelInfo, ReadsThicknessMeansTheThicknessChangesTheRadianceInThatMode) {
  // A back light behind a 1 mm and a 10 mm body: where a model reads the
  // thickness, the second is dimmer; where it does not, the two are equal.
  const Material m = make_material("skin1", {});
  Light back;
  back.type = LightType::point;
  back.position = Vec3(0.0, 0.0, -1.0);
  const SceneLights lights{&back, 1, nullptr};
  PointLight key;
  key.position = back.position;
  ShadingPoint thin, thick;
  thin.thickness = 0.001;  // scene units (mm_per_unit 1000 in the preset): 1 mm
  thick.thickness = 0.01;
  for (const ModelInfo& row : model_table()) {
    for (Mode mode : {Mode::exact, Mode::scene}) {
      const auto at = [&](const ShadingPoint& s) {
        return visit_model(row.model, m, [&](const auto& model) {
          return mode == Mode::exact ? model.radiance(s, key) : model.radiance_lit(s, lights);
        });
      };
      const Vec3 a = at(thin), b = at(thick);
      if (row.reads_thickness(mode)) {
        EXPECT_GT(a.x, b.x) << row.name << " " << mode_name(mode);
      } else {
        EXPECT_EQ(a.x, b.x) << row.name << " " << mode_name(mode);
      }
    }
  }
}

TEST(ModelInfo, ModeNamesParseBackAndAnUnknownOneIsNamed) {
  for (Mode mode : {Mode::exact, Mode::scene}) EXPECT_EQ(mode_from_name(mode_name(mode)), mode);
  EXPECT_EQ(error_of([] { (void)mode_from_name("lit"); }), "mode = 'lit': expected 'scene' or 'exact'");
}

TEST(ModelInfo, TextureInputMeansTheModelReadsTheTextureColour) {
  for (const ModelInfo& row : model_table())
    EXPECT_EQ(row.texture_input, param_read(param_info("texture_color"), row.model, kModeAll)) << row.name;
}

TEST(ModelInfo, DefaultFreeParametersAreOnesTheFitCanFree) {
  for (const ModelInfo& row : model_table()) {
    for (FitMode mode : {FitMode::scene, FitMode::exact}) {
      const auto names = default_free(row.model, mode);
      EXPECT_FALSE(names.empty()) << row.name;
      const auto allowed = fittable(row.model, mode);
      for (const std::string& name : names)
        EXPECT_NE(std::find(allowed.begin(), allowed.end(), name), allowed.end()) << row.name << " " << name;
    }
  }
}

TEST(ModelInfo, VisitModelBuildsTheModelAndValidates) {
  const Material m = make_material("marble", {});
  ShadingPoint s;
  s.V = Vec3(0.0, 0.6, 0.8);
  Light key;
  const SceneLights lights{&key, 1, nullptr};
  const Vec3 visited = visit_model(Model::oss, m, [&](const auto& model) { return model.radiance_lit(s, lights); });
  const Vec3 direct = OssModel(m).radiance_lit(s, lights);
  EXPECT_EQ(visited.x, direct.x);
  EXPECT_GT(direct.x, 0.0);
  Material bad = m;
  bad.sigma_a = Vec3(0.0);
  bad.sigma_s = Vec3(0.0);  // below the dipole's extinction floor
  EXPECT_THROW(visit_model(Model::bssrdf, bad, [](const auto&) { return 0; }), std::invalid_argument);
}
