// Atomic file output: a writer builds its bytes in memory and hands them here, or streams them in
// pieces (AtomicFileWriter, for the large binary meshes). The bytes go to
// `<target>.tmp.<pid>.<n>` beside the target (same directory, hence the same file system, so the
// rename is atomic), are fsync'ed, and the temporary is renamed over the target. A reader of the
// target sees the old file or the new one, never a partial one; on failure the temporary is
// removed and the target is untouched.
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include <fcntl.h>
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
