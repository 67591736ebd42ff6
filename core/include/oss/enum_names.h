// A name table for an enum: each enumerator beside the word the command
// lines, the Python module and the files spell it with, so that the name, the
// parse and the "expected one of" list of an error come from one row each.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace oss {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

// The name of `value`, or the first row's where the table lacks it.
template <class E, std::size_t N>
constexpr std::string_view name_in(const EnumName<E> (&table)[N], E value) noexcept {
  for (const EnumName<E>& row : table)
    if (row.value == value) return row.name;
  return table[0].name;
}

// The enumerator spelt `name`, or nothing.
template <class E, std::size_t N>
constexpr std::optional<E> value_in(const EnumName<E> (&table)[N], std::string_view name) noexcept {
  for (const EnumName<E>& row : table)
    if (row.name == name) return row.value;
  return std::nullopt;
}

// The table's names in order, `separator` between them: "huber, cauchy, none".
template <class E, std::size_t N>
std::string names_in(const EnumName<E> (&table)[N], std::string_view separator = ", ") {
  std::string out;
  for (const EnumName<E>& row : table) out += (out.empty() ? "" : std::string(separator)) + std::string(row.name);
  return out;
}

}  // namespace oss
