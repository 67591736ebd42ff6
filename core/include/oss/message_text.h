// Text inside error messages: every message the project shows (a Python
// exception's str, a command's one-line error) is valid UTF-8, whatever
// bytes a file or argument it quotes held.
#pragma once

#include <string>
#include <string_view>

namespace oss {

// Whether s is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates,
// nothing past U+10FFFF), as Python's strict decoder reads it.
bool is_utf8(std::string_view s) noexcept;

// s with backslashes and control characters (< 0x20, 0x7f) escaped as \\ and
// \xNN, so that a file name or a key quoted in a one-line message cannot
// split the line or end it early.
std::string escape_controls(std::string_view s);

// s with each byte that is not part of a well-formed UTF-8 sequence written
// as \xNN (lower-case hex, as Python's repr() shows bytes); well-formed text,
// backslashes included, is kept as it is. So a Latin-1 "caf\xe9" or a UTF-16
// byte-order mark reaches the user as readable, whole text.
std::string escape_non_utf8(std::string_view s);

}  // namespace oss
