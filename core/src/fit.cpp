// The fitting engine (see oss/fit.h): Levenberg-Marquardt from Ceres Solver
// over the models' batch evaluation. Without Ceres (OSS_HAVE_CERES 0) the
// same file builds everything but the solver, and fit() says what is missing.
#include "oss/fit.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <thread>
#include <utility>
#include <variant>

#include "fit_free_set.h"
#include "oss/enum_names.h"
#include "oss/format.h"
#include "oss/model_info.h"

#if OSS_HAVE_CERES
#include <ceres/ceres.h>
#endif

namespace oss {
using fit_detail::fail;
using fit_detail::FreeSet;
using fit_detail::make_free_set;
using fit_detail::mode_text;
using fit_detail::Unknown;
using fit_detail::value_of;

namespace {

// The curve of display_curve(), inline for the residual loop. sRGB's
// transfer function, IEC 61966-2-1:1999, eq. for the encoding of R'G'B'.
inline double srgb_encode(double x) noexcept {
  if (!(x > 0.0)) return 0.0;  // negative, 0 or NaN: black
  if (x >= 1.0) return 1.0;    // clamped: a display shows nothing above white
  if (x <= 0.0031308) return 12.92 * x;
  return 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

int thread_count(int requested) noexcept {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

// Runs f(chunk) for chunk = 0 .. chunks-1 on `threads` threads (chunk k on
// thread k mod threads); f must not throw.
template <class F>
void parallel_chunks(std::size_t chunks, int threads, const F& f) {
  const std::size_t t = std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), chunks);
  if (t <= 1) {
    for (std::size_t k = 0; k < chunks; ++k) f(k);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(t);
  for (std::size_t w = 0; w < t; ++w)
    pool.emplace_back([&, w] {
      for (std::size_t k = w; k < chunks; k += t) f(k);
    });
  for (auto& th : pool) th.join();
}

// Points [begin, end) of a batch, as a batch of their own.
ShadingBatch chunk_of(const ShadingBatch& b, std::size_t begin, std::size_t end) noexcept {
  ShadingBatch c = b;
  c.n = end - begin;
  for (Vec3View* v : {&c.P, &c.N, &c.T, &c.V}) v->data += static_cast<std::ptrdiff_t>(begin) * v->point_stride;
  if (c.thickness) c.thickness += begin;
  return c;
}

// Adds the world's light at points [begin, end) (chunk c of the data) to
// out[3 (i - begin) + ch]: the models' ambient entry (oss/models.h).
template <class ModelT>
void add_ambient(const ModelT& model, const FitData& d, const ShadingBatch& c, std::size_t begin,
                 double* out) noexcept {
  constexpr std::size_t kStep = 256;  // points per pass, through a buffer on the stack
  std::array<double, 3 * kStep> world;
  for (std::size_t i = 0; i < c.n; i += kStep) {
    const std::size_t m = std::min(kStep, c.n - i);
    const auto rows = [&](Vec3View v) {
      v.data += static_cast<std::ptrdiff_t>(begin + i) * v.point_stride;  // stride 0: the same everywhere
      return v;
    };
    model.radiance_ambient(chunk_of(c, i, i + m), rows(d.E_front), rows(d.E_back), Vec3OutView{world.data(), 3, 1});
    for (std::size_t k = 0; k < 3 * m; ++k) out[3 * i + k] += world[k];
  }
}

// The radiance of points [begin, end) of the data, into out[3 (i - begin) + c].
template <class ModelT>
void radiance_chunk(const ModelT& model, const FitData& d, std::size_t begin, std::size_t end, double* out) noexcept {
  const ShadingBatch c = chunk_of(d.points, begin, end);
  const Vec3OutView view{out, 3, 1};
  if (d.mode == FitMode::exact) {
    model.radiance(c, d.light, view);
  } else {
    SceneLights lights = d.lights;
    if (lights.visibility) lights.visibility += begin * lights.count;
    model.radiance_lit(c, lights, view);
    if (d.E_front.data) add_ambient(model, d, c, begin, out);
  }
}

// --- checks ------------------------------------------------------------------

void check_option(const char* name, double v, bool positive) {
  const bool ok = positive ? (v > 0.0 && std::isfinite(v)) : (v >= 0.0 && std::isfinite(v));
  if (!ok)
    fail(std::string("option '") + name + "' = " + fmt(v) + ": expected a finite " + name +
         (positive ? " > 0" : " >= 0"));
}

void check_options(const FitOptions& o) {
  check_option("loss_scale", o.loss_scale, true);
  check_option("exposure", o.exposure, true);
  check_option("gain", o.gain, true);
  check_option("function_tolerance", o.function_tolerance, false);
  check_option("parameter_tolerance", o.parameter_tolerance, false);
  check_option("gradient_tolerance", o.gradient_tolerance, false);
  if (o.max_iterations < 0)
    fail("option 'max_iterations' = " + std::to_string(o.max_iterations) + ": expected max_iterations >= 0");
  if (o.threads < 0) fail("option 'threads' = " + std::to_string(o.threads) + ": expected threads >= 0");
  if (o.block_size < 1) fail("option 'block_size' = 0: expected block_size >= 1");
}

void check_data(const FitData& d) {
  if (d.points.n == 0) fail("data: no points: expected at least one pixel to fit");
  if (!d.target) fail("target: missing: expected n RGB values");
  for (std::size_t i = 0; i < d.points.n; ++i) {
    const double* t = d.target + 3 * i;
    if (!(std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2])))
      fail("target[" + std::to_string(i) + "] = " + fmt(Vec3(t[0], t[1], t[2])) + ": expected finite numbers");
  }
  if (d.mode == FitMode::exact) {
    if (d.E_front.data || d.E_back.data)
      fail("E_front, E_back: not read in the exact mode (one point light, no world light)");
    const std::string problem = point_light_problem(d.light);
    if (!problem.empty()) fail(problem);
    return;
  }
  if (d.lights.count == 0 || !d.lights.lights) fail("lights: none given: the scene-lit mode needs at least one light");
  for (std::size_t j = 0; j < d.lights.count; ++j)
    validate_light(d.lights.lights[j], "lights[" + std::to_string(j) + "]");
  if (!d.E_front.data != !d.E_back.data) fail("E_front, E_back: give both or neither (the world's light)");
  for (const auto& [name, E] : {std::pair{"E_front", d.E_front}, std::pair{"E_back", d.E_back}}) {
    if (!E.data) continue;
    for (std::size_t i = 0; i < (E.point_stride == 0 ? 1 : d.points.n); ++i) {
      const Vec3 e = E[i];
      for (int ch = 0; ch < 3; ++ch)
        if (!(e[ch] >= 0.0 && e[ch] <= std::numeric_limits<double>::max()))
          fail(std::string(name) + "[" + std::to_string(i) + "] = " + fmt(e) +
               ": expected a finite irradiance >= 0 in every channel (W/m^2)");
    }
  }
}

// The model's own check of a material (the dipole's extinction, ...).
void check_material(Model model, const Material& m) {
  validate(m);
  visit_model(model, m, [](const auto&) {});
}

}  // namespace

