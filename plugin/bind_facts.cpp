// The facts of the core that other layers read instead of restating them:
// the models' cut-offs and limits, the OCIO config of Debian's Blender, and
// which models read the thickness bake.
#include "bindings.h"
#include "convert.h"
#include "oss/glsl.h"
#include "oss/models.h"

namespace oss::py_bind {

void bind_facts(py::module_& m) {
  using namespace pybind11::literals;
  m.attr("WARD_MIN_COS") = kWardMinCos;
  m.attr("WARD_MIN_ALPHA") = kWardMinAlpha;
  m.attr("MIN_EXTINCTION") = kMinExtinction;
  m.attr("MAX_LIGHTS") = glsl::kMaxLights;
  m.attr("BLENDER_OCIO_CONFIG") = std::string(glsl::kBlenderOcioConfig);
  def(
      m, "reads_thickness",
      [](const Text& model, const Text& mode) {
        return glsl::reads_thickness(model_from_name(to_name("model", model)), mode_from_name(to_name("mode", mode)));
      },
      "model"_a, "mode"_a,
      "Whether a model reads the thickness bake in a mode ('exact' or 'scene'): OSS in both, the scaled "
      "BSSRDF in the scene-lit mode.");
}

}  // namespace oss::py_bind
