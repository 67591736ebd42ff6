// oss-glsl --library FILE: a list of materials, one per line, for one shader
// library (oss::glsl::generate_library).
#pragma once

#include <string>
#include <vector>

#include "oss/glsl.h"

namespace oss::glsl {

// Reads the list: one material per line as oss-glsl's material options
// (--name NAME, --model M, --preset NAME, --preset-file FILE, --param
// NAME=VALUE, --uniforms, --isotropic); "#" starts a comment line; a value
// with spaces goes in double quotes. Every material starts from `shared`
// (the command line's target, precision, light(s), thickness, snippet, OCIO).
// Throws std::invalid_argument naming the file and line.
std::vector<Options> read_library_file(const std::string& path, const Options& shared);

// A --param value, for the list's lines and oss-glsl's command line alike:
// "r,g,b" a colour, a number, else a choice name. A malformed colour throws
// std::invalid_argument "<where>: expected r,g,b (three numbers)".
ParamValue parse_param_value(const std::string& text, const std::string& where);

}  // namespace oss::glsl
