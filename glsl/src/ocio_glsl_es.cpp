// The analysis of ocio_glsl_es.h: a recursive-descent parser of the GLSL
// subset that OpenColorIO writes, which types every expression and records
// each implicit int-to-float conversion that desktop GLSL applies.
#include "ocio_glsl_es.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "ocio_es_tokens.h"

namespace oss::glsl::ocio_es {
namespace {

enum class Base { void_, bool_, int_, float_, sampler };

struct Type {
  Base base = Base::void_;
  int n = 1;     // components of a scalar (1) or vector; a matrix's columns
  int rows = 0;  // a matrix's rows; 0 for scalars and vectors
  bool array = false;
  bool numeric() const { return !array && (base == Base::int_ || base == Base::float_); }
  bool matrix() const { return rows > 0; }
  bool operator==(const Type& o) const { return base == o.base && n == o.n && rows == o.rows && array == o.array; }
};

// The type that a type keyword names; false when it names none.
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

class Analysis {
 public:
  explicit Analysis(std::vector<Token> tokens) : t_(std::move(tokens)) {}

  // Parses the whole text; throws Unsupported on what it does not follow.
  void run() {
    scopes_.emplace_back();
    while (peek().kind != Token::end) external_declaration();
  }

  // The text with the conversions written out.
  std::string rewrite(const std::string& text) const {
    // At one offset: the closing ")"s first, then the openings, a later
    // (enclosing) wrap's before an earlier (inner) one's.
    struct Insert {
      std::size_t offset;
      int order;  // ")": 0; "name(": 1
      std::size_t rank;
      std::string text;
    };
    std::vector<Insert> ins;
    for (std::size_t i = 0; i < wraps_.size(); ++i) {
      ins.push_back({t_[wraps_[i].first].begin, 1, wraps_.size() - i, wraps_[i].constructor + "("});
      ins.push_back({t_[wraps_[i].last].end_, 0, 0, ")"});
    }
    std::sort(ins.begin(), ins.end(), [](const Insert& a, const Insert& b) {
      return a.offset != b.offset ? a.offset < b.offset : a.order != b.order ? a.order < b.order : a.rank < b.rank;
    });
    std::string out;
    std::size_t pos = 0;
    for (const Insert& i : ins) {
      out.append(text, pos, i.offset - pos);
      out += i.text;
      pos = i.offset;
    }
    out.append(text, pos, std::string::npos);
    return out;
  }

  std::size_t conversions() const { return wraps_.size(); }

 private:
  struct Expr {
    Type type;
    std::size_t first = 0, last = 0;  // its tokens
  };
  struct Wrap {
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
  std::map<std::string, std::vector<Signature>> functions_;
  Type return_type_;
  std::vector<Wrap> wraps_;

  const Token& peek(std::size_t k = 0) const { return t_[std::min(p_ + k, t_.size() - 1)]; }
  bool at(const char* s, std::size_t k = 0) const {
    const Token& t = peek(k);
    return (t.kind == Token::punct || t.kind == Token::ident) && t.text == s;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Unsupported(what + " at '" + peek().text + "' (offset " + std::to_string(peek().begin) + ")");
  }
  void expect(const char* s) {
    if (!at(s)) fail(std::string("expected '") + s + "'");
    ++p_;
  }
  std::string identifier() {
    if (peek().kind != Token::ident) fail("expected a name");
    return t_[p_++].text;
  }
  bool at_type(std::size_t k = 0) const {
    Type t;
    return peek(k).kind == Token::ident && type_keyword(peek(k).text, t);
  }
  Type type_specifier() {
    Type t;
    if (peek().kind != Token::ident || !type_keyword(peek().text, t)) fail("expected a type");
    ++p_;
    return t;
  }
  // `[ size? ]` after a type or a name.
  bool array_suffix() {
    if (!at("[")) return false;
    ++p_;
    if (!at("]")) expression();
    expect("]");
    return true;
  }
  const Type* lookup(const std::string& name) const {
    for (auto s = scopes_.rbegin(); s != scopes_.rend(); ++s) {
      auto it = s->find(name);
      if (it != s->end()) return &it->second;
    }
    return nullptr;
  }

  // The implicit conversion of desktop GLSL from an int scalar or ivecN,
  // written as the constructor it is defined to be.
  void to_float(Expr& e) {
    if (e.type.base != Base::int_ || e.type.array || e.type.matrix()) return;
    wraps_.push_back({e.first, e.last, e.type.n == 1 ? "float" : "vec" + std::to_string(e.type.n)});
    e.type.base = Base::float_;
  }
  // Into a value of type `to` (an initializer, assignment, return, argument).
  void convert_to(Expr& e, const Type& to) {
    if (to.base == Base::float_ && !to.array && e.type.base == Base::int_) to_float(e);
  }
  // Two operands of an arithmetic, relational or ?: operator: an int one beside a float one is converted.
  void balance(Expr& a, Expr& b) {
    if (a.type.base == Base::float_ && b.type.base == Base::int_) to_float(b);
    if (b.type.base == Base::float_ && a.type.base == Base::int_) to_float(a);
  }

