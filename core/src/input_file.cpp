// oss/input_file.h.
#include "oss/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace oss {
namespace {

// "67108864 bytes (64 MiB)"; MiB only where the limit is a whole number of them.
std::string limit_text(std::size_t limit) {
  std::string s = std::to_string(limit) + " bytes";
  if (limit % (std::size_t{1} << 20) == 0) s += " (" + std::to_string(limit >> 20) + " MiB)";
  return s;
}

}  // namespace

std::string read_input_file(const std::string& path, const std::string& label, const std::string& noun,
                            std::size_t limit) {
  auto fail = [&](const std::string& msg) { throw std::invalid_argument(label + ": " + msg); };
  const std::string at_most = "expected " + noun + " of at most " + limit_text(limit);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(std::string("cannot be read: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(std::string("cannot be read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) fail("cannot be read: it is a directory, not " + noun);
  if (S_ISREG(st.st_mode) && static_cast<unsigned long long>(st.st_size) > limit)
    fail("is " + std::to_string(st.st_size) + " bytes: " + at_most);
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(std::string("cannot be read: ") + std::strerror(errno));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > limit) fail("gives more than " + limit_text(limit) + ": " + at_most);
  }
  return text;
}

}  // namespace oss
