// The real samples of ../shared/data/real belong to other projects: the tests read them where
// they are and the project must hold no copy of them, whole or in part. This test looks at every
// tracked file of the source tree (git ls-files; the whole tree minus build output when git is
// not there) and fails on one that is byte-identical to a real file or shares a run of more than
// 1 KiB with one.
//
// Method: a run longer than 1024 bytes of a real file covers at least one whole 512-byte block
// aligned at a multiple of 512 in that file (its first aligned offset is at most 511 bytes in).
// So only the aligned blocks of the real files are hashed; a rolling (Rabin-Karp) hash slides a
// 512-byte window over each tracked file, and a hit is checked byte for byte and extended both
// ways to the run's full length.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kBlock = 512;
constexpr std::size_t kMaxRun = 1024;  // the longest shared run allowed
constexpr uint64_t kBase = 1099511628211ull;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

uint64_t block_hash(const unsigned char* p) {
  uint64_t h = 0;
  for (std::size_t i = 0; i < kBlock; ++i) h = h * kBase + p[i];
  return h;
}

struct RealFile {
  fs::path path;
  std::string bytes;
};

// The tracked files, relative to the source root. git ls-files when the tree is a clone (what
// CI has); otherwise every file outside build output, .git and node_modules.
std::vector<fs::path> tracked_files(const fs::path& root) {
  std::vector<fs::path> files;
  const std::string cmd = "git -C '" + root.string() + "' ls-files -z 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::string out;
  if (pipe) {
    char buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, pipe.get())) > 0) out.append(buf, n);
  }
  std::size_t at = 0;
  while (at < out.size()) {
    const std::size_t end = out.find('\0', at);
    files.emplace_back(out.substr(at, end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  if (!files.empty()) return files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name == ".git" || name == "node_modules" || name.rfind("build", 0) == 0)) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(fs::relative(it->path(), root));
  }
  return files;
}

struct Finding {
  std::string what;
};

// The longest run of `a` (a tracked file) also found in a real file, through the aligned blocks.
class RealIndex {
 public:
  explicit RealIndex(const std::vector<RealFile>& real) : real_(real) {
    for (std::size_t f = 0; f < real_.size(); ++f) {
      const auto* p = reinterpret_cast<const unsigned char*>(real_[f].bytes.data());
      for (std::size_t off = 0; off + kBlock <= real_[f].bytes.size(); off += kBlock)
        blocks_.emplace(block_hash(p + off), Where{f, off});
    }
  }

  // The first run longer than kMaxRun bytes that `bytes` shares with a real file, if any.
  bool longest_over_limit(const std::string& bytes, std::string& what) const {
    if (bytes.size() <= kMaxRun) return false;
    const auto* a = reinterpret_cast<const unsigned char*>(bytes.data());
    uint64_t top = 1;  // kBase^(kBlock-1), to take the leaving byte out of the hash
    for (std::size_t i = 1; i < kBlock; ++i) top *= kBase;
    uint64_t h = block_hash(a);
    for (std::size_t i = 0;; ++i) {
      auto [lo, hi] = blocks_.equal_range(h);
      for (auto it = lo; it != hi; ++it) {
        const RealFile& r = real_[it->second.file];
        const auto* b = reinterpret_cast<const unsigned char*>(r.bytes.data());
        const std::size_t j = it->second.offset;
        if (std::memcmp(a + i, b + j, kBlock) != 0) continue;
        std::size_t back = 0, fwd = kBlock;
        while (back < i && back < j && a[i - back - 1] == b[j - back - 1]) ++back;
        while (i + fwd < bytes.size() && j + fwd < r.bytes.size() && a[i + fwd] == b[j + fwd]) ++fwd;
        if (back + fwd > kMaxRun) {
          std::ostringstream s;
          s << (back + fwd) << " bytes at offset " << (i - back) << " equal to " << r.path.string() << " from offset "
            << (j - back);
          what = s.str();
          return true;
        }
      }
      if (i + kBlock >= bytes.size()) return false;
      h = (h - a[i] * top) * kBase + a[i + kBlock];
    }
  }

 private:
  struct Where {
    std::size_t file, offset;
  };
  const std::vector<RealFile>& real_;
  std::unordered_multimap<uint64_t, Where> blocks_;
};

