// GLSL ES checks of the shader text that OpenColorIO writes for the ES
// targets (ocio_glsl_es.cpp, ocio_es_expressions.cpp, ocio_es_types.cpp,
// ocio_es_tokens.cpp; used by ocio_transform.cpp).
//
// OCIO writes one GLSL for all its languages and tests it on desktop GLSL,
// where an int operand beside a float one is converted implicitly (GLSL 1.20
// and later; GLSL 4.60 section 4.1.10: "the same conversion that would be
// done under explicit conversion, using a constructor"). GLSL ES has no
// implicit conversions, and OCIO 2.4.0 to 2.5.1 rely on some (ACES 2.0's table
// lookups: `i_base + 1`, `(i_lo + 0.5) / 363`; OpenColorIO issue #2269, fixed
// in 2.5.2). analyse() parses the text, types every expression and writes
// each implicit int-to-float conversion that desktop GLSL applies as that
// constructor, float() (vecN() for an ivecN): the code keeps its meaning and
// becomes valid GLSL ES. It follows the subset of GLSL that OCIO writes
// (functions, declarations, if/for/while/do, expressions, const arrays, the
// built-in functions); on anything else it says what, and the text stays as
// OCIO wrote it.
//
// has_array_constructor() finds what GLSL ES 1.00 lacks: array constructors
// (`float[9](...)`), with which OCIO writes constant tables.
#pragma once

#include <cstddef>
#include <string>

namespace oss::glsl::ocio_es {

struct EsText {
  std::string text;  // OCIO's text, with its implicit conversions written out
  std::size_t conversions = 0;
  bool followed = false;     // false: the analysis met something it does not follow; text unchanged
  std::string not_followed;  // what, when !followed
  bool array_constructor = false;
};

// OCIO's text with its implicit conversions written out, or unchanged with
// what the analysis does not follow (ocio_glsl_es.cpp).
EsText analyse(const std::string& text);

}  // namespace oss::glsl::ocio_es
