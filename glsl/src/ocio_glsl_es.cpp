// The analysis of ocio_glsl_es.h: the declarations and statements of the
// GLSL subset that OpenColorIO writes, on the expression parser of
// ocio_es_expressions.h, and the text with the conversions it records
// written out.
#include "ocio_glsl_es.h"

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include "ocio_es_expressions.h"
#include "ocio_es_tokens.h"

namespace oss::glsl::ocio_es {
namespace {

using detail::qualifier_keyword;
using detail::Type;

class Analysis : public detail::Expressions {
 public:
  using Expressions::Expressions;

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
  Type return_type_;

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