// --- names -------------------------------------------------------------------

namespace {
constexpr EnumName<FitLoss> kLosses[] = {
    {FitLoss::huber, "huber"}, {FitLoss::cauchy, "cauchy"}, {FitLoss::none, "none"}};
}  // namespace

std::string_view fit_loss_name(FitLoss l) noexcept { return name_in(kLosses, l); }

FitLoss fit_loss_from_name(std::string_view name) {
  if (const auto l = value_in(kLosses, name)) return *l;
  fail("loss = '" + std::string(name) + "': expected one of: " + names_in(kLosses));
}

double display_curve(double x) noexcept { return srgb_encode(x); }

FitErrors fit_errors(Model model, const Material& material, const FitData& data, double gain, double exposure,
                     int threads) {
  check_material(model, material);
  check_data(data);
  check_option("gain", gain, false);
  check_option("exposure", exposure, true);
  constexpr std::size_t kChunk = 4096;
  const std::size_t n = data.points.n;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> sum_linear(chunks), sum_display(chunks);
  // Each chunk's linear sum of squares also as scale^2 * ssq (LAPACK dnrm2's
  // way), for the sums that overflow: e^2 is inf past |e| = 1.3e154, and a
  // target near 1e300 has finite errors of that size.
  std::vector<double> scale_linear(chunks), ssq_linear(chunks, 1.0);
  visit_model(model, material, [&](const auto& m) {
    parallel_chunks(chunks, thread_count(threads), [&](std::size_t k) {
      const std::size_t begin = k * kChunk, end = std::min(n, begin + kChunk);
      std::vector<double> rgb(3 * (end - begin));
      radiance_chunk(m, data, begin, end, rgb.data());
      double lin = 0.0, disp = 0.0, largest = 0.0;
      auto error = [&](std::size_t j) { return gain * rgb[j] - data.target[3 * begin + j]; };
      for (std::size_t j = 0; j < rgb.size(); ++j) {
        const double model_value = gain * rgb[j], target = data.target[3 * begin + j];
        const double e = model_value - target;
        const double f = srgb_encode(exposure * model_value) - srgb_encode(exposure * target);
        lin += e * e;
        disp += f * f;
        largest = std::max(largest, std::abs(e));
      }
      sum_linear[k] = lin;
      sum_display[k] = disp;
      scale_linear[k] = std::sqrt(lin);
      if (!std::isfinite(lin) && std::isfinite(largest)) {
        double ssq = 0.0;
        for (std::size_t j = 0; j < rgb.size(); ++j) ssq += (error(j) / largest) * (error(j) / largest);
        scale_linear[k] = largest;
        ssq_linear[k] = ssq;
      }
    });
  });
  // Summed in chunk order: the same result for any thread count.
  double lin = 0.0, disp = 0.0, largest = 0.0;
  for (std::size_t k = 0; k < chunks; ++k) {
    lin += sum_linear[k];
    disp += sum_display[k];
    largest = std::max(largest, scale_linear[k]);
  }
  const double count = 3.0 * static_cast<double>(n);
  double rmse_linear = std::sqrt(lin / count);
  if (!std::isfinite(lin) && std::isfinite(largest)) {
    double ssq = 0.0;
    for (std::size_t k = 0; k < chunks; ++k)
      ssq += (scale_linear[k] / largest) * (scale_linear[k] / largest) * ssq_linear[k];
    rmse_linear = largest * std::sqrt(ssq / count);
  }
  return {rmse_linear, std::sqrt(disp / count), n};
}

