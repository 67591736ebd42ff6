// The expression parser and typer of ocio_es_expressions.h.
#include "ocio_es_expressions.h"

#include <iterator>
#include <utility>

namespace oss::glsl::ocio_es::detail {

Expressions::Expressions(std::vector<Token> tokens) : t_(std::move(tokens)) {}

void Expressions::fail(const std::string& what) const {
  throw Unsupported(what + " at '" + peek().text + "' (offset " + std::to_string(peek().begin) + ")");
}

void Expressions::expect(const char* s) {
  if (!at(s)) fail(std::string("expected '") + s + "'");
  ++p_;
}

std::string Expressions::identifier() {
  if (peek().kind != Token::ident) fail("expected a name");
  return t_[p_++].text;
}

bool Expressions::at_type(std::size_t k) const {
  Type t;
  return peek(k).kind == Token::ident && type_keyword(peek(k).text, t);
}

Type Expressions::type_specifier() {
  Type t;
  if (peek().kind != Token::ident || !type_keyword(peek().text, t)) fail("expected a type");
  ++p_;
  return t;
}

bool Expressions::array_suffix() {
  if (!at("[")) return false;
  ++p_;
  if (!at("]")) expression();
  expect("]");
  return true;
}

const Type* Expressions::lookup(const std::string& name) const {
  for (auto s = scopes_.rbegin(); s != scopes_.rend(); ++s) {
    auto it = s->find(name);
    if (it != s->end()) return &it->second;
  }
  return nullptr;
}

// The implicit conversion of desktop GLSL from an int scalar or ivecN,
// written as the constructor it is defined to be.
void Expressions::to_float(Expr& e) {
  if (!e.type.converts_to_float()) return;
  wraps_.push_back({e.first, e.last, e.type.n == 1 ? "float" : "vec" + std::to_string(e.type.n)});
  e.type.base = Base::float_;
}

void Expressions::convert_to(Expr& e, const Type& to) {
  if (to.base == Base::float_ && !to.array && e.type.base == Base::int_) to_float(e);
}

// Two operands of an arithmetic, relational or ?: operator: an int one beside a float one is converted.
void Expressions::balance(Expr& a, Expr& b) {
  if (a.type.base == Base::float_ && b.type.base == Base::int_) to_float(b);
  if (b.type.base == Base::float_ && a.type.base == Base::int_) to_float(a);
}

Expressions::Expr Expressions::expression() {
  Expr e = assignment();
  while (at(",")) {
    ++p_;
    Expr r = assignment();
    e = {r.type, e.first, r.last};
  }
  return e;
}

Expressions::Expr Expressions::assignment() {
  Expr lhs = conditional();
  static const char* const ops[] = {"=", "+=", "-=", "*=", "/=", "%=", "<<=", ">>=", "&=", "^=", "|="};
  for (const char* op : ops) {
    if (at(op)) {
      ++p_;
      Expr rhs = assignment();
      convert_to(rhs, lhs.type);
      return {lhs.type, lhs.first, rhs.last};
    }
  }
  return lhs;
}

Expressions::Expr Expressions::conditional() {
  Expr c = binary(0);
  if (!at("?")) return c;
  ++p_;
  Expr a = expression();
  expect(":");
  Expr b = assignment();
  balance(a, b);
  return {a.type, c.first, b.last};
}

// Binary operators by precedence, lowest first.
Expressions::Expr Expressions::binary(int level) {
  static const std::vector<std::vector<const char*>> levels = {
      {"||"},       {"^^"},     {"&&"},         {"|"}, {"^"}, {"&"}, {"==", "!="}, {"<", ">", "<=", ">="},
      {"<<", ">>"}, {"+", "-"}, {"*", "/", "%"}};
  if (level == static_cast<int>(levels.size())) return unary();
  Expr a = binary(level + 1);
  while (true) {
    const char* op = nullptr;
    for (const char* o : levels[static_cast<std::size_t>(level)])
      if (peek().kind == Token::punct && peek().text == o) op = o;
    if (!op) return a;
    ++p_;
    Expr b = binary(level + 1);
    a = {combine(a, b, op), a.first, b.last};
  }
}

Type Expressions::combine(Expr& a, Expr& b, const std::string& op) {
  if (op == "||" || op == "^^" || op == "&&") return Type{Base::bool_, 1, 0, false};
  if (op == "==" || op == "!=") {
    if (a.type.numeric() && b.type.numeric()) balance(a, b);
    return Type{Base::bool_, 1, 0, false};
  }
  if (!a.type.numeric() || !b.type.numeric()) fail("an operator '" + op + "' on non-numbers");
  if (op == "<" || op == ">" || op == "<=" || op == ">=") {
    balance(a, b);
    return Type{Base::bool_, 1, 0, false};
  }
  if (op == "%" || op == "<<" || op == ">>" || op == "|" || op == "^" || op == "&") {
    if (a.type.base != Base::int_ || b.type.base != Base::int_) fail("an integer operator on floats");
    return a.type.n >= b.type.n ? a.type : b.type;
  }
  balance(a, b);  // + - * /
  const Type& x = a.type;
  const Type& y = b.type;
  if (x.matrix() && y.matrix()) {
    if (op != "*") return x;
    Type r = x;  // (n columns of rows) * (m columns of n) = m columns of rows
    r.n = y.n;
    return r;
  }
  if (x.matrix() && y.n > 1) {  // matrix * column vector: a vector of its rows
    if (op != "*") fail("a matrix and a vector under '" + op + "'");
    return Type{x.base, x.rows, 0, false};
  }
  if (y.matrix() && x.n > 1) {  // row vector * matrix: a vector of its columns
    if (op != "*") fail("a vector and a matrix under '" + op + "'");
    return Type{y.base, y.n, 0, false};
  }
  if (x.matrix()) return x;
  if (y.matrix()) return y;
  if (x.n > 1 && y.n > 1 && x.n != y.n) fail("vectors of different sizes");
  return x.n >= y.n ? x : y;
}

Expressions::Expr Expressions::unary() {
  if (at("++") || at("--") || at("+") || at("-") || at("!") || at("~")) {
    const std::size_t first = p_++;
    Expr e = unary();
    if (t_[first].text == "!") e.type = Type{Base::bool_, 1, 0, false};
    return {e.type, first, e.last};
  }
  return postfix();
}

Expressions::Expr Expressions::postfix() {
  Expr e = primary();
  while (true) {
    if (at("[")) {
      ++p_;
      expression();
      expect("]");
      e.last = p_ - 1;
      if (e.type.array) {
        e.type.array = false;
      } else if (e.type.matrix()) {
        e.type = Type{e.type.base, e.type.rows, 0, false};
      } else if (e.type.n > 1) {
        e.type.n = 1;
      } else {
        fail("an index into a scalar");
      }
    } else if (at(".")) {
      ++p_;
      const std::string s = identifier();
      e.last = p_ - 1;
      if (e.type.array || e.type.matrix() || e.type.base == Base::sampler || e.type.base == Base::void_)
        fail("a member or length() of an array, matrix or sampler");
      const std::string sets[] = {"xyzw", "rgba", "stpq"};
      const bool swizzle =
          s.size() <= 4 && std::any_of(std::begin(sets), std::end(sets), [&](const std::string& set) {
            return s.find_first_not_of(set.substr(0, static_cast<std::size_t>(e.type.n))) == std::string::npos;
          });
      if (!swizzle) fail("the member '." + s + "'");
      e.type.n = static_cast<int>(s.size());
    } else if (at("++") || at("--")) {
      e.last = p_++;
    } else {
      return e;
    }
  }
}

std::vector<Expressions::Expr> Expressions::arguments() {
  expect("(");
  std::vector<Expr> args;
  if (at("void") && at(")", 1)) ++p_;
  while (!at(")")) {
    args.push_back(assignment());
    if (!at(")")) expect(",");
  }
  expect(")");
  return args;
}

Expressions::Expr Expressions::primary() {
  const std::size_t first = p_;
  const Token& tok = peek();
  if (tok.kind == Token::int_literal) {
    ++p_;
    return {Type{Base::int_, 1, 0, false}, first, first};
  }
  if (tok.kind == Token::float_literal) {
    ++p_;
    return {Type{Base::float_, 1, 0, false}, first, first};
  }
  if (at("(")) {
    ++p_;
    Expr e = expression();
    expect(")");
    return {e.type, first, p_ - 1};
  }
  if (tok.kind != Token::ident) fail("expected an expression");
  if (tok.text == "true" || tok.text == "false") {
    ++p_;
    return {Type{Base::bool_, 1, 0, false}, first, first};
  }
  Type type;
  if (type_keyword(tok.text, type)) {  // a constructor: vec3(...), float[9](...)
    ++p_;
    if (type.base == Base::sampler || type.base == Base::void_) fail("a sampler or void constructor");
    const bool array = array_suffix();
    std::vector<Expr> args = arguments();
    if (array) {
      // An array constructor's arguments have the element type; desktop
      // GLSL converts an int one to a float element.
      for (Expr& a : args) convert_to(a, type);
      type.array = true;
    }
    // Other constructors convert their arguments themselves, in ES too.
    return {type, first, p_ - 1};
  }
  ++p_;
  if (at("(")) return call(tok.text, first);
  const Type* var = lookup(tok.text);
  if (!var) fail("the undeclared name '" + tok.text + "'");
  return {*var, first, first};
}

Expressions::Expr Expressions::call(const std::string& name, std::size_t first) {
  std::vector<Expr> args = arguments();
  const std::size_t last = p_ - 1;
  auto user = functions_.find(name);
  if (user != functions_.end()) {
    std::vector<const Signature*> fit;
    for (const Signature& s : user->second)
      if (s.params.size() == args.size()) fit.push_back(&s);
    if (fit.size() > 1) {  // overloads: only an exact match is followed
      for (const Signature* s : fit) {
        bool exact = true;
        for (std::size_t i = 0; i < args.size(); ++i) exact &= s->params[i] == args[i].type;
        if (exact) return {s->result, first, last};
      }
      fail("a call to an overloaded function '" + name + "'");
    }
    if (fit.empty()) fail("a call to '" + name + "' with another number of arguments");
    for (std::size_t i = 0; i < args.size(); ++i) convert_to(args[i], fit[0]->params[i]);
    return {fit[0]->result, first, last};
  }
  std::vector<Type> types;
  for (const Expr& a : args) types.push_back(a.type);
  std::vector<std::size_t> converted;
  Type result;
  try {
    result = builtin(name, types, converted);
  } catch (const UnsupportedCall& e) {
    fail(e.what());
  }
  for (std::size_t i : converted) to_float(args[i]);
  return {result, first, last};
}

}  // namespace oss::glsl::ocio_es::detail
