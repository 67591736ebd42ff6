// Reading a whole input file (a preset file, oss-glsl's --library list)
// with a size limit, so that an endless or huge file (/dev/zero, a FIFO that
// never ends, a multi-gigabyte file given by mistake) is refused with one
// line instead of filling the memory.
#pragma once

#include <cstddef>
#include <string>

namespace oss {

// The project's limit on one input file: its inputs are a few kB.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;  // 64 MiB

// The bytes of the file at `path`. Every problem throws one line of
// std::invalid_argument that starts with `label` (the caller's name of the
// file, already fit for a message, e.g. "preset file '/x/y.json'") and says
// what was expected, with `noun` ("a preset file"):
//   LABEL: cannot be read: <the system's reason>
//   LABEL: cannot be read: it is a directory, not NOUN
//   LABEL: is N bytes: expected NOUN of at most 67108864 bytes (64 MiB)
//   LABEL: gives more than 67108864 bytes (64 MiB): expected NOUN of at most 67108864 bytes (64 MiB)
// (the last for a file whose size is not known beforehand: a device, a FIFO,
// a file that grows while read). Reading stops one chunk past the limit.
std::string read_input_file(const std::string& path, const std::string& label, const std::string& noun,
                            std::size_t limit = kMaxInputFileBytes);

}  // namespace oss