bool fit_available() noexcept { return OSS_HAVE_CERES != 0; }

#if !OSS_HAVE_CERES

FitResult fit(Model model, const Material& start, const FitData& data, const FitOptions& options) {
  // The same checks as with the solver, then what is missing.
  check_material(model, start);
  check_options(options);
  check_data(data);
  make_free_set(model, data.mode, start, options.gain, options.free);
  (void)value_of;
#if OSS_FIT_STUB
  throw std::runtime_error(
      "fit: the Blender add-on's module has no solver (it would need Ceres Solver's shared libraries, which "
      "Blender does not install): fit with the project's full module (PYTHONPATH=<build>/plugin)");
#else
  throw std::runtime_error(
      "fit: this build has no Ceres Solver (it was configured without it): install it (Debian: apt-get install "
      "libceres-dev, or make deps) and configure again");
#endif
}

#else

namespace {

// What every residual block of one fit shares.
struct Context {
  Model model;
  Material start;
  const FitData* data;
  FreeSet free;
  double gain0;
  double exposure;
  std::vector<double> target_display;         // D(exposure * target), point-major
  std::unique_ptr<ceres::LossFunction> loss;  // null: plain squares
};

// The residuals of pixels [begin, end): for each pixel channel
// r = sign(e) sqrt(rho(e^2)), e = D(exposure gain model) - D(exposure target),
// rho the robust loss (oss/fit.h). False where the model rejects the material
// (the dipole's extinction with sigma free), which Ceres takes as a failed step.
struct BlockCost {
  const Context* ctx;
  std::size_t begin, end;

  bool operator()(double const* const* parameters, double* residuals) const {
    Material m = ctx->start;
    double gain = ctx->gain0;
    ctx->free.apply(parameters[0], m, gain);
    try {
      // The radiance goes straight into the residuals and is turned into
      // them in place.
      visit_model(ctx->model, m, [&](const auto& model) { radiance_chunk(model, *ctx->data, begin, end, residuals); });
    } catch (const std::invalid_argument&) {
      return false;
    }
    const double scale = ctx->exposure * gain;
    const double* target = ctx->target_display.data() + 3 * begin;
    const std::size_t count = 3 * (end - begin);
    for (std::size_t k = 0; k < count; ++k) {
      const double e = srgb_encode(scale * residuals[k]) - target[k];
      if (ctx->loss) {
        double rho[3];
        ctx->loss->Evaluate(e * e, rho);
        residuals[k] = std::copysign(std::sqrt(rho[0]), e);
      } else {
        residuals[k] = e;
      }
    }
    return true;
  }
};

}  // namespace