  // ---- declarations -------------------------------------------------------

  void external_declaration() {
    if (at(";")) {
      ++p_;
      return;
    }
    if (at("precision")) {  // precision highp float;
      p_ += 3;
      expect(";");
      return;
    }
    if (at("struct") || at("layout")) fail("a struct or layout");
    while (peek().kind == Token::ident && qualifier_keyword(peek().text)) ++p_;
    Type type = type_specifier();
    if (array_suffix()) type.array = true;
    if (peek().kind == Token::ident && at("(", 1)) {
      function_definition(type);
      return;
    }
    declarators(type);
  }

  void function_definition(const Type& result) {
    const std::string name = identifier();
    expect("(");
    Signature sig{result, {}};
    std::map<std::string, Type> params;
    if (at("void") && at(")", 1)) ++p_;
    while (!at(")")) {
      while (peek().kind == Token::ident && qualifier_keyword(peek().text)) ++p_;
      Type t = type_specifier();
      if (peek().kind == Token::ident) {
        const std::string pname = identifier();
        if (array_suffix()) t.array = true;
        params[pname] = t;
      }
      sig.params.push_back(t);
      if (!at(")")) expect(",");
    }
    expect(")");
    auto& overloads = functions_[name];
    if (std::find_if(overloads.begin(), overloads.end(), [&](const Signature& s) { return s.params == sig.params; }) ==
        overloads.end())
      overloads.push_back(sig);
    if (at(";")) {  // a prototype
      ++p_;
      return;
    }
    return_type_ = result;
    scopes_.push_back(std::move(params));
    compound_statement();
    scopes_.pop_back();
  }

  // name [size] [= initializer] {, name ...} ;
  void declarators(const Type& type) {
    while (true) {
      const std::string name = identifier();
      Type t = type;
      if (array_suffix()) t.array = true;
      if (at("=")) {
        ++p_;
        Expr init = assignment();
        if (t.array != init.type.array) fail("an array initializer of another shape");
        convert_to(init, t);
      }
      scopes_.back()[name] = t;
      if (at(";")) break;
      expect(",");
    }
    expect(";");
  }

  // Whether a declaration (not an expression) starts here.
  bool at_declaration() const {
    if (peek().kind != Token::ident) return false;
    if (qualifier_keyword(peek().text)) return true;
    if (!at_type()) return false;
    if (peek(1).kind == Token::ident) return true;
    if (!at("[", 1)) return false;
    // type [ ... ] name (a declaration) or type [ ... ] ( (an array constructor)
    std::size_t k = 2;
    int depth = 1;
    while (depth > 0 && peek(k).kind != Token::end) {
      if (at("[", k)) ++depth;
      if (at("]", k)) --depth;
      ++k;
    }
    return peek(k).kind == Token::ident;
  }

  void local_declaration() {
    while (peek().kind == Token::ident && qualifier_keyword(peek().text)) ++p_;
    Type type = type_specifier();
    if (array_suffix()) type.array = true;
    declarators(type);
  }

  // ---- statements ---------------------------------------------------------

  void compound_statement() {
    expect("{");
    scopes_.emplace_back();
    while (!at("}")) {
      if (peek().kind == Token::end) fail("an unterminated block");
      statement();
    }
    scopes_.pop_back();
    expect("}");
  }

  void condition() {
    expect("(");
    expression();
    expect(")");
  }

  void statement() {
    if (at("{")) return compound_statement();
    if (at(";")) {
      ++p_;
      return;
    }
    if (at("if")) {
      ++p_;
      condition();
      scoped_statement();
      if (at("else")) {
        ++p_;
        scoped_statement();
      }
      return;
    }
    if (at("while")) {
      ++p_;
      condition();
      return scoped_statement();
    }
    if (at("do")) {
      ++p_;
      scoped_statement();
      expect("while");
      condition();
      expect(";");
      return;
    }
    if (at("for")) {
      ++p_;
      expect("(");
      scopes_.emplace_back();
      if (at_declaration()) {
        local_declaration();
      } else {
        if (!at(";")) expression();
        expect(";");
      }
      if (!at(";")) expression();
      expect(";");
      if (!at(")")) expression();
      expect(")");
      scoped_statement();
      scopes_.pop_back();
      return;
    }
    if (at("return")) {
      ++p_;
      if (!at(";")) {
        Expr e = expression();
        convert_to(e, return_type_);
      }
      expect(";");
      return;
    }
    if (at("break") || at("continue") || at("discard")) {
      ++p_;
      expect(";");
      return;
    }
    if (at("switch") || at("case") || at("default") || at("struct")) fail("a switch or struct");
    if (at_declaration()) return local_declaration();
    expression();
    expect(";");
  }