std::vector<RealFile> real_files() {
  std::vector<RealFile> real;
  for (const auto& e : fs::recursive_directory_iterator(lode::test::real_dir()))
    if (e.is_regular_file()) real.push_back({e.path(), read_all(e.path())});
  return real;
}

// Whole-file identity and shared runs over 1 KiB, for the files listed (relative to root).
std::vector<std::string> copies_in(const fs::path& root, const std::vector<fs::path>& files,
                                   const std::vector<RealFile>& real) {
  const RealIndex index(real);
  std::vector<std::string> found;
  for (const fs::path& rel : files) {
    const fs::path p = root / rel;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;  // deleted in the work tree, or a submodule
    const std::string bytes = read_all(p);
    for (const RealFile& r : real)
      if (!bytes.empty() && bytes == r.bytes) found.push_back(rel.string() + ": identical to " + r.path.string());
    std::string what;
    if (index.longest_over_limit(bytes, what)) found.push_back(rel.string() + ": " + what);
  }
  return found;
}

TEST(NoCopies, NoTrackedFileHoldsARealSampleOrMoreThan1KiBOfOne) {
  const fs::path root = LODE_SOURCE_DIR;
  ASSERT_TRUE(fs::is_directory(lode::test::real_dir())) << "no real samples at " << lode::test::real_dir().string();
  const std::vector<RealFile> real = real_files();
  ASSERT_GE(real.size(), 10u) << "the real samples under " << lode::test::real_dir().string() << " look incomplete";
  const std::vector<fs::path> files = tracked_files(root);
  ASSERT_GE(files.size(), 100u) << "could not list the project's files under " << root.string();
  const std::vector<std::string> found = copies_in(root, files, real);
  for (const std::string& f : found) ADD_FAILURE() << f;
  EXPECT_TRUE(found.empty()) << found.size() << " tracked files hold real samples or parts of them";
}

// The detector itself: a file holding 1,025 bytes of a real sample is found, at any alignment,
// a file holding 1,024 is not, nor is a file of the same bytes shifted by one value; a whole copy
// of a small sample (under the run limit) is found as identical.
TEST(NoCopies, DetectorFindsRunsJustOverTheLimitAtAnyOffset) {
  const std::vector<RealFile> real = real_files();
  const RealFile* big = nullptr;
  const RealFile* small = nullptr;
  for (const RealFile& r : real) {
    if (r.bytes.size() > 8 * kBlock && (!big || r.bytes.size() < big->bytes.size())) big = &r;
    if (!r.bytes.empty() && r.bytes.size() <= kMaxRun) small = &r;
  }
  ASSERT_NE(big, nullptr);
  ASSERT_NE(small, nullptr);
  lode::test::TempDir tmp;
  std::vector<fs::path> names;
  auto put = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(tmp / name, std::ios::binary) << bytes;
    names.emplace_back(name);
  };
  for (std::size_t start : {std::size_t{0}, std::size_t{1}, std::size_t{511}, std::size_t{700}, std::size_t{1537}})
    put("over_" + std::to_string(start), "prefix " + big->bytes.substr(start, kMaxRun + 1) + " suffix");
  // Framed by bytes that differ from the sample's own neighbours, so the run is exactly 1,024.
  for (std::size_t start : {std::size_t{0}, std::size_t{300}}) {
    const char before = static_cast<char>(start > 0 ? big->bytes[start - 1] + 1 : 'x');
    const char after = static_cast<char>(big->bytes[start + kMaxRun] + 1);
    put("at_limit_" + std::to_string(start), before + big->bytes.substr(start, kMaxRun) + after);
  }
  std::string shifted = big->bytes.substr(0, 4 * kBlock);
  for (char& c : shifted) c = static_cast<char>(c + 1);
  put("shifted", shifted);
  put("small_copy", small->bytes);
  const std::vector<std::string> found = copies_in(tmp.path(), names, real);
  auto flagged = [&](const std::string& name) {
    for (const std::string& f : found)
      if (f.rfind(name + ":", 0) == 0) return true;
    return false;
  };
  for (std::size_t start : {0, 1, 511, 700, 1537}) EXPECT_TRUE(flagged("over_" + std::to_string(start))) << start;
  EXPECT_FALSE(flagged("at_limit_0"));
  EXPECT_FALSE(flagged("at_limit_300"));
  EXPECT_FALSE(flagged("shifted"));
  EXPECT_TRUE(flagged("small_copy")) << small->path.string();
}

}  // namespace
