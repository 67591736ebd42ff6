// The tokens of the shader text that OpenColorIO writes, for the GLSL ES
// checks (ocio_glsl_es.h): a tokenizer without comments and preprocessor
// lines, and the array-constructor test.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace oss::glsl::ocio_es {

struct Token {
  enum Kind { ident, int_literal, float_literal, punct, end } kind;
  std::string text;
  std::size_t begin = 0, end_ = 0;  // offsets in the source text: [begin, end_)
};

// A construct outside the subset that the analysis follows.
struct Unsupported : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The tokens of `s` without comments and preprocessor lines (`directives`
// tells whether there were any: the analysis does not follow them); throws
// Unsupported on a construct it cannot tokenize.
std::vector<Token> tokenize(const std::string& s, bool& directives);

// `]` then `(`: only an array constructor puts them side by side in GLSL.
bool has_array_constructor(const std::vector<Token>& tokens);

}  // namespace oss::glsl::ocio_es
