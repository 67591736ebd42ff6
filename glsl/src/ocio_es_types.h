// The types of the GLSL that OpenColorIO writes, for the GLSL ES checks
// (ocio_glsl_es.h): the type and qualifier keywords, and the typing of the
// built-in functions that OCIO calls, with desktop GLSL's conversions.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace oss::glsl::ocio_es::detail {

enum class Base { void_, bool_, int_, float_, sampler };

struct Type {
  Base base = Base::void_;
  int n = 1;     // components of a scalar (1) or vector; a matrix's columns
  int rows = 0;  // a matrix's rows; 0 for scalars and vectors
  bool array = false;
  bool numeric() const { return !array && (base == Base::int_ || base == Base::float_); }
  bool matrix() const { return rows > 0; }
  // An int scalar or ivecN: what desktop GLSL's implicit conversion to float applies to.
  bool converts_to_float() const { return base == Base::int_ && !array && !matrix(); }
  bool operator==(const Type& o) const { return base == o.base && n == o.n && rows == o.rows && array == o.array; }
};

// The type that a type keyword names; false when it names none.
bool type_keyword(const std::string& w, Type& t);

bool qualifier_keyword(const std::string& w);

// A call that builtin() does not follow: what, for the parser to say where.
struct UnsupportedCall : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The type of a call to the built-in function `name` with arguments of types
// `args`, with desktop GLSL's conversions: the arguments it converts to float
// get float in `args` and their indices, in order, in `converted`. Throws
// UnsupportedCall on a function or arguments it does not follow.
Type builtin(const std::string& name, std::vector<Type>& args, std::vector<std::size_t>& converted);

}  // namespace oss::glsl::ocio_es::detail
