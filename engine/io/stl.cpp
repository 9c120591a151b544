// STL (3D Systems stereolithography), ASCII and binary. STL stores a triangle soup of float32
// corners; the reader welds them exactly: corners with bit-identical float positions become one
// vertex, numbered in order of first appearance (so the result is deterministic). Detection: a
// file is binary when 84 + 50 * (the count at byte 80) equals its size, whatever its first bytes
// (many binary files begin with "solid"); otherwise it is ASCII when it starts with "solid"
// followed by facet records.
//
// STL is float32. At mine coordinates (X = 500000, Y = 7000000) float32 resolves only about
// 0.03 m and 0.5 m, so writing a mesh to STL loses precision; prefer PLY, OBJ or OFF there.
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "engine/io/io_detail.hpp"
#include "engine/io/text_scanner.hpp"

namespace lode::io::detail {

namespace {

constexpr std::size_t header_bytes = 84;  // 80-byte free header + uint32 triangle count
constexpr std::size_t facet_bytes = 50;   // normal, 3 corners (12 float32) + uint16 attribute

// Open-addressing hash table from a corner's float bit pattern to its vertex id. It grows by
// doubling at half load, so lookups stay one or two probes; keys live in the slots so a probe
// touches one cache line.
class Welder {
 public:
  explicit Welder(std::size_t expected_vertices) {
    std::size_t capacity = 1024;
    while (capacity < 2 * expected_vertices) capacity *= 2;
    reserve_big(slots_, capacity);
    slots_.resize(capacity);
    mask_ = capacity - 1;
  }

  // Starts loading the slot where (x, y, z) is looked for. The table is far larger than the
  // caches and hashing scatters neighbouring corners, so without this every lookup waits for
  // memory; issued a few facets ahead, the loads overlap.
  void prefetch(float x, float y, float z) const noexcept {
    const Key key{std::bit_cast<uint32_t>(x), std::bit_cast<uint32_t>(y), std::bit_cast<uint32_t>(z)};
    __builtin_prefetch(&slots_[hash(key) & mask_]);
  }

  // The id of the vertex at (x, y, z), adding it to `mesh` on first sight.
  uint32_t vertex(float x, float y, float z, Mesh& mesh) {
    const Key key{std::bit_cast<uint32_t>(x), std::bit_cast<uint32_t>(y), std::bit_cast<uint32_t>(z)};
    std::size_t i = hash(key) & mask_;
    for (;;) {
      Slot& slot = slots_[i];
      if (slot.id == empty) break;
      if (slot.key == key) return slot.id;
      i = (i + 1) & mask_;
    }
    const auto id = static_cast<uint32_t>(mesh.x.size());
    slots_[i] = Slot{key, id};
    mesh.add_vertex(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z));
    if (2 * mesh.x.size() > slots_.size()) grow();
    return id;
  }

 private:
  struct Key {
    uint32_t x = 0, y = 0, z = 0;
    friend bool operator==(const Key&, const Key&) = default;
  };
  static constexpr uint32_t empty = UINT32_MAX;
  struct Slot {
    Key key;
    uint32_t id = empty;
  };

  static std::size_t hash(const Key& k) noexcept {
    // Coordinates on grids share most of their bits, so mix thoroughly (murmur3's finaliser).
    uint64_t h = (uint64_t{k.x} << 32 | k.y) * 0x9E3779B97F4A7C15ull ^ (uint64_t{k.z} * 0xC2B2AE3D27D4EB4Full);
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return static_cast<std::size_t>(h);
  }

