// Fitting a model's coefficients to target radiance (issue 13, item 1): the
// paper fitted its white coating with Levenberg-Marquardt, and says that
// rho_d, rho_s and rho_ts "can be derived from the experiments". This is the
// engine: Levenberg-Marquardt from Ceres Solver (Agarwal, Mierle et al.,
// http://ceres-solver.org) over the core's own batch evaluation (oss/models.h),
// in the scene-lit mode (SceneLights: visibility per light, thickness) or the
// exact mode (one PointLight).
//
// The residual. Per pixel and channel, display-referred and robust:
//   e = D(exposure * gain * model) - D(exposure * target),
//   D(x) = the sRGB transfer function (IEC 61966-2-1) of x clamped to [0, 1]
// (display_curve() below), so that highlights do not dominate and the error
// is the one a viewer sees. Each e goes through a robust loss rho (Ceres'
// own HuberLoss or CauchyLoss of scale `loss_scale`, in display units) one
// pixel channel at a time: a residual block holds thousands of pixels, and a
// Ceres LossFunction would act on a block's whole squared norm, so the block
// returns r = sign(e) sqrt(rho(e^2)) and the cost is 1/2 sum rho(e^2), exactly
// the cost of one block per pixel channel with that loss.
//
// Derivatives. Numeric, central differences (Ceres'
// DynamicNumericDiffCostFunction, relative step 1e-6, at least 1.5e-8) over
// residual blocks of `block_size` pixels, each evaluated with the models'
// batch functions; Ceres evaluates the blocks on `threads` threads. A step
// of the differences that leaves a parameter's bounds is evaluated at the
// bound (the models reject values outside the table's ranges), so on a bound
// the difference is one-sided and half the slope there.
//
// Free parameters. Any Float or Color row of the parameter table that the
// model reads in the mode (param_read, oss/params.h): a colour is three
// unknowns, one per channel. Bounds are the row's range; an exclusive end
// (mm_per_unit > 0) becomes the nearest double inside it. And three fit-only
// names, which are not table rows:
//   alpha          Ward roughness with alpha_x = alpha_y tied (isotropic);
//                  starts at (alpha_x + alpha_y) / 2; the range of alpha_x.
//   texture_scale  BRDF model: one scale s on the starting texture_color,
//                  texture_color = s * texture_color_start, 0 <= s and
//                  s * max channel <= 1 (the row's range); starts at 1.
//   gain           scaled BSSRDF only: an output scale, radiance = gain *
//                  the model's radiance. No Material field holds it: it is
//                  returned in FitResult::gain (and values), and a renderer
//                  applies it as a factor on the light (the exact mode's L,
//                  every scene light's power) or on the material's output.
//                  (The OSS and BRDF radiance are already linear in their
//                  own coefficients, so a gain there would be degenerate.)
// The default free sets (default_free()):
//   oss     rho_d, rho_ts, rho_s, f_s, d, alpha_x, alpha_y (both modes)
//   brdf    rho_s, alpha, texture_scale (both modes)
//   bssrdf  exact: k, gain; scene-lit: mm_per_unit, gain (the scene-lit form
//           does not read k: its distance is the thickness, in mm through
//           mm_per_unit; see oss/models.h)
// The OSS lobe is f_s * f_ward, and f_ward is linear in rho_s, so the data
// see only the product rho_s * f_s: with both free, f_s's largest channel
// of the start (the first on ties) is held and its other two channels are
// fitted, rho_s carrying the lobe's strength (an f_s of 0 everywhere is an
// error then).
//
// Requires Ceres: a build configured without it (core/CMakeLists.txt) has
// fit_available() false and fit() throws std::runtime_error saying so;
// fit_errors() and the rest need no solver.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "oss/lights.h"
#include "oss/models.h"
#include "oss/params.h"

