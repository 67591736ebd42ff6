// The fit's speed (issue 13: "fitting 10^6 pixels for 10 parameters
// converges in under 60 s on 2 cores"): a plain timed program, as a fit is
// one long call that Google Benchmark would only repeat.
//
// Data: 10^6 shading points on three spheres seen by three cameras, lit by
// three lights (point key, sun fill, spot behind; the exact mode: one point
// light) with random shadows and a thickness (tests/core/fit_scene.h); the target is the OSS model's own scene-lit
// radiance for known coefficients, with 2% Gaussian noise per pixel channel (a reference is never exact). The fit
// starts 20-30% off in every free coefficient and runs Levenberg-Marquardt with the default options (Huber loss, blocks
// of 4096 pixels). The free set is the 10 scalar unknowns: the OSS model's default set (rho_d, rho_ts, rho_s,
// f_s, d, alpha_x, alpha_y: 8 unknowns, f_s's red channel held, oss/fit.h) plus mm_per_unit (the thickness's
// attenuation of the translucent term) and eta_b (the bottom boundary's
// Fdr in eq. (5)); --free takes another comma-separated set of these names
// (--free default: the model's default set of 8).
//
//   oss_fit_bench [--pixels N] [--threads T] [--mode scene|exact|both] [--free a,b,...|default]
//
// Prints the wall time (and the process's CPU time: on a shared machine the
// wall time also counts the other processes' share of the cores), the
// iterations, and the time of one evaluation of all residuals and of the
// Jacobian (2 p + 1 residual evaluations), per pixel too.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fit_scene.h"
#include "oss/fit.h"

namespace {

using oss::Vec3;

// The points, lights and shadows of test_fit's recovery tests (fit_scene.h);
// the exact mode's one point light, the scene-lit mode's three.
using Data = oss_test::Scene;

double value(const oss::ParamValue& v, int c) {
  if (auto* x = std::get_if<double>(&v)) return *x;
  return std::get<Vec3>(v)[c];
}

// The 10 scalar unknowns (above).
const std::vector<std::string> kTenUnknowns = {"rho_d",   "rho_ts",  "rho_s",       "f_s",  "d",
                                               "alpha_x", "alpha_y", "mm_per_unit", "eta_b"};

int run(std::size_t pixels, int threads, oss::FitMode mode, const std::vector<std::string>& free) {
  const oss::Material truth = oss::make_material("skin1", {{"rho_d", 0.9},
                                                           {"rho_ts", 0.04},
                                                           {"rho_s", 0.3},
                                                           {"f_s", Vec3(1.0, 0.85, 0.7)},
                                                           {"d", 0.4},
                                                           {"alpha_x", 0.2},
                                                           {"alpha_y", 0.35},
                                                           {"mm_per_unit", 800.0},
                                                           {"eta_b", 1.45}});
  const oss::Material start = oss::make_material("skin1", {{"rho_d", 0.9 * 1.25},
                                                           {"rho_ts", 0.04 * 0.75},
                                                           {"rho_s", 0.3 * 1.3},
                                                           {"f_s", Vec3(1.0, 0.85 * 0.8, 0.7 * 1.25)},
                                                           {"d", 0.4 * 1.3},
                                                           {"alpha_x", 0.2 * 1.25},
                                                           {"alpha_y", 0.35 * 0.75},
                                                           {"mm_per_unit", 800.0 * 1.25},
                                                           {"eta_b", 1.45 * 0.8}});
  Data data(pixels, mode);
  {
    data.render<oss::OssModel>(truth);
    std::mt19937_64 gen(2);
    std::normal_distribution<double> noise(0.0, 0.02);
    for (double& x : data.target) x *= 1.0 + noise(gen);
  }
  oss::FitOptions options;
  options.threads = threads;
  options.free = free;  // empty: the model's default set
  const std::clock_t cpu0 = std::clock();
  const oss::FitResult r = oss::fit(oss::Model::oss, start, data.data(), options);
  const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;

  const double per_residual = r.residual_seconds / std::max(r.residual_evaluations, 1);
  const double per_jacobian = r.jacobian_seconds / std::max(r.jacobian_evaluations, 1);
  std::printf("oss fit, %s mode: %zu pixels, %s, %d unknowns, %d threads, %zu residual blocks\n",
              std::string(oss::mode_name(mode)).c_str(), pixels,
              mode == oss::FitMode::scene ? "3 lights" : "one point light", r.unknowns, r.threads, r.residual_blocks);
  std::printf("  wall time %.2f s (CPU time %.2f s on all threads), %d iterations (%d accepted), %s: %s\n", r.seconds,
              cpu, r.iterations, r.successful_steps, r.converged ? "converged" : "NOT converged",
              r.termination.c_str());
  std::printf("  residuals: %d evaluations, %.3f s each (%.1f ns per pixel)\n", r.residual_evaluations, per_residual,
              1e9 * per_residual / double(pixels));
  std::printf("  Jacobian:  %d evaluations, %.3f s each (%d residual evaluations: %.1f ns per pixel each)\n",
              r.jacobian_evaluations, per_jacobian, 2 * r.unknowns + 1,
              1e9 * per_jacobian / double(pixels) / double(2 * r.unknowns + 1));
  std::printf("  cost %.6g -> %.6g; train RMSE %.4g linear, %.4g display (the 2%% noise)\n", r.initial_cost,
              r.final_cost, r.train.rmse_linear, r.train.rmse_display);
  for (std::size_t k = 0; k < r.values.size(); ++k) {
    const std::string& name = r.values[k].first;
    const oss::ParamValue want = oss::get_param(truth, name);
    const bool colour = std::holds_alternative<Vec3>(want);
    for (int c = 0; c < (colour ? 3 : 1); ++c) {
      const double w = value(want, c), got = value(r.values[k].second, c), s = value(r.start[k].second, c);
      std::printf("  %-11s%s  true %-8.4g start %-8.4g fitted %-10.6g (%+.2e)\n", name.c_str(),
                  colour ? (c == 0   ? ".r"
                            : c == 1 ? ".g"
                                     : ".b")
                         : "  ",
                  w, s, got, (got - w) / w);
    }
  }
  return r.converged ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t pixels = 1000000;
  int threads = 0;
  std::string mode = "scene";
  std::vector<std::string> free = kTenUnknowns;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pixels" && i + 1 < argc)
      pixels = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--mode" && i + 1 < argc)
      mode = argv[++i];
    else if (a == "--free" && i + 1 < argc) {
      free.clear();
      const std::string list = argv[++i];
      if (list != "default")
        for (std::size_t b = 0, e; b <= list.size(); b = e + 1) {
          e = std::min(list.find(',', b), list.size());
          if (e > b) free.push_back(list.substr(b, e - b));
        }
    } else {
      std::fprintf(
          stderr,
          "usage: oss_fit_bench [--pixels N] [--threads T] [--mode scene|exact|both] [--free a,b,...|default]\n");
      return 2;
    }
  }
  if (!oss::fit_available()) {
    std::printf("oss_fit_bench: skipped: this build has no Ceres Solver (core/CMakeLists.txt)\n");
    return 0;
  }
  int status = 0;
  if (mode == "scene" || mode == "both") status |= run(pixels, threads, oss::FitMode::scene, free);
  if (mode == "exact" || mode == "both") status |= run(pixels, threads, oss::FitMode::exact, free);
  return status;
}
