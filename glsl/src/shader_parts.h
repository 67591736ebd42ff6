// The pieces that the two shader assemblers share: generate() (one
// material's shader, generator.cpp, which defines these) and
// generate_library() with the named snippets (many materials' copies in one
// shader, generator_library.cpp).
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "ocio_transform.h"
#include "oss/glsl.h"

namespace oss::glsl::parts {

// The mode of the options: scene-lit where they ask for lights.
Lighting lighting(const Options& o);
// Whether the forward pass reads the a_thickness attribute.
bool uses_thickness(const Options& o);
// lights: 0 (the exact mode) or 1..kMaxLights; else throws std::invalid_argument.
void check_lights(int lights);
bool is_es(Target t);
bool ward_isotropic(const Options& o);

// Every identifier of `text` that `map` names, replaced by its value.
std::string rename_identifiers(std::string_view text, const std::map<std::string, std::string>& map);

// The shader's text, in the order a shader holds it: the #version line, the
// header comment of `stage`, the snippet guards, the defines and types that
// every material shares, one material's inputs, the per-frame uniforms, the
// vertex shader.
std::string version_line(Target t);
std::string header(const Options& o, const char* stage);
std::string snippet_guards(const Options& o, const std::string& id);
std::string prelude_common(const Options& o);
std::string material_block(const Options& o, const std::vector<ShaderInput>& inputs, const std::string& id,
                           const std::string& binding = "set = 0, binding = 1");
std::string frame_uniforms(const Options& o, bool vertex);
std::string vertex_shader(const Options& o, const std::string& head = "");

// The node function of material `id` ("" unnamed), of `kind` ("", "_lit",
// "_thickness").
std::string node_name(const Options& o, const std::string& id, std::string_view kind);

// main()'s pieces: the fragment shader's inputs and colour output (returns
// the output's name), the node functions' geometry arguments, the key light's
// arguments, and the colour written through the OCIO function, if any.
std::string fragment_interface(std::ostream& s, Target t, bool thickness);
extern const char* const kNodeGeometry;
const char* key_light_arguments(LightType light);
void write_color(std::ostream& s, const std::string& color, const std::string& ocio_function);

// The OCIO display/view transform of Options::ocio (none without it), and
// the ES sampler precisions its lookup tables need.
OcioShader ocio_transform(const Options& o);
std::string sampler_precisions(const Options& o, const OcioShader& ocio);

// A snippet with a name (generator_library.cpp): the material's own copy of
// the model files, its names carrying its identifier.
Shader named_snippet(const Options& o, const std::string& id);

}  // namespace oss::glsl::parts
