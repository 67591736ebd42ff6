// The model registry: one row per reflectance model (oss::Model), and every
// list of models in the project derives from it: the names the parsers
// accept, the parameters each reads (the parameter table's masks), the
// Python module's MODELS and MODEL_INFO, the add-on's menu titles, the fit's
// default free parameters, and the GLSL library's snippets for each lighting
// mode. Each model's row is its class's info(), in its own
// core/src/models/<model>.cpp; model_table() lists them in ModelTypes'
// order. A new model is a new enumerator, class declaration and ModelTypes
// entry (oss/models.h), its code and row in core/src/models/<model>.cpp and
// its snippets in glsl/shaders/<model>/; the build finds the last two by name
// (docs/development.md, "Adding a model").
#pragma once

#include <string_view>
#include <vector>

#include "oss/params.h"

namespace oss {

struct ModelInfo {
  Model model;
  std::string_view name;         // the id every layer uses: "brdf", "bssrdf", "oss"
  std::string_view title;        // as the add-on's menu shows it: "BRDF", "Scaled BSSRDF", "OSS"
  std::string_view description;  // one line, with the paper's equations
  // Whether its light through the body falls with the thickness bake, in the
  // exact and in the scene-lit mode (reads_thickness(mode)).
  bool thickness_exact, thickness_scene;
  bool texture_input;  // has a colour texture input (texture_color, texture_scale)
  int menu_position;   // its place in the add-on's model menu (0: first, the default)
  // The fit's default free parameters in each mode (oss::default_free).
  std::vector<std::string_view> free_scene, free_exact;
  // The GLSL library's files for the exact and the scene-lit mode, in the
  // order they are concatenated, by base name (glsl/shaders/ and
  // glsl/shaders/<model>/).
  std::vector<std::string_view> glsl_exact, glsl_scene;
  // The parameters (oss/params.h) it reads in the exact and in the scene-lit
  // mode: the parameter table's read_exact and read_scene masks come from
  // these, and tests/core/test_table_rows.cpp checks them against the model.
  std::vector<std::string_view> reads_exact, reads_scene;

  bool reads_thickness(Mode mode) const noexcept { return mode == Mode::exact ? thickness_exact : thickness_scene; }
  const std::vector<std::string_view>& default_free(Mode mode) const noexcept {
    return mode == Mode::exact ? free_exact : free_scene;
  }
  const std::vector<std::string_view>& glsl_files(Mode mode) const noexcept {
    return mode == Mode::exact ? glsl_exact : glsl_scene;
  }
  const std::vector<std::string_view>& reads(Mode mode) const noexcept {
    return mode == Mode::exact ? reads_exact : reads_scene;
  }
};

// The one light loop of the scene-lit mode, last in every model's scene-lit
// files (glsl/shaders/node_lit_loop.glsl).
inline constexpr std::string_view kLightLoopGlsl = "node_lit_loop.glsl";

// The rows, in the order of the Model enum (and of kModels, oss/models.h).
const std::vector<ModelInfo>& model_table();
const ModelInfo& model_info(Model m) noexcept;
// "brdf, bssrdf, oss": the names, for messages that list what is allowed.
std::string model_names_text();

}  // namespace oss
