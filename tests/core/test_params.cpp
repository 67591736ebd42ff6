// The parameter table, presets and validation: every invalid value is
// rejected with a message naming the parameter, the value and the range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "oss/models.h"
#include "oss/presets.h"

namespace oss {
namespace {

// Expects make_material to throw std::invalid_argument whose message holds
// every fragment.
void expect_rejected(const ParamList& overrides, std::initializer_list<const char*> fragments,
                     std::string_view preset = {}) {
  try {
    make_material(preset, overrides);
    ADD_FAILURE() << "accepted: " << (overrides.empty() ? std::string(preset) : overrides[0].first);
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

TEST(Params, TableIsConsistent) {
  std::set<std::string_view> names;
  for (const ParamInfo& p : param_table()) {
    EXPECT_TRUE(names.insert(p.name).second) << "duplicate " << p.name;
    EXPECT_FALSE(p.doc.empty()) << p.name;
    EXPECT_NE(p.models, 0u) << p.name;
    EXPECT_LT(p.min, p.max) << p.name;
    if (!p.follows.empty()) {
      EXPECT_NO_THROW(param_info(p.follows));
    }
  }
  // The defaults validate, and are the paper's skin (Skin1 optics, eq. 6 skin
  // coefficients).
  const Material m = make_material();
  EXPECT_NO_THROW(validate(m));
  EXPECT_EQ(m.sigma_a, Vec3(0.032, 0.17, 0.48));
  EXPECT_EQ(m.rho_d, 1.0);
  EXPECT_EQ(m.rho_s, 0.2);
  EXPECT_EQ(m.rho_ts, 0.01);
}

TEST(Params, EveryPresetIsValid) {
  EXPECT_EQ(presets().size(), 28u);  // 14 media, each calibrated and with the paper's values
  for (const Preset& p : presets()) {
    const Material m = make_material(p.name);
    EXPECT_NO_THROW(BrdfModel{m}) << p.name;
    EXPECT_NO_THROW(BssrdfModel{m}) << p.name;
    EXPECT_NO_THROW(OssModel{m}) << p.name;
  }
  const Material marble = make_material("marble");
  EXPECT_EQ(marble.sigma_s, Vec3(2.19, 2.62, 3.00));
  const Material white = make_material("white_coated");
  EXPECT_EQ(white.eta, 1.0936);
}

// A calibrated preset ("skin1") is its paper twin ("skin1-paper") with OSS's
// d and rho_d from presets/calibrated/ (oss_compare.calibrate): the medium,
// and every parameter the BRDF and the BSSRDF read, are the twin's.
TEST(Params, EachCalibratedPresetIsItsPaperTwinWithOssDAndRhoD) {
  int calibrated = 0;
  for (const Preset& p : presets()) {
    if (p.paper.empty()) {
      EXPECT_TRUE(p.calibration.empty()) << p.name;
      EXPECT_EQ(p.name.substr(p.name.size() - 6), "-paper") << p.name;
      continue;
    }
    ++calibrated;
    EXPECT_EQ(p.paper, std::string(p.name) + "-paper");
    EXPECT_EQ(p.calibration, "presets/calibrated/" + std::string(p.name) + "_oss.json");
    const Material m = make_material(p.name), twin = make_material(p.paper);
    EXPECT_EQ(twin.d, 0.5) << p.paper;  // the paper's eq. 6 values (the table's defaults)
    EXPECT_EQ(twin.rho_d, 1.0) << p.paper;
    EXPECT_NE(m.d, twin.d) << p.name;
    EXPECT_NE(m.rho_d, twin.rho_d) << p.name;
    for (const ParamInfo& info : param_table()) {
      if (info.name == "d" || info.name == "rho_d") continue;
      EXPECT_TRUE(get_param(m, info.name) == get_param(twin, info.name)) << p.name << " " << info.name;
    }
  }
  EXPECT_EQ(calibrated, 14);
  // Skin1's values, as presets/calibrated/skin1_oss.json records them.
  const Material skin1 = make_material("skin1");
  EXPECT_NEAR(skin1.d, 4.7248, 1e-4);
  EXPECT_NEAR(skin1.rho_d, 0.51118, 1e-5);
}

TEST(Params, BoundaryIndicesFollowEtaUnlessGiven) {
  const Material a = make_material("white_coated");
  EXPECT_EQ(a.eta_t, 1.0936);
  EXPECT_EQ(a.eta_b, 1.0936);
  const Material b = make_material("white_coated", {{"eta_b", 1.5}});
  EXPECT_EQ(b.eta_t, 1.0936);
  EXPECT_EQ(b.eta_b, 1.5);
  const Material c = make_material({}, {{"eta", 1.4}});
  EXPECT_EQ(c.eta_t, 1.4);
}

TEST(Params, RejectsNegativeCoefficient) {
  expect_rejected({{"sigma_a", Vec3(0.1, -0.5, 0.2)}},
                  {"'sigma_a'", "channel G", "-0.5", "0 <= sigma_a <= 10000", "mm^-1"});
  expect_rejected({{"sigma_s", -1.0}}, {"'sigma_s'", "-1", "0 <= sigma_s"});
}

TEST(Params, RejectsNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_rejected({{"sigma_s", Vec3(nan, 1.0, 1.0)}}, {"'sigma_s'", "nan", "channel R"});
  expect_rejected({{"rho_d", nan}}, {"'rho_d'", "nan", "0 <= rho_d <= 10"});
  expect_rejected({{"d", std::numeric_limits<double>::infinity()}}, {"'d'", "inf"});
}

TEST(Params, RejectsEtaNotPositive) {
  expect_rejected({{"eta", 0.0}}, {"'eta'", "= 0 ", "0.4 <= eta <= 3.5"});
  expect_rejected({{"eta", -1.3}}, {"'eta'", "-1.3"});
  expect_rejected({{"eta_t", 0.0}}, {"'eta_t'", "0.4 <= eta_t <= 3.5"});
}

TEST(Params, RejectsAlphaBelowTheMinimum) {
  expect_rejected({{"alpha_x", 0.0}}, {"'alpha_x'", "0.001 <= alpha_x <= 1"});
  expect_rejected({{"alpha_x", 1e-160}}, {"'alpha_x'", "0.001 <= alpha_x <= 1"});
  expect_rejected({{"alpha_y", -0.1}}, {"'alpha_y'", "-0.1", "0.001 <= alpha_y <= 1"});
  EXPECT_NO_THROW(make_material({}, {{"alpha_x", kWardMinAlpha}, {"alpha_y", kWardMinAlpha}}));
}

TEST(Params, RejectsNegativeDepth) { expect_rejected({{"d", -0.5}}, {"'d'", "-0.5", "0 <= d <= 100", "mm"}); }

TEST(Params, RejectsUnknownNamesAndChoices) {
  expect_rejected({{"sigma_x", 1.0}}, {"unknown parameter 'sigma_x'", "sigma_a"});
  expect_rejected({}, {"unknown preset 'skin9'", "skin1", "marble"}, "skin9");
  expect_rejected({{"ward_variant", std::string("bogus")}}, {"'ward_variant'", "bogus", "original, duer, balanced"});
  expect_rejected({{"fresnel", 3.0}}, {"'fresnel'", "choice index"});
  expect_rejected({{"L_all", 0.5}}, {"'L_all'", "0 or 1"});
  expect_rejected({{"eta", Vec3(1.3)}}, {"'eta'", "a number, not a colour"});
  expect_rejected({{"sigma_a", std::string("red")}}, {"'sigma_a'", "not a string"});
}

TEST(Params, DipoleNeedsExtinctionInEveryChannel) {
  const Material m = make_material({}, {{"sigma_a", Vec3(0.1, 0.0, 0.1)}, {"sigma_s", Vec3(1.0, 0.0, 1.0)}});
  try {
    BssrdfModel model(m);
    ADD_FAILURE() << "accepted sigma_a + sigma_s = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channel G"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BrdfModel{m}, std::invalid_argument);
  EXPECT_NO_THROW(OssModel{m});  // eq. (5) has no 1/sigma_t
}

TEST(Params, ModelsValidateHandBuiltMaterials) {
  Material m = make_material();
  m.alpha_x = 0.0;  // bypassing set_param
  EXPECT_THROW(OssModel{m}, std::invalid_argument);
  EXPECT_THROW(BrdfModel{m}, std::invalid_argument);
}

TEST(Params, GetAndSetRoundTrip) {
  Material m = make_material("skin2");
  for (const ParamInfo& p : param_table()) {
    Material copy = make_material();
    set_param(copy, p.name, get_param(m, p.name));
    EXPECT_EQ(get_param(copy, p.name), get_param(m, p.name)) << p.name;
  }
  set_param(m, "ward_variant", std::string("balanced"));
  EXPECT_EQ(m.ward_variant, WardVariant::balanced);
  set_param(m, "L_all", std::string("true"));
  EXPECT_TRUE(m.L_all);
  EXPECT_EQ(model_from_name("bssrdf"), Model::bssrdf);
  EXPECT_THROW(model_from_name("phong"), std::invalid_argument);
}

}  // namespace
}  // namespace oss