  void grow() {
    std::vector<Slot> old;
    reserve_big(old, slots_.size() * 2);
    old.resize(slots_.size() * 2);
    old.swap(slots_);
    mask_ = slots_.size() - 1;
    for (const Slot& slot : old) {
      if (slot.id == empty) continue;
      std::size_t i = hash(slot.key) & mask_;
      while (slots_[i].id != empty) i = (i + 1) & mask_;
      slots_[i] = slot;
    }
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

Mesh read_binary(std::string_view bytes, const std::string& name) {
  const auto count = load_le<uint32_t>(bytes.data() + 80);
  // Vertex ids are uint32; a soup this large could exceed them (such a file is over 70 GB).
  if (count > (UINT32_MAX - 1) / 3) fail_byte(name, 80, "more triangles than Lode's 32-bit vertex ids can weld");
  Mesh mesh;
  reserve_big(mesh.tri, 3 * std::size_t{count});
  // Closed meshes have about half as many vertices as triangles, open ones a little more.
  const std::size_t expected = count / 2 + count / 16 + 16;
  Welder welder(count / 2 + 16);
  reserve_big(mesh.x, expected);
  reserve_big(mesh.y, expected);
  reserve_big(mesh.z, expected);
  constexpr uint32_t ahead = 8;  // facets between a prefetch and its use
  const char* facet = bytes.data() + header_bytes;
  for (uint32_t f = 0; f < count; ++f, facet += facet_bytes) {
    if ((f & 0xFFFF) == 0xFFFF) [[unlikely]] poll_cancel(name, "facet", f + 1);
    if (f + ahead < count) {
      const char* later = facet + ahead * facet_bytes + 12;
      for (int k = 0; k < 3; ++k, later += 12) {
        welder.prefetch(load_le<float>(later), load_le<float>(later + 4), load_le<float>(later + 8));
      }
    }
    for (int k = 0; k < 3; ++k) {
      const char* corner = facet + 12 + 12 * k;
      const auto x = load_le<float>(corner);
      const auto y = load_le<float>(corner + 4);
      const auto z = load_le<float>(corner + 8);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        fail_byte(name, static_cast<std::size_t>(corner - bytes.data()),
                  "non-finite corner in facet " + std::to_string(f));
      }
      mesh.tri.push_back(welder.vertex(x, y, z, mesh));
    }
  }
  return mesh;
}

// Whether the text starts with "solid" and the first record after that line is a facet (or the
// solid's end), which a binary header that happens to begin with "solid" does not have.
bool looks_ascii(std::string_view bytes, const std::string& name) {
  TextScanner in(bytes, name);
  if (!in.next_content_line('\0') || !iequals(in.word(), "solid")) return false;
  in.next_line();
  const std::string_view next = in.token();
  return iequals(next, "facet") || iequals(next, "endsolid");
}

Mesh read_ascii(std::string_view bytes, const std::string& name) {
  TextScanner in(bytes, name);
  Mesh mesh;
  Welder welder(bytes.size() / 400 + 16);  // an ASCII facet takes ~250 bytes
  auto expect = [&](const char* keyword) {
    const std::string_view t = in.token();
    if (!iequals(t, keyword)) {
      in.fail(std::string("expected '") + keyword + "', found " + (t.empty() ? std::string("the end of the file") : quote(t)));
    }
  };
  uint32_t corners[3];
  bool in_solid = false;
  for (;;) {
    const std::string_view key = in.token();
    if (key.empty()) break;
    if (!in_solid) {
      if (!iequals(key, "solid")) in.fail("expected 'solid', found " + quote(key));
      in.next_line();  // the solid's name
      in_solid = true;
      continue;
    }
    if (iequals(key, "endsolid")) {
      in.next_line();
      in_solid = false;
      continue;
    }
    if (!iequals(key, "facet")) in.fail("expected 'facet' or 'endsolid', found " + quote(key));
    in.next_line();  // the normal: recomputed by whoever needs it, so not checked
    expect("outer");
    expect("loop");
    int n = 0;
    for (;;) {
      const std::string_view t = in.token();
      if (iequals(t, "endloop")) break;
      if (!iequals(t, "vertex")) {
        in.fail("expected 'vertex' or 'endloop', found " + (t.empty() ? std::string("the end of the file") : quote(t)));
      }
      const float x = in.number_f32("x coordinate");
      const float y = in.number_f32("y coordinate");
      const float z = in.number_f32("z coordinate");
      if (mesh.x.size() >= UINT32_MAX - 1) in.fail("more than 2^32-2 vertices");
      const uint32_t id = welder.vertex(x, y, z, mesh);
      // Some exporters write polygons; fan-triangulate like the other formats.
      if (n < 3) {
        corners[n] = id;
      } else {
        corners[1] = corners[2];
        corners[2] = id;
      }
      if (++n >= 3) mesh.add_face(corners[0], corners[1], corners[2]);
    }
    if (n < 3) in.fail("facet with " + std::to_string(n) + " vertices (needs 3)");
    expect("endfacet");
  }
  if (in_solid) in.fail("the file ends before 'endsolid'");
  return mesh;
}

// The unit normal of face f, computed in double from world coordinates and only then rounded.
std::array<float, 3> unit_normal(const Mesh& mesh, std::size_t f) {
  const uint32_t a = mesh.tri[3 * f], b = mesh.tri[3 * f + 1], c = mesh.tri[3 * f + 2];
  const double ux = mesh.x[b] - mesh.x[a], uy = mesh.y[b] - mesh.y[a], uz = mesh.z[b] - mesh.z[a];
  const double vx = mesh.x[c] - mesh.x[a], vy = mesh.y[c] - mesh.y[a], vz = mesh.z[c] - mesh.z[a];
  double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double length = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (length > 0 && std::isfinite(length)) {
    nx /= length;
    ny /= length;
    nz /= length;
  } else {
    nx = ny = nz = 0;  // degenerate face: STL readers accept a zero normal
  }
  return {static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz)};
}

}  // namespace

