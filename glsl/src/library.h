// The embedded shader library (glsl/shaders/) by file name, and the files
// each model's node function needs in each mode.
#pragma once

#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "oss/glsl.h"

namespace oss::glsl {

// The source of one library file; throws std::logic_error if it is missing.
std::string_view library_file(std::string_view file);

// One of model `m`'s library files as its node functions use it: the file's
// source, where node_lit_loop.glsl (the one scene-lit light loop, written for
// every model) has MODEL replaced by the model's name.
std::string model_file(Model m, std::string_view file);

// The library files of a model's node function, in dependency order: the key
// light and node_<model>.glsl (exact), or the scene lights and
// node_<model>_lit.glsl (scene-lit).
std::vector<std::string_view> library_files(Model m, Lighting l);

// Whether the code (not the comments) of those files names `identifier` as a
// whole word.
bool library_reads(Model m, Lighting l, std::string_view identifier);

// The code of a library file without its comments.
const std::string& library_code(std::string_view file);

// Whether a library file is shared by every material of a shader library
// (common.glsl, light.glsl, scene_light.glsl); the others (the model files
// and node_*.glsl) are copied per material, renamed and with the material's
// switches resolved.
bool shared_file(std::string_view file);

// The compile-time switches of one material (shader_switches and
// OSS_WARD_ISOTROPIC) and the choice indices they are compared with.
struct SwitchValues {
  std::map<std::string, int> values;   // this material's: {"OSS_WARD_VARIANT", 1}, ...
  std::map<std::string, int> choices;  // {"OSS_WARD_VARIANT_DUER", 1}, ...
  std::set<std::string> names;         // every switch of every model (undefined: 0)
};

// A per-material copy of a library file: every #if/#ifdef/#elif/#else on a
// switch of `v.names` decided for this material and its directives dropped,
// include guards (OSS_*_GLSL) dropped, every other directive kept. So a
// library of materials with different Ward variants, L_all, Fresnel or
// isotropy defines no global variant macro. Throws std::logic_error (naming
// `file` and the line) on a condition it cannot decide, so that a library
// file written in another form fails the library tests.
std::string resolve_switches(std::string_view code, const SwitchValues& v, std::string_view file);

// The identifiers (whole words) of some code.
std::set<std::string> identifiers_of(std::string_view code);

}  // namespace oss::glsl