FitResult fit(Model model, const Material& start, const FitData& data, const FitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  check_material(model, start);
  check_options(options);
  if (model != Model::bssrdf && options.gain != 1.0)
    fail("option 'gain' = " + fmt(options.gain) + ": only the bssrdf model has a gain (the " +
         std::string(model_name(model)) + " model's radiance is linear in its own coefficients): expected 1");
  check_data(data);

  Context ctx{model,        start,
              &data,        make_free_set(model, data.mode, start, options.gain, options.free),
              options.gain, options.exposure,
              {},           nullptr};
  switch (options.loss) {
    case FitLoss::huber:
      ctx.loss = std::make_unique<ceres::HuberLoss>(options.loss_scale);
      break;
    case FitLoss::cauchy:
      ctx.loss = std::make_unique<ceres::CauchyLoss>(options.loss_scale);
      break;
    case FitLoss::none:
      break;
  }
  const int threads = thread_count(options.threads);
  const std::size_t n = data.points.n;
  ctx.target_display.resize(3 * n);
  constexpr std::size_t kChunk = 1 << 16;
  parallel_chunks((n + kChunk - 1) / kChunk, threads, [&](std::size_t k) {
    const std::size_t end = std::min(3 * n, 3 * (k + 1) * kChunk);
    for (std::size_t j = 3 * k * kChunk; j < end; ++j)
      ctx.target_display[j] = srgb_encode(options.exposure * data.target[j]);
  });

  const FreeSet& fs = ctx.free;
  const int p = static_cast<int>(fs.unknowns.size());
  std::vector<double> x(fs.unknowns.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = fs.unknowns[k].start;

  ceres::Problem problem;                   // owns the cost functions
  const ceres::NumericDiffOptions numeric;  // relative step 1e-6
  std::size_t blocks = 0;
  for (std::size_t begin = 0; begin < n; begin += options.block_size, ++blocks) {
    const std::size_t end = std::min(n, begin + options.block_size);
    auto* cost = new ceres::DynamicNumericDiffCostFunction<BlockCost, ceres::CENTRAL>(new BlockCost{&ctx, begin, end},
                                                                                      ceres::TAKE_OWNERSHIP, numeric);
    cost->AddParameterBlock(p);
    cost->SetNumResiduals(static_cast<int>(3 * (end - begin)));
    problem.AddResidualBlock(cost, nullptr, x.data());
  }
  for (int k = 0; k < p; ++k) {
    const Unknown& u = fs.unknowns[static_cast<std::size_t>(k)];
    problem.SetParameterLowerBound(x.data(), k, u.lo);
    if (std::isfinite(u.hi)) problem.SetParameterUpperBound(x.data(), k, u.hi);
  }

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // A handful of unknowns and millions of residuals: the p x p normal
  // equations are all the solver factors.
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  // With bounds, Ceres' trust region takes a projected Armijo line search
  // along each step; its default cubic interpolation evaluates the gradient
  // (a whole numeric Jacobian) at the trial point, quadratic interpolation
  // only the cost: a third of the fit's time.
  so.line_search_interpolation_type = ceres::QUADRATIC;
  so.num_threads = threads;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.minimizer_progress_to_stdout = options.verbose;
  std::string why;
  if (!so.IsValid(&why)) throw std::logic_error("fit: Ceres refuses the solver options: " + why);

  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  FitResult r;
  r.material = start;
  r.gain = options.gain;
  fs.apply(x.data(), r.material, r.gain);
  // The projected values are the fitted ones; keep x in step for texture_scale.
  double texture_scale = 1.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Unknown& u = fs.unknowns[k];
    x[k] = x[k] >= u.lo ? std::min(x[k], u.hi) : u.lo;
    if (u.kind == Unknown::Kind::texture_scale) texture_scale = x[k];
  }
  r.free = fs.names;
  for (const std::string& name : fs.names) {
    r.start.emplace_back(name, value_of(name, start, options.gain, 1.0));
    r.values.emplace_back(name, value_of(name, r.material, r.gain, texture_scale));
  }
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  r.successful_steps = summary.num_successful_steps;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.residual_evaluations = summary.num_residual_evaluations;
  r.jacobian_evaluations = summary.num_jacobian_evaluations;
  r.residual_seconds = summary.residual_evaluation_time_in_seconds;
  r.jacobian_seconds = summary.jacobian_evaluation_time_in_seconds;
  r.residual_blocks = blocks;
  r.unknowns = p;
  r.threads = threads;
  if (summary.termination_type == ceres::FAILURE)
    throw std::runtime_error("fit: the solver failed: " + summary.message);
  r.train = fit_errors(model, r.material, data, r.gain, options.exposure, threads);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

#endif

}  // namespace oss
