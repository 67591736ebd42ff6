// The project's one way to write a file: oss-glsl's shaders and their
// lookup textures, preset files (oss::write_preset_file), and, through the
// module (oss.write_file_atomic, oss.write_file_set), the add-on's exports.
// It never replaces what stands at the path with something else:
// - a symlink is followed (up to 40 links, dangling ones too) and its target
//   written, so the link stays a link;
// - a character device (/dev/null) or a FIFO is written into directly;
// - a socket or a block device is refused;
// - anything else (a regular file or nothing) gets a temporary file in the
//   same folder, flushed to disk and renamed over it: the folder never holds
//   a partial file, and a failure leaves the earlier file as it was. A new
//   file's mode is 0666 less the umask (as open(2), install and mv give); an
//   earlier regular file's mode is kept.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace oss {

// An I/O failure. what() is one line: "cannot write 'PATH': REASON" (or
// "cannot back up 'PATH': REASON"), REASON the errno's text or why the kind
// of file is refused; the fields let a caller word its own message.
struct OutputError : std::runtime_error {
  OutputError(std::string path_, std::string step_, int err_, const std::string& what)
      : std::runtime_error(what), path(std::move(path_)), step(std::move(step_)), err(err_) {}
  std::string path;  // as requested
  std::string step;  // what failed: "writing", "renaming the temporary file over it", ...; a refusal's reason
  int err;           // the errno, or 0 for a refused kind of file
};

// Writes the files all or nothing: all temporaries first; then, holding an
// exclusive flock on each folder involved (so concurrent runs on one output
// commit one whole set each, never a .frag of one beside a .vert of
// another), the earlier files are kept under backup names (hard links), the
// temporaries renamed, and the devices and FIFOs written; if any step fails,
// the earlier files are restored and the backups and temporaries removed.
// Throws OutputError.
void write_file_set(const std::vector<std::pair<std::string, std::string>>& files);

// One file, as write_file_set.
void write_file_atomic(const std::string& path, std::string_view bytes);

// Writes all of bytes to a file descriptor (stdout, a device); throws
// OutputError "cannot write to WHAT: REASON".
void write_all(int fd, std::string_view bytes, const std::string& what);

}  // namespace oss
