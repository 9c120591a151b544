// Atomic file output: a writer builds its bytes in memory and hands them here, or streams them in
// pieces (AtomicFileWriter, for the large binary meshes). The bytes go to
// `<target>.tmp.<pid>.<n>` beside the target (same directory, hence the same file system, so the
// rename is atomic), are fsync'ed, and the temporary is renamed over the target. A reader of the
// target sees the old file or the new one, never a partial one; on failure the temporary is
// removed and the target is untouched.
//
// A process killed mid-write (SIGKILL, power cut) cannot remove its temporary, so the next writer
// of the same target removes the ones whose owner is gone: while a temporary is being written its
// writer holds an exclusive flock on it (released by the kernel however the process ends), and a
// temporary is stale only when the pid in its name is not a live process and no one holds its
// lock. The pid test covers the moment between creating the file and locking it; the lock covers
// a pid reused by another process and a writer on another host sharing the directory.
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::io {

namespace {

[[noreturn]] void fail_write(const std::filesystem::path& path, const std::string& what) {
  throw IoError("cannot write " + path.string() + ": " + what);
}

// Best effort: makes the rename itself durable. Failure here does not undo a completed write.
void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// `name` is "<file>.tmp.<pid>.<n>"; the pid, or 0 when the name is not of that form.
pid_t temporary_owner(std::string_view name, std::string_view file) {
  const std::string_view tag = ".tmp.";
  if (name.size() <= file.size() + tag.size() || name.substr(0, file.size()) != file ||
      name.substr(file.size(), tag.size()) != tag)
    return 0;
  const std::string_view rest = name.substr(file.size() + tag.size());
  const std::size_t dot = rest.find('.');
  if (dot == 0 || dot == std::string_view::npos || dot + 1 == rest.size() || dot > 9) return 0;
  auto digits = [](std::string_view t) { return t.find_first_not_of("0123456789") == std::string_view::npos; };
  if (!digits(rest.substr(0, dot)) || !digits(rest.substr(dot + 1))) return 0;
  return static_cast<pid_t>(std::stol(std::string(rest.substr(0, dot))));
}

// Removes the temporaries of `path` left by writers that died before commit. Best effort: a
// temporary it cannot judge or remove stays, and nothing here fails the write.
void remove_stale_temporaries(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.parent_path();
  const std::string file = path.filename().string();
  DIR* d = ::opendir(dir.empty() ? "." : dir.c_str());
  if (!d) return;
  const int dfd = ::dirfd(d);
  while (const dirent* e = ::readdir(d)) {
    const pid_t owner = temporary_owner(e->d_name, file);
    // Our own pid: another thread of this process may be between creating and locking it.
    if (owner <= 0 || owner == ::getpid()) continue;
    if (::kill(owner, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to signal): keep
    const int fd = ::openat(dfd, e->d_name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) continue;
    // Unlinked only while it still names the file we locked (another cleaner may have removed
    // it, and a new writer with the reused pid created a fresh one, since we opened it).
    struct stat locked {}, named {};
    if (::fstat(fd, &locked) == 0 && S_ISREG(locked.st_mode) && ::flock(fd, LOCK_EX | LOCK_NB) == 0 &&
        ::fstatat(dfd, e->d_name, &named, AT_SYMLINK_NOFOLLOW) == 0 && named.st_ino == locked.st_ino &&
        named.st_dev == locked.st_dev)
      ::unlinkat(dfd, e->d_name, 0);
    ::close(fd);
  }
  ::closedir(d);
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(const std::filesystem::path& path) : path_(path) {
  if (path.empty()) throw IoError("cannot write an empty path");
  if (!path.has_filename()) fail_write(path, "not a file name");

  // O_EXCL plus a retry counter gives a unique temporary without any process-wide state, even
  // when several threads write the same target at once.
  const std::string base = path.string() + ".tmp." + std::to_string(::getpid()) + ".";
  for (int attempt = 0; attempt < 1000 && fd_ < 0; ++attempt) {
    temp_ = base + std::to_string(attempt);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) fail_write(path, std::strerror(errno));
  }
  if (fd_ < 0) fail_write(path, "no free temporary file name");
  // Held until the temporary is renamed or removed: it marks the temporary as in use. (A file
  // system without flock leaves stale temporaries in place rather than risk a live one.)
  ::flock(fd_, LOCK_EX | LOCK_NB);
  remove_stale_temporaries(path);

  // Replacing a file keeps its permissions (the temporary got the umask default).
  struct stat existing {};
  if (::stat(path.c_str(), &existing) == 0 && S_ISREG(existing.st_mode)) {
    ::fchmod(fd_, existing.st_mode & 07777);
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(temp_.c_str());
}

void AtomicFileWriter::abandon(int error) {
  ::close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  fail_write(path_, std::strerror(error));
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (fd_ < 0) fail_write(path_, "written after it was committed");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t put = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (put < 0) {
      if (errno == EINTR) continue;
      abandon(errno);
    }
    done += static_cast<std::size_t>(put);
  }
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) fail_write(path_, "committed twice");
  if (::fsync(fd_) != 0) abandon(errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp_.c_str());
    fail_write(path_, std::strerror(error));
  }
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp_.c_str());
    fail_write(path_, std::strerror(error));
  }
  sync_directory(path_.parent_path());
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFileWriter out(path);
  out.write(bytes);
  out.commit();
}

void ensure_not_same_file(const std::filesystem::path& output, const std::filesystem::path& input) {
  auto refuse = [&] {
    throw InvalidInput("output " + output.string() + " is the same file as input " + input.string() +
                       "; refusing to overwrite an input");
  };
  std::error_code error;
  const auto out_canonical = std::filesystem::weakly_canonical(output, error);
  std::error_code error_in;
  const auto in_canonical = std::filesystem::weakly_canonical(input, error_in);
  if (!error && !error_in && out_canonical == in_canonical) refuse();
  // Hard links (and paths canonicalisation cannot resolve) share a device and inode.
  std::error_code error_eq;
  if (std::filesystem::equivalent(output, input, error_eq) && !error_eq) refuse();
}

}  // namespace lode::io
