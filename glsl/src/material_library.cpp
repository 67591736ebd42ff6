// The pieces of a shader library of many materials (see library.h): the
// per-material switches resolved at generation time, and each material's copy
// of the model files renamed into its own identifiers.
#include <cctype>
#include <sstream>
#include <stdexcept>

#include "library.h"

namespace oss::glsl {
namespace {

bool is_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool is_part(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// The identifiers of a line of code, in order.
std::vector<std::string> words(std::string_view text) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < text.size();) {
    if (is_start(text[i]) && (i == 0 || !is_part(text[i - 1]))) {
      std::size_t j = i;
      while (j < text.size() && is_part(text[j])) ++j;
      out.emplace_back(text.substr(i, j - i));
      i = j;
    } else {
      ++i;
    }
  }
  return out;
}

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

// An include guard of a library file: OSS_<FILE>_GLSL.
bool is_guard(const std::string& w) {
  return w.size() > 9 && w.compare(0, 4, "OSS_") == 0 && w.compare(w.size() - 5, 5, "_GLSL") == 0;
}

// The value of a token of a resolved condition: a number, a switch of the
// material, or the index of a choice (OSS_WARD_VARIANT_DUER = 1).
bool token_value(const std::string& t, const SwitchValues& v, int* out) {
  if (!t.empty() && std::isdigit(static_cast<unsigned char>(t[0]))) {
    *out = std::stoi(t);
    return true;
  }
  const auto it = v.values.find(t);
  if (it != v.values.end()) {
    *out = it->second;
    return true;
  }
  const auto c = v.choices.find(t);
  if (c != v.choices.end()) {
    *out = c->second;
    return true;
  }
  return false;
}

}  // namespace

std::string resolve_switches(std::string_view src, const SwitchValues& v, std::string_view file) {
  struct Frame {
    bool resolved;  // a condition on a switch or a guard: decided here, its directives dropped
    bool active;    // the branch being read is taken (resolved frames)
    bool taken;     // some branch was taken (resolved frames)
  };
  std::vector<Frame> stack;
  auto emitting = [&] {
    for (const Frame& f : stack)
      if (f.resolved && !f.active) return false;
    return true;
  };
  auto fail = [&](const std::string& line, const char* why) {
    throw std::logic_error(std::string(file) + ": cannot resolve '" + line + "': " + why);
  };
  // The value of #if/#elif's condition: "A", "A == B" or "A != B".
  auto evaluate = [&](const std::string& line, const std::string& cond) {
    std::string c = cond;
    const std::size_t comment = c.find("//");
    if (comment != std::string::npos) c = c.substr(0, comment);
    std::istringstream in(c);
    std::string a, op, b, rest;
    in >> a >> op >> b >> rest;
    int x = 0, y = 0;
    if (!token_value(a, v, &x)) {
      // An undefined switch reads 0, as the GLSL preprocessor reads it.
      if (v.names.count(a) == 0) fail(line, "not a switch of the material");
      x = 0;
    }
    if (op.empty()) return x != 0;
    if (!rest.empty() || (op != "==" && op != "!=") || !token_value(b, v, &y))
      fail(line, "expected SWITCH, SWITCH == VALUE or SWITCH != VALUE");
    return op == "==" ? x == y : x != y;
  };
  std::ostringstream out;
  std::istringstream lines{std::string(src)};
  std::string raw;
  while (std::getline(lines, raw)) {
    const std::string line = trim(raw);
    if (line.empty() || line[0] != '#') {
      if (emitting()) out << raw << "\n";
      continue;
    }
    const std::vector<std::string> w = words(line.substr(1));
    const std::string directive = w.empty() ? "" : w[0];
    const std::string name = w.size() > 1 ? w[1] : "";
    const bool about_switch = [&] {
      for (std::size_t i = 1; i < w.size(); ++i)
        if (v.names.count(w[i]) || is_guard(w[i])) return true;
      return false;
    }();
    const std::string rest = line.substr(line.find(directive) + directive.size());
    if (directive == "ifdef" || directive == "ifndef" || directive == "if") {
      if (!about_switch) {
        stack.push_back({false, true, true});
        if (emitting()) out << raw << "\n";
        continue;
      }
      bool value;
      if (directive == "if")
        value = evaluate(line, rest);
      else if (is_guard(name))
        value = true;  // a guard: every material gets its own copy
      else
        value = (v.values.count(name) > 0) == (directive == "ifdef");
      const bool outer = emitting();
      stack.push_back({true, outer && value, value});
      if (!outer) stack.back().active = false;
    } else if (directive == "elif" || directive == "else") {
      if (stack.empty()) fail(line, "no #if");
      if (!stack.back().resolved) {
        if (directive == "elif" && about_switch) fail(line, "a switch in an #elif of another condition");
        if (emitting()) out << raw << "\n";
        continue;
      }
      const Frame f = stack.back();
      stack.pop_back();
      // The frames below decide whether this branch is read at all.
      const bool outer = emitting();
      const bool value = !f.taken && (directive == "else" || evaluate(line, rest));
      stack.push_back({true, outer && value, f.taken || value});
    } else if (directive == "endif") {
      if (stack.empty()) fail(line, "no #if");
      const Frame f = stack.back();
      stack.pop_back();
      if (!f.resolved && emitting()) out << raw << "\n";
    } else if (directive == "define" && is_guard(name)) {
      // the guard's own #define: dropped with the guard
    } else if (about_switch) {
      fail(line, "a switch outside #if/#ifdef");
    } else if (emitting()) {
      out << raw << "\n";
    }
  }
  if (!stack.empty()) throw std::logic_error(std::string(file) + ": unterminated #if");
  return out.str();
}

std::set<std::string> identifiers_of(std::string_view code) {
  std::set<std::string> out;
  for (std::string& w : words(code)) out.insert(std::move(w));
  return out;
}

}  // namespace oss::glsl
