// The project's file writer; see oss/output_files.h.
#include "oss/output_files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace oss {
namespace {

// `step` says what failed (OutputError::step); `doing` starts the message.
[[noreturn]] void io_fail(const std::string& path, int err, const std::string& step,
                          const std::string& doing = "cannot write") {
  throw OutputError(path, step, err, doing + " '" + path + "': " + std::strerror(err));
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// Follows symlinks (dangling ones too: the target is created). 40 links, as
// the kernel's own limit, then ELOOP.
std::string resolve(const std::string& requested) {
  std::string path = requested;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st;
    if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
    std::vector<char> buf(PATH_MAX + 1);
    const ssize_t n = ::readlink(path.c_str(), buf.data(), PATH_MAX);
    if (n < 0) io_fail(requested, errno, "following its symlink");
    const std::string target(buf.data(), static_cast<std::size_t>(n));
    path = target.front() == '/' ? target : dir_of(path) + "/" + target;
  }
  io_fail(requested, ELOOP, "following its symlink");
}

// Writes all of `bytes` to fd, again after EINTR and after short writes:
// 0, or the errno of the write that failed.
int write_fully(int fd, std::string_view bytes) noexcept {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

void write_fd(int fd, std::string_view bytes, const std::string& path) {
  if (const int err = write_fully(fd, bytes)) io_fail(path, err, "writing");
}

enum class Kind { replace, direct };

struct Entry {
  std::string requested;  // as given (for messages)
  std::string path;       // after following symlinks
  std::string_view bytes;
  Kind kind = Kind::replace;
  bool existed = false;  // a file stood at path (kept under backup while committing)
  std::string temp, backup;
  bool renamed = false;
};

// The mode a new file gets from open(2): 0666 less the umask.
mode_t new_file_mode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

void write_temp(Entry& e) {
  struct stat st;
  mode_t mode = new_file_mode();
  if (::stat(e.path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) mode = st.st_mode & 07777;
  std::string name = e.path + ".tmpXXXXXX";
  const int fd = ::mkstemp(name.data());
  if (fd < 0) io_fail(e.requested, errno, "creating a temporary file in '" + dir_of(e.path) + "'");
  e.temp = name;
  try {
    write_fd(fd, e.bytes, e.requested);
    if (::fchmod(fd, mode) != 0) io_fail(e.requested, errno, "setting the file's mode");
    if (::fsync(fd) != 0) io_fail(e.requested, errno, "flushing to disk");
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) io_fail(e.requested, errno, "closing");
}

constexpr const char* kBackup = "keeping the earlier file under a backup name";

// Keeps the file at e.path under a backup name: a hard link, so the path
// itself is never missing; where the file system has none, a copy.
void keep_backup(Entry& e) {
  struct stat st;
  if (::lstat(e.path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    io_fail(e.requested, errno, "looking at the earlier file");
  }
  if (!S_ISREG(st.st_mode)) return;  // a directory: the rename fails and says so
  e.backup = e.path + ".bak" + std::to_string(::getpid());
  ::unlink(e.backup.c_str());  // a stale one of a dead run with this pid
  if (::link(e.path.c_str(), e.backup.c_str()) == 0) {
    e.existed = true;
    return;
  }
  // No hard links here: copy the old bytes.
  const int in = ::open(e.path.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) io_fail(e.requested, errno, kBackup, "cannot back up");
  std::string old;
  char buf[65536];
  ssize_t n;
  while ((n = ::read(in, buf, sizeof buf)) > 0) old.append(buf, static_cast<std::size_t>(n));
  const int read_err = errno;
  ::close(in);
  if (n < 0) io_fail(e.requested, read_err, kBackup, "cannot back up");
  const int out = ::open(e.backup.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, st.st_mode & 07777);
  if (out < 0) io_fail(e.requested, errno, kBackup, "cannot back up");
  try {
    write_fd(out, old, e.backup);
  } catch (...) {
    ::close(out);
    ::unlink(e.backup.c_str());
    throw;
  }
  ::close(out);
  e.existed = true;
}

// Exclusive flocks on the folders of the set, taken in sorted order (no
// deadlock between runs) and released when this object goes.
struct FolderLocks {
  std::vector<int> fds;
  explicit FolderLocks(std::vector<std::string> dirs) {
    std::sort(dirs.begin(), dirs.end());
    dirs.erase(std::unique(dirs.begin(), dirs.end()), dirs.end());
    for (const auto& d : dirs) {
      const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (fd < 0) continue;  // an unreadable (write-only) folder: the renames go unlocked
      while (::flock(fd, LOCK_EX) != 0 && errno == EINTR) {
      }
      fds.push_back(fd);
    }
  }
  ~FolderLocks() {
    for (int fd : fds) ::close(fd);  // closing releases the flock
  }
  FolderLocks(const FolderLocks&) = delete;
  FolderLocks& operator=(const FolderLocks&) = delete;
};

}  // namespace

void write_all(int fd, std::string_view bytes, const std::string& what) {
  if (const int err = write_fully(fd, bytes))
    throw OutputError(what, "writing", err, "cannot write to " + what + ": " + std::strerror(err));
}

void write_file_set(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<Entry> set(files.size());
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < files.size(); ++i) {
    Entry& e = set[i];
    e.requested = files[i].first;
    e.bytes = files[i].second;
    e.path = resolve(e.requested);
    struct stat st;
    if (::stat(e.path.c_str(), &st) == 0) {
      if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))
        e.kind = Kind::direct;
      else if (S_ISBLK(st.st_mode) || S_ISSOCK(st.st_mode)) {
        const std::string kind = S_ISBLK(st.st_mode) ? "it is a block device" : "it is a socket";
        throw OutputError(
            e.requested, kind, 0,
            "cannot write '" + e.requested + "': " + kind + ": expected a regular file, a character device or a FIFO");
      }
    }
    dirs.push_back(dir_of(e.path));
  }
  auto clean = [&] {
    for (auto& e : set) {  // each name once: another run may reuse it later
      if (!e.temp.empty() && !e.renamed) ::unlink(e.temp.c_str());
      if (!e.backup.empty()) ::unlink(e.backup.c_str());
      e.temp.clear();
      e.backup.clear();
    }
  };
  // Restores the earlier files of those already renamed (or removes the new
  // ones where there was none), then cleans.
  auto roll_back = [&] {
    for (auto& e : set) {
      if (!e.renamed) continue;
      if (e.existed) {
        if (::rename(e.backup.c_str(), e.path.c_str()) == 0) e.backup.clear();
      } else {
        ::unlink(e.path.c_str());
      }
    }
    clean();
  };
  try {
    for (auto& e : set)
      if (e.kind == Kind::replace) write_temp(e);
    FolderLocks locks(dirs);
    try {
      for (auto& e : set)
        if (e.kind == Kind::replace) keep_backup(e);
      for (auto& e : set) {
        if (e.kind != Kind::replace) continue;
        if (::rename(e.temp.c_str(), e.path.c_str()) != 0)
          io_fail(e.requested, errno, "renaming the temporary file over it");
        e.renamed = true;
      }
      for (auto& e : set) {
        if (e.kind != Kind::direct) continue;
        const int fd = ::open(e.path.c_str(), O_WRONLY | O_CLOEXEC);
        if (fd < 0) io_fail(e.requested, errno, "opening");
        try {
          write_fd(fd, e.bytes, e.requested);
        } catch (...) {
          ::close(fd);
          throw;
        }
        if (::close(fd) != 0) io_fail(e.requested, errno, "closing");
      }
    } catch (...) {
      roll_back();
      throw;
    }
  } catch (...) {
    clean();
    throw;
  }
  clean();  // the backups
  // The renames themselves on disk: best effort (some file systems refuse
  // fsync on a folder).
  for (const auto& d : dirs) {
    const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) continue;
    ::fsync(fd);
    ::close(fd);
  }
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  write_file_set({{path, std::string(bytes)}});
}

}  // namespace oss
