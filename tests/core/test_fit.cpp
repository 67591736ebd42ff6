// The fitting engine (oss/fit.h). Recovery: known coefficients -> the core's
// own radiance on a few thousand varied shading points (three spheres seen
// by three cameras, three lights with shadows and thickness in the scene-lit
// mode, one point light in the exact mode) -> a fit from a start 20-30% off
// -> every free coefficient back within 1% (relative, per channel). Then the
// bounds, the errors, the robust loss and the held-out errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "fit_scene.h"
#include "oss/fit.h"

namespace {

using oss::FitMode;
using oss::Vec3;

// The recovery tolerance of every free coefficient (relative; per channel
// for colours). The data of fit_scene.h make every one of them identifiable; none is
// weakly identified, so none gets a wider tolerance.
constexpr double kRecoveryTolerance = 0.01;

using Scene = oss_test::Scene;

double relative_error(const oss::ParamValue& got, const oss::ParamValue& want, int channel = -1) {
  if (auto* g = std::get_if<double>(&got)) {
    const double w = std::get<double>(want);
    return std::abs(*g - w) / std::abs(w);
  }
  const Vec3 g = std::get<Vec3>(got), w = std::get<Vec3>(want);
  double worst = 0.0;
  for (int c = 0; c < 3; ++c)
    if (channel < 0 || c == channel) worst = std::max(worst, std::abs(g[c] - w[c]) / std::abs(w[c]));
  return worst;
}

// The value of a free name in the true material (gain beside it).
oss::ParamValue truth(const std::string& name, const oss::Material& m, double gain, double texture_scale = 1.0) {
  if (name == "gain") return gain;
  if (name == "alpha") return m.alpha_x;
  if (name == "texture_scale") return texture_scale;
  return oss::get_param(m, name);
}

// Fits and checks every free value against the truth; prints the errors.
oss::FitResult expect_recovery(oss::Model model, const oss::Material& start, const Scene& scene,
                               const oss::Material& truth_material, double true_gain, const oss::FitOptions& options,
                               double true_texture_scale = 1.0) {
  const oss::FitResult r = oss::fit(model, start, scene.data(), options);
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_LT(r.final_cost, 1e-12 * r.initial_cost + 1e-20) << r.termination;
  std::printf("  %s, %s mode, %zu points: %d iterations, %.3f s, train RMSE %.2e linear, %.2e display\n",
              std::string(oss::model_name(model)).c_str(), std::string(oss::mode_name(scene.mode)).c_str(), scene.n,
              r.iterations, r.seconds, r.train.rmse_linear, r.train.rmse_display);
  for (std::size_t k = 0; k < r.values.size(); ++k) {
    const std::string& name = r.values[k].first;
    const oss::ParamValue want = truth(name, truth_material, true_gain, true_texture_scale);
    const double start_error = relative_error(r.start[k].second, want);
    const double error = relative_error(r.values[k].second, want);
    std::printf("    %-14s start off by %5.1f%%, fitted off by %.1e\n", name.c_str(), 100.0 * start_error, error);
    EXPECT_LT(error, kRecoveryTolerance) << name;
  }
  return r;
}

#define SKIP_WITHOUT_CERES() \
  if (!oss::fit_available()) GTEST_SKIP() << "this build has no Ceres Solver (core/CMakeLists.txt): no fit"

// --- recovery ---------------------------------------------------------------

oss::Material oss_truth() {
  return oss::make_material("skin1", {{"rho_d", 0.9},
                                      {"rho_ts", 0.04},
                                      {"rho_s", 0.3},
                                      {"f_s", Vec3(1.0, 0.85, 0.7)},
                                      {"d", 0.4},
                                      {"alpha_x", 0.2},
                                      {"alpha_y", 0.35}});
}

// 20-30% off in every free coefficient; f_s's largest channel (red) stays,
// the gauge of rho_s * f_s (oss/fit.h).
oss::Material oss_start() {
  return oss::make_material("skin1", {{"rho_d", 0.9 * 1.25},
                                      {"rho_ts", 0.04 * 0.75},
                                      {"rho_s", 0.3 * 1.3},
                                      {"f_s", Vec3(1.0, 0.85 * 0.8, 0.7 * 1.25)},
                                      {"d", 0.4 * 1.3},
                                      {"alpha_x", 0.2 * 1.25},
                                      {"alpha_y", 0.35 * 0.75}});
}

TEST(Fit, OssSceneLitRecovery) {
  SKIP_WITHOUT_CERES();
  Scene scene(6000, FitMode::scene);
  scene.render<oss::OssModel>(oss_truth());
  EXPECT_LT(scene.clipped_fraction(), 0.05);  // the display curve sees the data
  const oss::FitResult r = expect_recovery(oss::Model::oss, oss_start(), scene, oss_truth(), 1.0, {});
  EXPECT_EQ(r.free, oss::default_free(oss::Model::oss, FitMode::scene));
  EXPECT_EQ(r.unknowns, 8);  // f_s counts 2: its red channel is held
  EXPECT_EQ(r.material.f_s.x, 1.0);
}

TEST(Fit, OssExactRecovery) {
  SKIP_WITHOUT_CERES();
  Scene scene(6000, FitMode::exact);
  scene.render<oss::OssModel>(oss_truth());
  EXPECT_LT(scene.clipped_fraction(), 0.05);
  expect_recovery(oss::Model::oss, oss_start(), scene, oss_truth(), 1.0, {});
}

TEST(Fit, BrdfIsotropicRecovery) {
  SKIP_WITHOUT_CERES();
  const oss::Material truth_m = oss::make_material(
      "skin1", {{"rho_s", 0.25}, {"alpha_x", 0.28}, {"alpha_y", 0.28}, {"texture_color", Vec3(0.72, 0.64, 0.56)}});
  // texture_scale scales the start's colour: 0.8 of it is the truth.
  const oss::Material start = oss::make_material("skin1", {{"rho_s", 0.25 * 0.75},
                                                           {"alpha_x", 0.28 * 1.3},
                                                           {"alpha_y", 0.28 * 1.3},
                                                           {"texture_color", Vec3(0.9, 0.8, 0.7)}});
  Scene scene(5000, FitMode::scene, 2);
  scene.render<oss::BrdfModel>(truth_m);
  EXPECT_LT(scene.clipped_fraction(), 0.05);
  const oss::FitResult r = expect_recovery(oss::Model::brdf, start, scene, truth_m, 1.0, {}, 0.8);
  EXPECT_EQ(r.material.alpha_x, r.material.alpha_y);
  EXPECT_LT(relative_error(r.material.texture_color, truth_m.texture_color), kRecoveryTolerance);
}

TEST(Fit, BrdfAnisotropicExactRecovery) {
  SKIP_WITHOUT_CERES();
  const oss::Material truth_m = oss::make_material("marble", {{"rho_s", 0.3},
                                                              {"alpha_x", 0.15},
                                                              {"alpha_y", 0.4},
                                                              {"texture_color", Vec3(0.5, 0.45, 0.4)},
                                                              {"ward_variant", "balanced"}});
  const oss::Material start = oss::make_material("marble", {{"rho_s", 0.3 * 1.25},
                                                            {"alpha_x", 0.15 * 1.3},
                                                            {"alpha_y", 0.4 * 0.75},
                                                            {"texture_color", Vec3(0.5, 0.45, 0.4) * 0.8},
                                                            {"ward_variant", "balanced"}});
  Scene scene(5000, FitMode::exact, 3);
  scene.render<oss::BrdfModel>(truth_m);
  oss::FitOptions o;
  o.free = {"rho_s", "alpha_x", "alpha_y", "texture_scale"};
  expect_recovery(oss::Model::brdf, start, scene, truth_m, 1.0, o, 1.25);
}

TEST(Fit, BssrdfExactRecovery) {
  SKIP_WITHOUT_CERES();
  const oss::Material truth_m = oss::make_material("skin1", {{"k", 1.5}});
  const oss::Material start = oss::make_material("skin1", {{"k", 1.5 * 1.3}});
  Scene scene(4000, FitMode::exact, 4);
  scene.key.L = 30.0;
  scene.render<oss::BssrdfModel>(truth_m, 2.0);
  EXPECT_LT(scene.clipped_fraction(), 0.05);
  oss::FitOptions o;
  o.gain = 2.0 * 0.75;  // the gain's start
  const oss::FitResult r = expect_recovery(oss::Model::bssrdf, start, scene, truth_m, 2.0, o);
  EXPECT_EQ(r.free, (std::vector<std::string>{"k", "gain"}));
}

TEST(Fit, BssrdfSceneLitRecovery) {
  SKIP_WITHOUT_CERES();
  // The scene-lit form reads no k: its distance scale is mm_per_unit, through
  // the thickness of the back-lit points.
  const oss::Material truth_m = oss::make_material("skin1", {{"mm_per_unit", 700.0}});
  const oss::Material start = oss::make_material("skin1", {{"mm_per_unit", 700.0 * 1.3}});
  Scene scene(4000, FitMode::scene, 5);
  scene.render<oss::BssrdfModel>(truth_m, 1.5);
  EXPECT_LT(scene.clipped_fraction(), 0.05);
  oss::FitOptions o;
  o.gain = 1.5 * 1.25;
  const oss::FitResult r = expect_recovery(oss::Model::bssrdf, start, scene, truth_m, 1.5, o);
  EXPECT_EQ(r.free, (std::vector<std::string>{"mm_per_unit", "gain"}));
}

// The same fit gives the same result on one thread and on several (to the
// last bits: Ceres sums the cost and gradient per thread, in an order that
// depends on the scheduling).
TEST(Fit, ThreadCountDoesNotChangeTheResult) {
  SKIP_WITHOUT_CERES();
  Scene scene(3000, FitMode::scene, 6);
  scene.render<oss::OssModel>(oss_truth());
  oss::FitOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.block_size = two.block_size = 500;
  const oss::FitResult a = oss::fit(oss::Model::oss, oss_start(), scene.data(), one);
  const oss::FitResult b = oss::fit(oss::Model::oss, oss_start(), scene.data(), two);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t k = 0; k < a.values.size(); ++k)
    EXPECT_LT(relative_error(a.values[k].second, b.values[k].second), 1e-12) << a.values[k].first;
}

