// Writes a set of output files (a shader's .frag, .vert, lookup textures and
// their manifest) all or nothing, for oss-glsl -o.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace oss::glsl {

// An I/O failure: the message names the path and the errno's text.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Each (path, bytes) is written as follows:
// - a symlink is followed (up to 40 links, dangling ones too) and its target
//   written, so the link stays a link;
// - a character device or FIFO is written into directly (no rename);
// - anything else (a regular file or nothing) gets a temporary file in the same
//   folder, renamed over it: the folder never holds a partial file.
// All temporaries are written first. Then, holding an exclusive flock on each
// folder involved (so concurrent runs on one output commit one whole set each,
// never a .frag of one beside a .vert of another), the earlier files are kept
// under backup names (hard links), the temporaries renamed, and the devices
// and FIFOs written; if any step fails, the earlier files are restored and
// the backups and temporaries removed. Throws OutputError.
void write_file_set(const std::vector<std::pair<std::string, std::string>>& files);

// Writes all of bytes to a file descriptor (stdout, a device); throws
// OutputError naming `what` and the errno.
void write_all(int fd, const std::string& bytes, const std::string& what);

}  // namespace oss::glsl
