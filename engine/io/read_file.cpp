// Internal to engine/io: reading a whole file into memory with one read(2). The readers then work
// on bytes in memory, which is both the fastest way to parse and what lets the same code serve
// read_mesh_bytes (fuzzers, servers holding uploads in memory). The buffer is an anonymous
// mapping advised for huge pages, not a std::string: zero-filling a string first and faulting it
// in 4 KiB pages costs several times the read itself on large files. The file itself is not
// mmap'ed, because a file truncated by another process while mapped would kill us with SIGBUS.
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/io/io_detail.hpp"
#include "lode/error.hpp"

namespace lode::io::detail {

namespace {

[[noreturn]] void fail_io(const std::filesystem::path& path, const std::string& what) {
  throw IoError("cannot read " + path.string() + ": " + what);
}

// Closes the descriptor on every path out, exceptions included.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

void advise_huge_pages(void* p, std::size_t bytes) noexcept {
#ifdef MADV_HUGEPAGE
  // madvise needs page-aligned bounds; shrink the range to whole pages inside the buffer.
  constexpr std::uintptr_t page = 4096;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

FileBytes::FileBytes(FileBytes&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      mapped_(std::exchange(other.mapped_, 0)) {}

FileBytes& FileBytes::operator=(FileBytes&& other) noexcept {
  if (this != &other) {
    if (mapped_ != 0) ::munmap(data_, mapped_);
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, 0);
  }
  return *this;
}

FileBytes::~FileBytes() {
  if (mapped_ != 0) ::munmap(data_, mapped_);
}

FileBytes read_file_bytes(const std::filesystem::path& path) {
  Descriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) fail_io(path, std::strerror(errno));
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) fail_io(path, std::strerror(errno));
  if (S_ISDIR(info.st_mode)) fail_io(path, "is a directory");
  // Only regular files have a size to trust; a FIFO or device could feed bytes forever.
  if (!S_ISREG(info.st_mode)) fail_io(path, "not a regular file");

  FileBytes bytes;
  const auto size = static_cast<std::size_t>(info.st_size);
  if (size == 0) return bytes;
  void* map = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (map == MAP_FAILED) fail_io(path, std::string("cannot allocate memory for the file: ") + std::strerror(errno));
  bytes.data_ = static_cast<char*>(map);
  bytes.mapped_ = size;
  if (size >= (std::size_t{4} << 20)) advise_huge_pages(map, size);

  std::size_t done = 0;
  while (done < size) {
    // 64 MB at a time, the read's cancel flag polled between them (a 10M-face text file is
    // about 1 GB: seconds from a slow disk).
    if (done > 0) poll_cancel(path.string(), "byte", done);
    const ssize_t got = ::read(file.fd, bytes.data_ + done, std::min<std::size_t>(size - done, std::size_t{64} << 20));
    if (got < 0) {
      if (errno == EINTR) continue;
      fail_io(path, std::strerror(errno));
    }
    if (got == 0) break;  // the file shrank while we read it: keep what is there
    done += static_cast<std::size_t>(got);
  }
  bytes.size_ = done;
  return bytes;
}

}  // namespace lode::io::detail