// --- bounds -----------------------------------------------------------------

// A target brighter than the table allows: texture_scale and rho_s stop at
// their upper bounds, the material stays valid.
TEST(Fit, BoundsAreRespected) {
  SKIP_WITHOUT_CERES();
  const oss::Material bright = oss::make_material("skin1", {{"rho_s", 1.0}, {"texture_color", 1.0}});
  Scene scene(3000, FitMode::scene, 7);
  scene.render<oss::BrdfModel>(bright, 1.6);
  const oss::Material start = oss::make_material("skin1", {{"rho_s", 0.5}, {"texture_color", Vec3(0.8, 0.5, 0.4)}});
  const oss::FitResult r = oss::fit(oss::Model::brdf, start, scene.data(), {});
  EXPECT_NO_THROW(oss::validate(r.material));
  EXPECT_DOUBLE_EQ(r.material.rho_s, 1.0);
  EXPECT_DOUBLE_EQ(std::get<double>(r.values[2].second), 1.0 / 0.8);  // texture_scale at 1 / max channel
  EXPECT_LE(r.material.texture_color.x, 1.0);
  EXPECT_GE(r.material.alpha_x, oss::kWardMinAlpha);
  EXPECT_LE(r.material.alpha_x, 1.0);
}

// mm_per_unit's range is (0, 1e9]: a target whose best value is 0 gives the
// smallest positive double, never 0.
TEST(Fit, ExclusiveBoundIsKept) {
  SKIP_WITHOUT_CERES();
  Scene scene(2000, FitMode::scene, 8);
  std::vector<double> thick = scene.thickness;
  std::fill(scene.thickness.begin(), scene.thickness.end(), 0.0);  // the truth: no attenuation
  scene.render<oss::BssrdfModel>(oss::make_material("skin1"));
  scene.thickness = thick;  // the data: a thickness that only mm_per_unit -> 0 removes
  oss::FitOptions o;
  o.free = {"mm_per_unit"};
  const oss::FitResult r = oss::fit(oss::Model::bssrdf, oss::make_material("skin1"), scene.data(), o);
  EXPECT_GT(r.material.mm_per_unit, 0.0);
  EXPECT_LT(r.material.mm_per_unit, 1e-3);
  EXPECT_NO_THROW(oss::validate(r.material));
}