Mesh read_stl_mesh(std::string_view bytes, const std::string& name) {
  if (bytes.size() >= header_bytes) {
    const uint64_t count = load_le<uint32_t>(bytes.data() + 80);
    if (header_bytes + facet_bytes * count == bytes.size()) return read_binary(bytes, name);
  }
  if (looks_ascii(bytes, name)) return read_ascii(bytes, name);
  if (bytes.size() < header_bytes) {
    fail_byte(name, bytes.size(), "not an ASCII STL and too short for a binary STL (" + std::to_string(bytes.size()) +
                                      " bytes, the binary header alone is 84)");
  }
  const uint64_t count = load_le<uint32_t>(bytes.data() + 80);
  fail_byte(name, 80,
            "binary STL header says " + std::to_string(count) + " triangles, which take " +
                std::to_string(header_bytes + facet_bytes * count) + " bytes, but the file has " +
                std::to_string(bytes.size()) + " bytes (and it is not an ASCII STL)");
}

void write_stl_mesh(const Mesh& mesh, bool binary, const std::string& name, AtomicFileWriter& file) {
  const std::size_t faces = mesh.num_faces();
  // Check float32 range first so nothing is written with an infinite corner.
  for (std::size_t i = 0; i < mesh.x.size(); ++i) {
    if (!std::isfinite(static_cast<float>(mesh.x[i])) || !std::isfinite(static_cast<float>(mesh.y[i])) ||
        !std::isfinite(static_cast<float>(mesh.z[i]))) {
      fail_file("cannot write " + name, "vertex " + std::to_string(i) + " is beyond the float32 range of STL");
    }
  }
  std::string out;
  if (binary) {
    if (faces > UINT32_MAX) fail_file("cannot write " + name, "more than 2^32-1 triangles for binary STL");
    // The header must not begin with "solid", or some readers take the file for ASCII.
    std::string header = "binary STL written by lode";
    header.resize(80, ' ');
    out.resize(header_bytes);
    std::memcpy(out.data(), header.data(), 80);
    store_le(out.data() + 80, static_cast<uint32_t>(faces));
    file.write(out);
    // In pieces of ~1 MB (binary STL is 50 bytes a face: 50 MB for a 1M-face mesh).
    constexpr std::size_t kFacets = (std::size_t{1} << 20) / facet_bytes;
    for (std::size_t lo = 0; lo < faces; lo += kFacets) {
    const std::size_t hi = std::min(faces, lo + kFacets);
    out.resize((hi - lo) * facet_bytes);
    char* p = out.data();
    for (std::size_t f = lo; f < hi; ++f, p += facet_bytes) {
      const auto normal = unit_normal(mesh, f);
      for (int a = 0; a < 3; ++a) store_le(p + 4 * a, normal[static_cast<std::size_t>(a)]);
      for (std::size_t k = 0; k < 3; ++k) {
        const uint32_t v = mesh.tri[3 * f + k];
        store_le(p + 12 + 12 * k, static_cast<float>(mesh.x[v]));
        store_le(p + 16 + 12 * k, static_cast<float>(mesh.y[v]));
        store_le(p + 20 + 12 * k, static_cast<float>(mesh.z[v]));
      }
      store_le(p + 48, uint16_t{0});
    }
    file.write(out);
    }
    return;
  }
  out.reserve((std::size_t{1} << 20) + 512);
  out += "solid lode\n";
  for (std::size_t f = 0; f < faces; ++f) {
    if (out.size() >= (std::size_t{1} << 20)) file.write(out), out.clear();
    const auto normal = unit_normal(mesh, f);
    out += "  facet normal ";
    append_float(out, normal[0]);
    out += ' ';
    append_float(out, normal[1]);
    out += ' ';
    append_float(out, normal[2]);
    out += '\n';
    out += "    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.tri[3 * f + static_cast<std::size_t>(k)];
      out += "      vertex ";
      append_float(out, static_cast<float>(mesh.x[v]));
      out += ' ';
      append_float(out, static_cast<float>(mesh.y[v]));
      out += ' ';
      append_float(out, static_cast<float>(mesh.z[v]));
      out += '\n';
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid lode\n";
  file.write(out);
}

}  // namespace lode::io::detail