  // A statement with its own scope (a declaration in an if's branch).
  void scoped_statement() {
    scopes_.emplace_back();
    statement();
    scopes_.pop_back();
  }

  // ---- expressions --------------------------------------------------------

  Expr expression() {
    Expr e = assignment();
    while (at(",")) {
      ++p_;
      Expr r = assignment();
      e = {r.type, e.first, r.last};
    }
    return e;
  }

  Expr assignment() {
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

  Expr conditional() {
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
  Expr binary(int level) {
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

  Type combine(Expr& a, Expr& b, const std::string& op) {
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

  Expr unary() {
    if (at("++") || at("--") || at("+") || at("-") || at("!") || at("~")) {
      const std::size_t first = p_++;
      Expr e = unary();
      if (t_[first].text == "!") e.type = Type{Base::bool_, 1, 0, false};
      return {e.type, first, e.last};
    }
    return postfix();
  }

  Expr postfix() {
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

  std::vector<Expr> arguments() {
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

  Expr primary() {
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

  Expr call(const std::string& name, std::size_t first) {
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
    return {builtin(name, args), first, last};
  }

  // The built-in functions that OCIO calls, with desktop GLSL's conversions.
  Type builtin(const std::string& name, std::vector<Expr>& args) {
    auto one_of = [&](std::initializer_list<const char*> names) {
      return std::any_of(names.begin(), names.end(), [&](const char* n) { return name == n; });
    };
    if (args.empty()) fail("a call to '" + name + "' without arguments");
    if (one_of({"texture", "texture2D", "texture3D", "textureCube", "texture1D", "textureLod", "texture2DLod",
                "texture3DLod", "textureProj", "texture2DProj", "texture3DProj"})) {
      if (args[0].type.base != Base::sampler) fail("'" + name + "' of a non-sampler");
      for (std::size_t i = 1; i < args.size(); ++i) to_float(args[i]);  // coordinates, bias, lod
      return Type{Base::float_, 4, 0, false};
    }
    const bool float_only = one_of(
        {"radians",     "degrees",   "sin",         "cos",     "tan",     "asin",   "acos",      "atan", "sinh", "cosh",
         "tanh",        "asinh",     "acosh",       "atanh",   "pow",     "exp",    "log",       "exp2", "log2", "sqrt",
         "inversesqrt", "floor",     "ceil",        "fract",   "trunc",   "round",  "roundEven", "mod",  "mix",  "step",
         "smoothstep",  "normalize", "faceforward", "reflect", "refract", "length", "distance",  "dot",  "cross"});
    const bool int_too = one_of({"abs", "sign", "min", "max", "clamp"});  // genIType overloads too
    const bool relational =
        one_of({"lessThan", "lessThanEqual", "greaterThan", "greaterThanEqual", "equal", "notEqual"});
    if (!float_only && !int_too && !relational && !one_of({"any", "all", "not", "isnan", "isinf"}))
      fail("the function '" + name + "'");
    bool any_float = false, all_int = true;
    int widest = 1;
    for (const Expr& a : args) {
      if (a.type.array || a.type.matrix() || a.type.base == Base::sampler || a.type.base == Base::void_)
        fail("'" + name + "' of an array, matrix or sampler");
      any_float |= a.type.base == Base::float_;
      all_int &= a.type.base == Base::int_;
      widest = std::max(widest, a.type.n);
    }
    // An int argument beside a float one is converted; and all-int arguments
    // of a function with float overloads only are converted, as desktop GLSL
    // resolves sqrt(2) to sqrt(float).
    if (any_float || (float_only && all_int))
      for (Expr& a : args) to_float(a);
    if (one_of({"any", "all"})) return Type{Base::bool_, 1, 0, false};
    if (one_of({"not", "isnan", "isinf"}) || relational) return Type{Base::bool_, args[0].type.n, 0, false};
    if (one_of({"length", "distance", "dot"})) return Type{Base::float_, 1, 0, false};
    if (name == "cross") return Type{Base::float_, 3, 0, false};
    Type r = args[0].type;
    for (const Expr& a : args)
      if (a.type.base != Base::bool_) r.base = a.type.base;  // mix(x, y, bvec) keeps x's type
    r.n = widest;
    return r;
  }
};

}  // namespace

EsText analyse(const std::string& text) {
  EsText out;
  out.text = text;
  std::vector<Token> tokens;
  bool directives = false;
  try {
    tokens = tokenize(text, directives);
  } catch (const Unsupported& e) {
    out.not_followed = e.what();
    return out;
  }
  out.array_constructor = has_array_constructor(tokens);
  if (directives) {
    out.not_followed = "a preprocessor directive";
    return out;
  }
  Analysis a(std::move(tokens));
  try {
    a.run();
  } catch (const Unsupported& e) {
    out.not_followed = e.what();
    return out;
  }
  out.followed = true;
  out.conversions = a.conversions();
  out.text = a.rewrite(text);
  return out;
}

}  // namespace oss::glsl::ocio_es
