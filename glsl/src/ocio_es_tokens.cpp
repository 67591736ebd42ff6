// The tokenizer of ocio_es_tokens.h.
#include "ocio_es_tokens.h"

#include <cctype>

namespace oss::glsl::ocio_es {

// The tokens of `s` without comments and preprocessor lines (`directives`
// tells whether there were any: the analysis does not follow them).
std::vector<Token> tokenize(const std::string& s, bool& directives) {
  std::vector<Token> out;
  directives = false;
  std::size_t i = 0;
  const std::size_t n = s.size();
  auto is_id = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  bool line_start = true;
  while (i < n) {
    const char c = s[i];
    if (c == '\n') {
      line_start = true;
      ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (c == '/' && i + 1 < n && s[i + 1] == '/') {
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < n && s[i + 1] == '*') {
      const std::size_t e = s.find("*/", i + 2);
      if (e == std::string::npos) throw Unsupported("an unterminated comment");
      i = e + 2;
      continue;
    }
    if (c == '#' && line_start) {
      directives = true;
      while (i < n && s[i] != '\n') i += s[i] == '\\' && i + 1 < n ? 2 : 1;  // with its continuations
      continue;
    }
    line_start = false;
    Token t;
    t.begin = i;
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      while (i < n && is_id(s[i])) ++i;
      t.kind = Token::ident;
    } else if (is_digit(c) || (c == '.' && i + 1 < n && is_digit(s[i + 1]))) {
      bool is_float = false;
      if (c == '0' && i + 1 < n && (s[i + 1] == 'x' || s[i + 1] == 'X')) {
        i += 2;
        while (i < n && std::isxdigit(static_cast<unsigned char>(s[i]))) ++i;
      } else {
        while (i < n && is_digit(s[i])) ++i;
        if (i < n && s[i] == '.') {
          is_float = true;
          ++i;
          while (i < n && is_digit(s[i])) ++i;
        }
        if (i < n && (s[i] == 'e' || s[i] == 'E')) {
          is_float = true;
          ++i;
          if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
          if (i >= n || !is_digit(s[i])) throw Unsupported("a malformed number");
          while (i < n && is_digit(s[i])) ++i;
        }
        if (is_float && i < n && (s[i] == 'f' || s[i] == 'F')) ++i;
      }
      // A suffix or letter left over (1u, 1.0lf, 0x1p3): not followed.
      if (i < n && is_id(s[i])) throw Unsupported("the number '" + s.substr(t.begin, i + 1 - t.begin) + "'");
      t.kind = is_float ? Token::float_literal : Token::int_literal;
    } else {
      static const char* const ops[] = {"<<=", ">>=", "++", "--", "<<", ">>", "<=", ">=", "==", "!=", "&&",
                                        "||",  "^^",  "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^="};
      std::size_t len = 0;
      for (const char* op : ops) {
        const std::size_t l = std::char_traits<char>::length(op);
        if (s.compare(i, l, op) == 0) {
          len = l;
          break;
        }
      }
      if (len == 0) {
        if (std::string("+-*/%<>=!~&|^?:;,.()[]{}").find(c) == std::string::npos)
          throw Unsupported(std::string("the character '") + c + "'");
        len = 1;
      }
      i += len;
      t.kind = Token::punct;
    }
    t.end_ = i;
    t.text = s.substr(t.begin, i - t.begin);
    out.push_back(std::move(t));
  }
  Token e;
  e.kind = Token::end;
  e.begin = e.end_ = n;
  out.push_back(e);
  return out;
}

// `]` then `(`: only an array constructor puts them side by side in GLSL.
bool has_array_constructor(const std::vector<Token>& tokens) {
  for (std::size_t i = 0; i + 1 < tokens.size(); ++i)
    if (tokens[i].kind == Token::punct && tokens[i].text == "]" && tokens[i + 1].text == "(" &&
        tokens[i + 1].kind == Token::punct)
      return true;
  return false;
}

}  // namespace oss::glsl::ocio_es
