// The expressions of the GLSL that OpenColorIO writes, for the GLSL ES
// checks (ocio_glsl_es.h): a recursive-descent parser over the tokens that
// types every expression and records each implicit int-to-float conversion
// that desktop GLSL applies; the analysis (ocio_glsl_es.cpp) derives from it
// for the declarations and statements.
#pragma once

#include <algorithm>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "ocio_es_tokens.h"
#include "ocio_es_types.h"

namespace oss::glsl::ocio_es::detail {

class Expressions {
 public:
  explicit Expressions(std::vector<Token> tokens);

 protected:
  struct Expr {
    Type type;
    std::size_t first = 0, last = 0;  // its tokens
  };
  struct Wrap {  // a conversion: constructor( tokens [first, last] )
    std::size_t first, last;
    std::string constructor;
  };
  struct Signature {
    Type result;
    std::vector<Type> params;
  };

  std::vector<Token> t_;
  std::size_t p_ = 0;
  std::vector<std::map<std::string, Type>> scopes_;
  std::map<std::string, std::vector<Signature>> functions_;  // the text's own, by name
  std::vector<Wrap> wraps_;

  const Token& peek(std::size_t k = 0) const { return t_[std::min(p_ + k, t_.size() - 1)]; }
  bool at(const char* s, std::size_t k = 0) const {
    const Token& t = peek(k);
    return (t.kind == Token::punct || t.kind == Token::ident) && t.text == s;
  }
  [[noreturn]] void fail(const std::string& what) const;
  void expect(const char* s);
  std::string identifier();
  bool at_type(std::size_t k = 0) const;
  Type type_specifier();
  // `[ size? ]` after a type or a name.
  bool array_suffix();

  // Into a value of type `to` (an initializer, assignment, return, argument).
  void convert_to(Expr& e, const Type& to);

  Expr expression();
  Expr assignment();

 private:
  const Type* lookup(const std::string& name) const;
  void to_float(Expr& e);
  void balance(Expr& a, Expr& b);

  Expr conditional();
  Expr binary(int level);
  Type combine(Expr& a, Expr& b, const std::string& op);
  Expr unary();
  Expr postfix();
  std::vector<Expr> arguments();
  Expr primary();
  Expr call(const std::string& name, std::size_t first);
};

}  // namespace oss::glsl::ocio_es::detail
