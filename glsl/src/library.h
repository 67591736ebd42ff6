// The embedded shader library (glsl/shaders/*.glsl) by file, and the files
// each model's node function needs in each mode.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "oss/glsl.h"

namespace oss::glsl {

// The source of one library file; throws std::logic_error if it is missing.
std::string_view library_file(std::string_view file);

// The library files of a model's node function, in dependency order: the key
// light and node_<model>.glsl (exact), or the scene lights and
// node_<model>_lit.glsl (scene-lit).
std::vector<std::string_view> library_files(Model m, Lighting l);

// Whether the code (not the comments) of those files names `identifier` as a
// whole word.
bool library_reads(Model m, Lighting l, std::string_view identifier);

}  // namespace oss::glsl