namespace oss {

// The two modes of the data (README "The two modes"): oss::Mode (oss/params.h,
// with mode_name() and mode_from_name()).
using FitMode = Mode;
// The robust loss of each pixel channel's display error.
enum class FitLoss { huber, cauchy, none };

std::string_view fit_loss_name(FitLoss l) noexcept;  // "huber", "cauchy", "none"
FitLoss fit_loss_from_name(std::string_view name);

// The display curve of the residual: the sRGB transfer function (IEC
// 61966-2-1: 12.92 x up to 0.0031308, 1.055 x^(1/2.4) - 0.055 above) of x
// clamped to [0, 1]; NaN gives 0. Continuous, and differentiable but at the
// clamps and the joint of its two pieces.
double display_curve(double x) noexcept;

// The data of a fit: n shading points, the lights of the mode, and the
// target's linear RGB radiance per point, point-major: target[3 i + c].
// Scene-lit: `lights` (SceneLights, oss/models.h; its visibility is
// point-major, visibility[i * count + j], or nullptr for all visible) and
// the points' thickness (ShadingBatch::thickness, scene units), and the
// world's light: E_front and E_back, the irradiance of the hemispheres around
// N and -N at each point (the ambient entry radiance_ambient, oss/models.h:
// what Blender's Diffuse and Translucent BSDFs take from the world; point
// stride 0: the same everywhere; data nullptr: no world light), added to the
// lights' radiance. Exact: `light` (the exact mode has no world light).
struct FitData {
  ShadingBatch points;
  const double* target = nullptr;
  FitMode mode = FitMode::scene;
  SceneLights lights;
  PointLight light;
  Vec3View E_front{nullptr, 0, 1}, E_back{nullptr, 0, 1};
};

struct FitOptions {
  // The free parameters; empty: default_free(model, mode).
  std::vector<std::string> free;
  FitLoss loss = FitLoss::huber;
  double loss_scale = 0.05;       // display units (the curve's range is [0, 1]); > 0
  double exposure = 1.0;          // > 0: multiplies model and target before the curve
  double gain = 1.0;              // > 0: the bssrdf's gain where fixed, its start where free; 1 for the others
  int max_iterations = 100;       // Levenberg-Marquardt iterations, >= 0
  int threads = 0;                // >= 0; 0: every hardware thread
  std::size_t block_size = 4096;  // pixels per residual block, >= 1
  // Ceres' stopping rules: relative cost change, relative step, max gradient.
  double function_tolerance = 1e-8;
  double parameter_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  bool verbose = false;  // Ceres' per-iteration progress on stdout
};

// Errors of a material against a target, over every pixel and channel:
// rmse_linear = sqrt(mean (gain * model - target)^2), in the target's units;
// rmse_display = sqrt(mean (D(exposure gain model) - D(exposure target))^2).
struct FitErrors {
  double rmse_linear = 0.0;
  double rmse_display = 0.0;
  std::size_t pixels = 0;
};

struct FitResult {
  Material material;              // the start with the fitted values
  double gain = 1.0;              // the bssrdf's output scale (1 unless fitted or given)
  std::vector<std::string> free;  // the free names, in the order given
  ParamList start;                // each free name's starting value (a number or a colour)
  ParamList values;               // and its fitted value
  double initial_cost = 0.0;      // 1/2 sum rho(e^2) at the start
  double final_cost = 0.0;
  int iterations = 0;        // Levenberg-Marquardt steps tried
  int successful_steps = 0;  // of which accepted
  double seconds = 0.0;      // wall time of fit()
  bool converged = false;    // a tolerance was met (not the iteration limit)
  std::string termination;   // Ceres' report of why it stopped
  FitErrors train;           // fit_errors() of the result on the fit's data
  // Ceres' counts and times of full evaluations (all blocks) of the
  // residuals and of the Jacobian (2 p + 1 residual evaluations each).
  int residual_evaluations = 0;
  int jacobian_evaluations = 0;
  double residual_seconds = 0.0;
  double jacobian_seconds = 0.0;
  std::size_t residual_blocks = 0;
  int unknowns = 0;  // scalar unknowns (a colour counts 3, f_s 2 with rho_s)
  int threads = 0;
};

// Whether this build has the solver (Ceres).
bool fit_available() noexcept;

// The default free set of a model in a mode (above).
std::vector<std::string> default_free(Model model, FitMode mode);
// Every name fit() accepts for a model in a mode: the table's Float and
// Color rows that it reads there, then the fit-only names that apply.
std::vector<std::string> fittable(Model model, FitMode mode);

// Fits the free parameters of `start` (a valid material: validate()) to the
// data. Throws std::invalid_argument for a bad free set (one message naming
// every bad name), bad options (naming the option), or bad data (a missing
// or non-finite target, naming its element; an unusable light, naming it;
// no points), and std::runtime_error without Ceres.
FitResult fit(Model model, const Material& start, const FitData& data, const FitOptions& options = {});

// The errors of `material` (times `gain`) on held-out data; the data are
// checked as by fit(). threads: 0 for every hardware thread; the result does
// not depend on the thread count.
FitErrors fit_errors(Model model, const Material& material, const FitData& data, double gain = 1.0,
                     double exposure = 1.0, int threads = 0);

}  // namespace oss
