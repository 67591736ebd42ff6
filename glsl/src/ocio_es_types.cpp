// The type keywords and the built-in functions' typing of ocio_es_types.h.
#include "ocio_es_types.h"

#include <algorithm>
#include <initializer_list>
#include <iterator>

namespace oss::glsl::ocio_es::detail {

bool type_keyword(const std::string& w, Type& t) {
  t = Type{};
  if (w == "void") return true;
  if (w == "bool" || w == "int" || w == "float") {
    t.base = w == "bool" ? Base::bool_ : w == "int" ? Base::int_ : Base::float_;
    return true;
  }
  auto digit = [](char c) { return c >= '2' && c <= '4'; };
  if (w.size() == 4 && w.compare(0, 3, "vec") == 0 && digit(w[3])) {
    t.base = Base::float_;
    t.n = w[3] - '0';
    return true;
  }
  if (w.size() == 5 && (w[0] == 'i' || w[0] == 'b') && w.compare(1, 3, "vec") == 0 && digit(w[4])) {
    t.base = w[0] == 'i' ? Base::int_ : Base::bool_;
    t.n = w[4] - '0';
    return true;
  }
  if (w.size() == 4 && w.compare(0, 3, "mat") == 0 && digit(w[3])) {
    t.base = Base::float_;
    t.n = t.rows = w[3] - '0';
    return true;
  }
  if (w.size() == 6 && w.compare(0, 3, "mat") == 0 && digit(w[3]) && w[4] == 'x' && digit(w[5])) {
    t.base = Base::float_;
    t.n = w[3] - '0';
    t.rows = w[5] - '0';
    return true;
  }
  // Float samplers only: texture() of them gives a vec4.
  if (w == "sampler2D" || w == "sampler3D" || w == "samplerCube" || w == "sampler1D" || w == "sampler2DArray") {
    t.base = Base::sampler;
    return true;
  }
  return false;
}

bool qualifier_keyword(const std::string& w) {
  static const char* const q[] = {"const",   "uniform",   "in",      "out",          "inout",    "highp",
                                  "mediump", "lowp",      "flat",    "smooth",       "centroid", "invariant",
                                  "precise", "attribute", "varying", "noperspective"};
  return std::find_if(std::begin(q), std::end(q), [&](const char* k) { return w == k; }) != std::end(q);
}

// The built-in functions that OCIO calls, with desktop GLSL's conversions.
Type builtin(const std::string& name, std::vector<Type>& args, std::vector<std::size_t>& converted) {
  auto one_of = [&](std::initializer_list<const char*> names) {
    return std::any_of(names.begin(), names.end(), [&](const char* n) { return name == n; });
  };
  auto to_float = [&](std::size_t i) {
    if (!args[i].converts_to_float()) return;
    converted.push_back(i);
    args[i].base = Base::float_;
  };
  if (args.empty()) throw UnsupportedCall("a call to '" + name + "' without arguments");
  if (one_of({"texture", "texture2D", "texture3D", "textureCube", "texture1D", "textureLod", "texture2DLod",
              "texture3DLod", "textureProj", "texture2DProj", "texture3DProj"})) {
    if (args[0].base != Base::sampler) throw UnsupportedCall("'" + name + "' of a non-sampler");
    for (std::size_t i = 1; i < args.size(); ++i) to_float(i);  // coordinates, bias, lod
    return Type{Base::float_, 4, 0, false};
  }
  const bool float_only = one_of(
      {"radians",     "degrees",   "sin",         "cos",     "tan",     "asin",   "acos",      "atan", "sinh", "cosh",
       "tanh",        "asinh",     "acosh",       "atanh",   "pow",     "exp",    "log",       "exp2", "log2", "sqrt",
       "inversesqrt", "floor",     "ceil",        "fract",   "trunc",   "round",  "roundEven", "mod",  "mix",  "step",
       "smoothstep",  "normalize", "faceforward", "reflect", "refract", "length", "distance",  "dot",  "cross"});
  const bool int_too = one_of({"abs", "sign", "min", "max", "clamp"});  // genIType overloads too
  const bool relational = one_of({"lessThan", "lessThanEqual", "greaterThan", "greaterThanEqual", "equal", "notEqual"});
  if (!float_only && !int_too && !relational && !one_of({"any", "all", "not", "isnan", "isinf"}))
    throw UnsupportedCall("the function '" + name + "'");
  bool any_float = false, all_int = true;
  int widest = 1;
  for (const Type& a : args) {
    if (a.array || a.matrix() || a.base == Base::sampler || a.base == Base::void_)
      throw UnsupportedCall("'" + name + "' of an array, matrix or sampler");
    any_float |= a.base == Base::float_;
    all_int &= a.base == Base::int_;
    widest = std::max(widest, a.n);
  }
  // An int argument beside a float one is converted; and all-int arguments
  // of a function with float overloads only are converted, as desktop GLSL
  // resolves sqrt(2) to sqrt(float).
  if (any_float || (float_only && all_int))
    for (std::size_t i = 0; i < args.size(); ++i) to_float(i);
  if (one_of({"any", "all"})) return Type{Base::bool_, 1, 0, false};
  if (one_of({"not", "isnan", "isinf"}) || relational) return Type{Base::bool_, args[0].n, 0, false};
  if (one_of({"length", "distance", "dot"})) return Type{Base::float_, 1, 0, false};
  if (name == "cross") return Type{Base::float_, 3, 0, false};
  Type r = args[0];
  for (const Type& a : args)
    if (a.base != Base::bool_) r.base = a.base;  // mix(x, y, bvec) keeps x's type
  r.n = widest;
  return r;
}

}  // namespace oss::glsl::ocio_es::detail