// --- names and errors ---------------------------------------------------------

std::string fit_error(oss::Model model, const std::vector<std::string>& free, FitMode mode = FitMode::scene) {
  Scene scene(10, mode);
  scene.render<oss::OssModel>(oss::make_material());
  oss::FitOptions o;
  o.free = free;
  try {
    oss::fit(model, oss::make_material(), scene.data(), o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Fit, BadFreeNamesAreNamed) {
  SKIP_WITHOUT_CERES();
  const std::string one = fit_error(oss::Model::oss, {"rho_d", "rho_q"});
  EXPECT_NE(one.find("free parameter 'rho_q' (unknown)"), std::string::npos) << one;
  EXPECT_NE(one.find("the oss model fits in the scene-lit mode: sigma_a, sigma_s"), std::string::npos) << one;
  const std::string many = fit_error(oss::Model::oss, {"foo", "ward_variant", "L_all", "k", "gain", "d", "d"});
  for (const char* part : {"free parameters 'foo' (unknown)", "'ward_variant' (a choice, not a number)",
                           "'L_all' (a flag, not a number)", "'k' (not read by the oss model in the scene-lit mode)",
                           "'gain' (fit-only for the bssrdf model", "'d' (given twice)"})
    EXPECT_NE(many.find(part), std::string::npos) << part << " in: " << many;
  EXPECT_EQ(many.find("'d' (given twice)"), many.rfind("'d'"));  // the first 'd' is fine
  EXPECT_NE(fit_error(oss::Model::bssrdf, {"k"}).find("'k' (not read by the bssrdf model in the scene-lit mode)"),
            std::string::npos);
  EXPECT_NE(fit_error(oss::Model::oss, {"dL_min"}).find("'dL_min' (not read by the oss model in the scene-lit mode)"),
            std::string::npos);
  EXPECT_NE(fit_error(oss::Model::brdf, {"alpha", "alpha_y"}).find("'alpha' (ties alpha_x and alpha_y"),
            std::string::npos);
  EXPECT_NE(fit_error(oss::Model::brdf, {"texture_color", "texture_scale"}).find("'texture_scale' (scales"),
            std::string::npos);
  EXPECT_NE(fit_error(oss::Model::oss, {"texture_scale"}).find("'texture_scale' (not read by the oss model"),
            std::string::npos);
}

TEST(Fit, FittableNames) {
  using oss::Model;
  EXPECT_EQ(oss::fittable(Model::bssrdf, FitMode::exact),
            (std::vector<std::string>{"sigma_a", "sigma_s", "eta", "k", "gain"}));
  EXPECT_EQ(oss::fittable(Model::bssrdf, FitMode::scene),
            (std::vector<std::string>{"sigma_a", "sigma_s", "eta", "mm_per_unit", "gain"}));
  EXPECT_EQ(oss::fittable(Model::brdf, FitMode::scene),
            (std::vector<std::string>{"sigma_a", "sigma_s", "eta", "alpha_x", "alpha_y", "rho_s", "texture_color",
                                      "alpha", "texture_scale"}));
  const auto oss_exact = oss::fittable(Model::oss, FitMode::exact);
  EXPECT_NE(std::find(oss_exact.begin(), oss_exact.end(), "dL_min"), oss_exact.end());
  // Every default set is fittable in its mode.
  for (Model m : oss::kModels)
    for (FitMode mode : {FitMode::scene, FitMode::exact}) {
      const auto ok = oss::fittable(m, mode);
      for (const auto& name : oss::default_free(m, mode))
        EXPECT_NE(std::find(ok.begin(), ok.end(), name), ok.end()) << name;
    }
}

std::string data_error(const std::function<void(Scene&, oss::FitOptions&)>& spoil) {
  Scene scene(10, FitMode::scene);
  scene.render<oss::OssModel>(oss::make_material());
  oss::FitOptions o;
  spoil(scene, o);
  try {
    oss::fit(oss::Model::oss, oss::make_material(), scene.data(), o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Fit, BadDataAndOptionsAreNamed) {
  SKIP_WITHOUT_CERES();
  const std::string nan_target = data_error([](Scene& s, oss::FitOptions&) { s.target[3 * 7 + 1] = NAN; });
  EXPECT_EQ(nan_target.rfind("target[7] = (", 0), 0u) << nan_target;
  EXPECT_NE(nan_target.find(", nan, "), std::string::npos) << nan_target;
  EXPECT_NE(nan_target.find("): expected finite numbers"), std::string::npos) << nan_target;
  EXPECT_NE(data_error([](Scene& s, oss::FitOptions&) { s.lights[1].power = -1.0; }).find("lights[1]"),
            std::string::npos);
  EXPECT_NE(data_error([](Scene& s, oss::FitOptions&) { s.lights.clear(); }).find("lights: none given"),
            std::string::npos);
  EXPECT_EQ(data_error([](Scene&, oss::FitOptions& o) { o.loss_scale = 0.0; }),
            "option 'loss_scale' = 0: expected a finite loss_scale > 0");
  EXPECT_EQ(data_error([](Scene&, oss::FitOptions& o) { o.exposure = NAN; }),
            "option 'exposure' = nan: expected a finite exposure > 0");
  EXPECT_EQ(data_error([](Scene&, oss::FitOptions& o) { o.block_size = 0; }),
            "option 'block_size' = 0: expected block_size >= 1");
  EXPECT_EQ(data_error([](Scene&, oss::FitOptions& o) { o.max_iterations = -1; }),
            "option 'max_iterations' = -1: expected max_iterations >= 0");
  EXPECT_EQ(data_error([](Scene&, oss::FitOptions& o) { o.gain = 2.0; }),
            "option 'gain' = 2: only the bssrdf model has a gain (the oss model's radiance is linear in its own "
            "coefficients): expected 1");
  // The exact mode's light.
  Scene scene(10, FitMode::exact);
  scene.key.L = -1.0;
  EXPECT_THROW(oss::fit(oss::Model::oss, oss::make_material(), scene.data(), {}), std::invalid_argument);
  // A start the model rejects: the dipole's extinction.
  EXPECT_THROW(
      oss::fit(oss::Model::bssrdf, oss::make_material("skin1", {{"sigma_a", 0.0}, {"sigma_s", 0.0}}), scene.data(), {}),
      std::invalid_argument);
}

TEST(Fit, GaugeNeedsANonZeroSpecularColour) {
  SKIP_WITHOUT_CERES();
  Scene scene(10, FitMode::scene);
  scene.render<oss::OssModel>(oss::make_material());
  try {
    oss::fit(oss::Model::oss, oss::make_material("", {{"f_s", 0.0}}), scene.data(), {});
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("free parameters 'rho_s' and 'f_s'"), std::string::npos) << e.what();
  }
}

// --- the loss, the curve and the errors ------------------------------------------

TEST(Fit, DisplayCurve) {
  EXPECT_EQ(oss::display_curve(-1.0), 0.0);
  EXPECT_EQ(oss::display_curve(NAN), 0.0);
  EXPECT_EQ(oss::display_curve(0.0), 0.0);
  EXPECT_EQ(oss::display_curve(1.0), 1.0);
  EXPECT_EQ(oss::display_curve(5.0), 1.0);
  EXPECT_NEAR(oss::display_curve(0.18), 0.46135612950044164, 1e-12);  // 18% grey
  EXPECT_NEAR(oss::display_curve(0.5), 0.7353569830524495, 1e-12);
  // The two pieces meet (to the 4 digits of the standard's constants).
  EXPECT_NEAR(oss::display_curve(0.0031308), 1.055 * std::pow(0.0031308, 1.0 / 2.4) - 0.055, 1e-7);
  double prev = 0.0;
  for (double x = 1e-4; x < 1.0; x *= 1.01) {
    EXPECT_GT(oss::display_curve(x), prev);
    prev = oss::display_curve(x);
  }
}

// 3% of the pixels are outliers (fireflies of a path tracer, white): the
// Huber loss keeps the coefficients within 2%, plain squares do not.
TEST(Fit, RobustLossResistsOutliers) {
  SKIP_WITHOUT_CERES();
  Scene scene(6000, FitMode::scene, 9);
  scene.render<oss::OssModel>(oss_truth());
  std::mt19937_64 gen(3);
  for (std::size_t i = 0; i < scene.n; ++i)
    if (std::uniform_real_distribution<double>(0.0, 1.0)(gen) < 0.03)
      for (int c = 0; c < 3; ++c) scene.target[3 * i + c] = 5.0;
  auto worst = [&](oss::FitLoss loss) {
    oss::FitOptions o;
    o.loss = loss;
    const oss::FitResult r = oss::fit(oss::Model::oss, oss_start(), scene.data(), o);
    double w = 0.0;
    for (const auto& [name, value] : r.values) w = std::max(w, relative_error(value, truth(name, oss_truth(), 1.0)));
    return w;
  };
  const double huber = worst(oss::FitLoss::huber), cauchy = worst(oss::FitLoss::cauchy),
               squares = worst(oss::FitLoss::none);
  std::printf("  worst relative error with 3%% outliers: huber %.3g, cauchy %.3g, squares %.3g\n", huber, cauchy,
              squares);
  EXPECT_LT(cauchy, 0.02);
  EXPECT_LT(huber, squares);
}

TEST(Fit, ErrorsOnHeldOutData) {
  SKIP_WITHOUT_CERES();
  Scene train(4000, FitMode::scene, 10), held(3000, FitMode::scene, 11);
  train.render<oss::OssModel>(oss_truth());
  held.render<oss::OssModel>(oss_truth());
  const oss::FitErrors before = oss::fit_errors(oss::Model::oss, oss_start(), held.data());
  const oss::FitResult r = oss::fit(oss::Model::oss, oss_start(), train.data(), {});
  const oss::FitErrors after = oss::fit_errors(oss::Model::oss, r.material, held.data());
  std::printf("  held-out RMSE: start %.3g linear, %.3g display; fitted %.2e, %.2e\n", before.rmse_linear,
              before.rmse_display, after.rmse_linear, after.rmse_display);
  EXPECT_EQ(after.pixels, held.n);
  EXPECT_GT(before.rmse_display, 0.01);
  EXPECT_LT(after.rmse_display, 1e-5);
  EXPECT_LT(after.rmse_linear, 1e-5);
  // The truth has no error; the thread count does not change the sums.
  const oss::FitErrors exact = oss::fit_errors(oss::Model::oss, oss_truth(), held.data(), 1.0, 1.0, 3);
  EXPECT_EQ(exact.rmse_linear, 0.0);
  EXPECT_EQ(oss::fit_errors(oss::Model::oss, oss_start(), held.data(), 1.0, 1.0, 1).rmse_display,
            oss::fit_errors(oss::Model::oss, oss_start(), held.data(), 1.0, 1.0, 4).rmse_display);
  // The gain multiplies the model: half the model against twice the target.
  const oss::FitErrors halved = oss::fit_errors(oss::Model::oss, oss_truth(), held.data(), 0.5);
  double sum = 0.0;
  for (double t : held.target) sum += 0.25 * t * t;
  EXPECT_NEAR(halved.rmse_linear, std::sqrt(sum / double(held.target.size())), 1e-12);
}

// The world's light (FitData::E_front, E_back) enters as each model's
// ambient term: the truth renders with no error only with it, the fit
// recovers the coefficients through it, and a uniform world (point stride 0)
// is the same as its value at every point.
TEST(Fit, WorldLightIsTheAmbientTerm) {
  SKIP_WITHOUT_CERES();
  Scene scene(3000, FitMode::scene, 12);
  scene.with_world();
  scene.render<oss::OssModel>(oss_truth());
  oss::FitData without = scene.data();
  without.E_front = without.E_back = {nullptr, 0, 1};
  EXPECT_EQ(oss::fit_errors(oss::Model::oss, oss_truth(), scene.data()).rmse_linear, 0.0);
  EXPECT_GT(oss::fit_errors(oss::Model::oss, oss_truth(), without).rmse_display, 1e-3);
  expect_recovery(oss::Model::oss, oss_start(), scene, oss_truth(), 1.0, {});
  // Uniform: stride 0 against the same value in every row.
  Scene uniform(300, FitMode::scene, 13);
  uniform.E_front.assign(3 * uniform.n, 0.0);
  uniform.E_back.assign(3 * uniform.n, 0.0);
  for (std::size_t i = 0; i < 3 * uniform.n; ++i) {
    uniform.E_front[i] = 0.4 + 0.05 * double(i % 3);
    uniform.E_back[i] = 0.1;
  }
  uniform.render<oss::BssrdfModel>(oss::make_material("skin1"));
  oss::FitData once = uniform.data();
  once.E_front.point_stride = once.E_back.point_stride = 0;
  EXPECT_EQ(oss::fit_errors(oss::Model::bssrdf, oss::make_material("skin1"), once).rmse_linear, 0.0);
  // Errors: the exact mode, one of the two, a negative or NaN irradiance.
  const auto error = [](Scene& s, const std::function<void(oss::FitData&)>& spoil) -> std::string {
    oss::FitData d = s.data();
    spoil(d);
    try {
      oss::fit_errors(oss::Model::oss, oss::make_material(), d);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  Scene exact(10, FitMode::exact);
  exact.with_world();
  EXPECT_EQ(error(exact, [](oss::FitData&) {}),
            "E_front, E_back: not read in the exact mode (one point light, no world light)");
  EXPECT_EQ(error(uniform,
                  [](oss::FitData& d) {
                    d.E_back = {nullptr, 0, 1};
                  }),
            "E_front, E_back: give both or neither (the world's light)");
  uniform.E_back[3 * 5 + 2] = -0.5;
  EXPECT_EQ(error(uniform, [](oss::FitData&) {}),
            "E_back[5] = (0.1, 0.1, -0.5): expected a finite irradiance >= 0 in every channel (W/m^2)");
  uniform.E_back[3 * 5 + 2] = NAN;
  EXPECT_NE(error(uniform, [](oss::FitData&) {}).find("E_back[5] = (0.1, 0.1, nan)"), std::string::npos);
}

TEST(Fit, WithoutCeresTheFitSaysSo) {
  if (oss::fit_available()) GTEST_SKIP() << "this build has Ceres Solver: the fit is available";
  Scene scene(10, FitMode::scene);
  scene.render<oss::OssModel>(oss::make_material());
  try {
    oss::fit(oss::Model::oss, oss::make_material(), scene.data(), {});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("libceres-dev"), std::string::npos) << e.what();
  }
}

}  // namespace
