// The mining formats of lode/io.hpp: GOCAD TSurf / PLine (.ts .pl), DXF (.dxf), Surpac string and
// DTM files (.str .dtm), GMT multi-segment text (.gmt .utm). Round trips at mine coordinates,
// the variants each reader accepts, the real samples in ../shared/data/real/ (PROVENANCE.md there), the
// new-format part of the malformed corpus in tests/data/malformed/, and mutated inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "engine/io/io_detail.hpp"
#include "engine/io/text_scanner.hpp"
#include "lode/error.hpp"
#include "support/test_support.hpp"
#include "lode/io.hpp"

namespace fs = std::filesystem;
using lode::Mesh;
using lode::Polylines;
using lode::io::Format;

namespace {

const fs::path data_dir = LODE_TEST_DATA_DIR;

class IoMiningTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("lode_io_mining_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  [[nodiscard]] fs::path path(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool same_bits(double a, double b) { return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b); }

void expect_bit_identical(const Mesh& expected, const Mesh& actual, const std::string& what = "") {
  ASSERT_EQ(expected.num_vertices(), actual.num_vertices()) << what;
  ASSERT_EQ(expected.tri, actual.tri) << what;
  for (std::size_t i = 0; i < expected.num_vertices(); ++i) {
    ASSERT_TRUE(same_bits(expected.x[i], actual.x[i]))
        << what << " x of vertex " << i << ": " << expected.x[i] << " vs " << actual.x[i];
    ASSERT_TRUE(same_bits(expected.y[i], actual.y[i])) << what << " y of vertex " << i;
    ASSERT_TRUE(same_bits(expected.z[i], actual.z[i])) << what << " z of vertex " << i;
  }
}

void expect_bit_identical(const Polylines& expected, const Polylines& actual, const std::string& what = "") {
  ASSERT_EQ(expected.start, actual.start) << what;
  ASSERT_EQ(expected.closed, actual.closed) << what;
  ASSERT_EQ(expected.num_points(), actual.num_points()) << what;
  for (std::size_t i = 0; i < expected.num_points(); ++i) {
    ASSERT_TRUE(same_bits(expected.x[i], actual.x[i]) && same_bits(expected.y[i], actual.y[i]) &&
                same_bits(expected.z[i], actual.z[i]))
        << what << " point " << i << ": (" << expected.x[i] << ", " << expected.y[i] << ", " << expected.z[i]
        << ") vs (" << actual.x[i] << ", " << actual.y[i] << ", " << actual.z[i] << ")";
  }
}

// A grid at mine coordinates with offsets that float32 cannot hold.
Mesh mine_mesh() {
  Mesh m;
  const int n = 9;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.add_vertex(500000.0 + 3.141592653589793 * i + 1e-7 * j, 7000000.0 + 2.718281828459045 * j + 1e-9 * i,
                   450.0 + 0.123456789012345 * (i * j % 7) - 1e-11 * i);
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const auto v = static_cast<uint32_t>(j * n + i);
      m.add_face(v, v + 1, v + n + 1);
      m.add_face(v, v + n + 1, v + n);
    }
  }
  return m;
}

// Values that break naive formatting, and a degenerate face.
Mesh tricky_mesh() {
  Mesh m;
  m.add_vertex(0.1, -0.0, 1.0 / 3.0);
  m.add_vertex(5e-324, -2.2250738585072014e-308, 1.7976931348623157e308);
  m.add_vertex(500000.123456789, 7000000.987654321, -1234.5678901234567);
  m.add_vertex(-1e-300, 123456789012345678.0, 2.0 / 3.0);
  m.add_vertex(1, 2, 3);
  m.add_face(0, 1, 2);
  m.add_face(2, 3, 4);
  m.add_face(4, 3, 0);
  m.add_face(1, 1, 4);
  return m;
}

// The mesh as a triangle-soup format (DXF 3DFACE) gives it back: vertices welded exactly and
// numbered in order of first appearance in the faces; unreferenced vertices dropped.
Mesh as_welded(const Mesh& m) {
  Mesh out;
  std::map<std::tuple<uint64_t, uint64_t, uint64_t>, uint32_t> ids;
  for (const uint32_t v : m.tri) {
    const auto key = std::make_tuple(std::bit_cast<uint64_t>(m.x[v]), std::bit_cast<uint64_t>(m.y[v]),
                                     std::bit_cast<uint64_t>(m.z[v]));
    auto [it, fresh] = ids.emplace(key, static_cast<uint32_t>(out.num_vertices()));
    if (fresh) out.add_vertex(m.x[v], m.y[v], m.z[v]);
    out.tri.push_back(it->second);
  }
  return out;
}

Polylines mine_lines() {
  Polylines lines;
  lines.begin_polyline(false);
  lines.add_point(500000.1, 7000000.2, 300.3);
  lines.add_point(500010.123456789, 7000001.5, -0.0);
  lines.add_point(500020.5, 7000002.5, 1e-310);
  lines.begin_polyline(true);
  lines.add_point(500100.000000001, 7000100.3, 250.0);
  lines.add_point(500101.7, 7000100.3, 250.0);
  lines.add_point(500101.7, 7000101.123456789, 249.99999999);
  lines.add_point(500100.000000001, 7000101.123456789, 250.1);
  lines.begin_polyline(true);  // a closed polyline of 2 points still reads back closed
  lines.add_point(500005.5, 7000005.5, 5.5);
  lines.add_point(500006.25, 7000006.0625, 6.0);
  lines.begin_polyline(false);
  lines.add_point(-1e-300, 123456789012345678.0, 2.0 / 3.0);
  lines.add_point(1.0 / 3.0, -7e6, 0.1);
  return lines;
}

Mesh read_text(std::string_view text, Format format, const std::string& name = "test") {
  return lode::io::read_mesh_bytes(text, format, name);
}

Polylines read_lines(std::string_view text, Format format, const std::string& name = "test") {
  return lode::io::read_polylines_bytes(text, format, name);
}

std::string message_of(auto&& f) {
  try {
    f();
  } catch (const lode::Error& e) {
    return e.what();
  }
  return "(no exception)";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Points of polyline i as tuples, for readable comparisons.
std::vector<std::tuple<double, double, double>> points(const Polylines& p, std::size_t i) {
  std::vector<std::tuple<double, double, double>> out;
  for (std::size_t k = p.start[i]; k < p.start[i + 1]; ++k) out.emplace_back(p.x[k], p.y[k], p.z[k]);
  return out;
}

// Connected components of the faces (sharing a vertex), as face counts in order of first face.
std::vector<std::size_t> component_face_counts(const Mesh& m) {
  std::vector<uint32_t> parent(m.num_vertices());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    for (int k = 1; k < 3; ++k) parent[find(m.tri[3 * f + k])] = find(m.tri[3 * f]);
  }
  std::vector<uint32_t> roots;
  std::vector<std::size_t> counts;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t r = find(m.tri[3 * f]);
    const auto it = std::find(roots.begin(), roots.end(), r);
    if (it == roots.end()) {
      roots.push_back(r);
      counts.push_back(1);
    } else {
      ++counts[static_cast<std::size_t>(it - roots.begin())];
    }
  }
  return counts;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// formats and dispatch

TEST(IoMiningFormat, ExtensionsAndWhatTheyHold) {
  EXPECT_EQ(lode::io::format_of("a/b.ts"), Format::ts);
  EXPECT_EQ(lode::io::format_of("b.PL"), Format::pl);
  EXPECT_EQ(lode::io::format_of("c.Dxf"), Format::dxf);
  EXPECT_EQ(lode::io::format_of("d.str"), Format::str);
  EXPECT_EQ(lode::io::format_of("e.DTM"), Format::dtm);
  EXPECT_EQ(lode::io::format_of("f.gmt"), Format::gmt);
  EXPECT_EQ(lode::io::format_of("g_trace.utm"), Format::gmt);
  EXPECT_THROW(lode::io::format_of("strings.txt"), lode::InvalidInput);
  const std::string m = message_of([] { lode::io::format_of("model.xyz"); });
  EXPECT_TRUE(contains(m, "model.xyz") && contains(m, ".dxf") && contains(m, ".utm")) << m;

  for (const Format f : {Format::obj, Format::ply, Format::stl, Format::off, Format::ts, Format::dxf, Format::dtm}) {
    EXPECT_TRUE(lode::io::holds_meshes(f));
  }
  for (const Format f : {Format::csv, Format::pl, Format::str, Format::gmt}) EXPECT_FALSE(lode::io::holds_meshes(f));
  for (const Format f : {Format::obj, Format::csv, Format::pl, Format::dxf, Format::str, Format::gmt}) {
    EXPECT_TRUE(lode::io::holds_polylines(f));
  }
  for (const Format f : {Format::ply, Format::stl, Format::off, Format::ts, Format::dtm}) {
    EXPECT_FALSE(lode::io::holds_polylines(f));
  }
}

TEST_F(IoMiningTest, PolylineFilesReadAsMeshesSayTheyHoldPolylines) {
  const Polylines lines = mine_lines();
  for (const char* name : {"l.pl", "l.str", "l.gmt", "l.utm", "l.dxf"}) {
    lode::io::write_polylines(lines, path(name));
    const std::string m = message_of([&] { (void)lode::io::read_mesh(path(name)); });
    EXPECT_TRUE(contains(m, path(name).string()) && contains(m, "polylines")) << m;
    EXPECT_THROW((void)lode::io::read_mesh(path(name)), lode::InvalidInput);
  }
  const Mesh mesh = mine_mesh();
  for (const char* name : {"m.ts", "m.dtm", "m.dxf"}) {
    lode::io::write_mesh(mesh, path(name));
    const std::string m = message_of([&] { (void)lode::io::read_polylines(path(name)); });
    EXPECT_TRUE(contains(m, path(name).string()) && contains(m, "mesh")) << m;
  }
  // Writers refuse the wrong kind, naming the file, and write nothing.
  for (const char* name : {"x.pl", "x.str", "x.gmt", "x.utm"}) {
    EXPECT_THROW(lode::io::write_mesh(mesh, path(name)), lode::InvalidInput) << name;
    EXPECT_FALSE(fs::exists(path(name)));
  }
  for (const char* name : {"x.ts", "x.dtm"}) {
    EXPECT_THROW(lode::io::write_polylines(lines, path(name)), lode::InvalidInput) << name;
    EXPECT_FALSE(fs::exists(path(name)));
  }
  // A DTM cannot be read from bytes alone: it needs its string file.
  EXPECT_THROW(read_text("x.str,\nOBJECT, 1,\nTRISOLATION, 1\n1, 1, 2, 3\nEND\n", Format::dtm), lode::InvalidInput);
}

// ---------------------------------------------------------------------------------------------
// round trips: text formats print shortest round-trip doubles, so everything is bit-exact

TEST_F(IoMiningTest, MeshRoundTripsAreBitExact) {
  for (const Mesh& m : {mine_mesh(), tricky_mesh()}) {
    ASSERT_NE(static_cast<double>(static_cast<float>(m.x[2])), m.x[2]);
    // GOCAD and Surpac keep vertex ids and order (unreferenced vertices included).
    for (const char* name : {"m.ts", "m.dtm"}) {
      lode::io::write_mesh(m, path(name));
      expect_bit_identical(m, lode::io::read_mesh(path(name)), name);
    }
    EXPECT_TRUE(fs::exists(path("m.str")));  // the DTM's points
    // DXF is a soup of 3DFACEs: the same triangles, vertices welded in order of appearance.
    lode::io::write_mesh(m, path("m.dxf"));
    expect_bit_identical(as_welded(m), lode::io::read_mesh(path("m.dxf")), "m.dxf");
  }
}

TEST_F(IoMiningTest, PolylineRoundTripsAreBitExact) {
  const Polylines lines = mine_lines();
  for (const char* name : {"l.pl", "l.dxf", "l.str", "l.gmt", "l.utm"}) {
    lode::io::write_polylines(lines, path(name));
    expect_bit_identical(lines, lode::io::read_polylines(path(name)), name);
  }
  // The Surpac writer's output read as .txt through the explicit entry point.
  fs::copy_file(path("l.str"), path("l.txt"));
  expect_bit_identical(lines, lode::io::read_polylines_as(path("l.txt"), Format::str), "l.txt");
}

TEST_F(IoMiningTest, WritersAreDeterministicAndNameTheirObjects) {
  const Mesh m = mine_mesh();
  lode::io::write_mesh(m, path("pit wall.ts"));
  lode::io::write_mesh(m, path("again.ts"));
  const std::string a = read_all(path("pit wall.ts"));
  EXPECT_TRUE(a.starts_with("GOCAD TSurf 1\nHEADER {\nname:pit wall\n}\n")) << a.substr(0, 80);
  EXPECT_TRUE(contains(a, "\nZPOSITIVE Elevation\n"));
  EXPECT_TRUE(contains(a, "\nTFACE\nVRTX 1 500000 7000000 450\n"));
  EXPECT_TRUE(a.ends_with("\nEND\n"));
  EXPECT_EQ(read_all(path("again.ts")).substr(33), a.substr(36));  // only the name differs

  lode::io::write_mesh(m, path("wall.dtm"));
  const std::string dtm = read_all(path("wall.dtm"));
  EXPECT_TRUE(dtm.starts_with("wall.str,\n")) << dtm.substr(0, 40);
  EXPECT_TRUE(contains(dtm, "\nTRISOLATION, 1, neighbours=no,validated=false,closed=no\n1, 1, 2, 11, 0, 0, 0,\n"));
  const std::string str = read_all(path("wall.str"));
  EXPECT_TRUE(str.starts_with("wall,,lode,\n0, 0.000, 0.000, 0.000, 0.000, 0.000, 0.000\n1, 7000000, 500000, 450\n"))
      << str.substr(0, 120);
  EXPECT_TRUE(str.ends_with("\n0, 0.000, 0.000, 0.000,\n0, 0.000, 0.000, 0.000, END\n"));

  lode::io::write_mesh(m, path("m.dxf"));
  const std::string dxf = read_all(path("m.dxf"));
  EXPECT_TRUE(dxf.starts_with("  0\nSECTION\n  2\nENTITIES\n  0\n3DFACE\n  8\n0\n 10\n500000\n")) << dxf.substr(0, 80);
  EXPECT_TRUE(dxf.ends_with("  0\nENDSEC\n  0\nEOF\n"));

  lode::io::write_polylines(mine_lines(), path("l.dxf"));
  const std::string ld = read_all(path("l.dxf"));
  EXPECT_TRUE(contains(ld, "  0\nPOLYLINE\n  8\n0\n 66\n1\n 10\n0\n 20\n0\n 30\n0\n 70\n8\n  0\nVERTEX\n"));
  EXPECT_TRUE(contains(ld, " 70\n9\n"));  // closed
  EXPECT_TRUE(contains(ld, "  0\nSEQEND\n"));

  lode::io::write_polylines(mine_lines(), path("l.pl"));
  const std::string pl = read_all(path("l.pl"));
  EXPECT_TRUE(contains(pl, "ILINE\nVRTX 1 500000.1 7000000.2 300.3\n"));
  EXPECT_TRUE(contains(pl, "SEG 1 2\nSEG 2 3\nILINE\n"));
  EXPECT_TRUE(contains(pl, "SEG 7 4\nILINE\n"));  // the closed line ends back at its first vertex
}

// ---------------------------------------------------------------------------------------------
// GOCAD

TEST(IoGocad, PartsObjectsAtomsIdsAndDepthAreMerged) {
  const Mesh m = read_text(
      "# a comment before the first object\n"
      "GOCAD TSurf 1\n"
      "HEADER {\n"
      "name:first\n"
      "*solid*color:1 0 0 1\n"
      "}\n"
      "GOCAD_ORIGINAL_COORDINATE_SYSTEM\n"
      "NAME Default\n"
      "AXIS_NAME \"X\" \"Y\" \"Z\"\n"
      "ZPOSITIVE Depth\n"
      "END_ORIGINAL_COORDINATE_SYSTEM\n"
      "PROPERTIES grade density\n"
      "PROPERTY_CLASS_HEADER Z {\n"
      "kind: Depth\n"
      "}\n"
      "TFACE\n"
      "PVRTX 10 500000.5 7000000.25 100 1.5 2.7\n"  // ids start at 10, with gaps
      "PVRTX 20 500001.5 7000000.25 101 1.5 2.7\n"
      "VRTX 30 500000.5 7000001.25 102\n"
      "TRGL 10 20 30\n"
      "BSTONE 10\n"
      "BORDER 40 10 20\n"
      "TFACE\n"  // a second part sharing vertices via ATOM
      "VRTX 40 500001.5 7000001.25 103\n"
      "ATOM 41 20\n"
      "PATOM 42 30 9.9\n"
      "TRGL 41 40 42\n"
      "UNKNOWN_RECORD 1 2 3\n"
      "END\n"
      "GOCAD VSet 1\n"  // another type: skipped
      "HEADER {name:points}\n"
      "VRTX 1 9 9 9\n"
      "END\n"
      "GOCAD TSurf 1\n"  // a second object: ids are its own, z elevation
      "HEADER {name:second}\n"
      "TFACE\n"
      "VRTX 0 1 2 3\n"  // 0-based
      "VRTX 1 4 5 6\n"
      "VRTX 2 7 8 9\n"
      "TRGL 0 1 2\n"
      "END\n",
      Format::ts);
  ASSERT_EQ(m.num_vertices(), 7u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 4, 5, 6}));
  EXPECT_EQ(m.x[0], 500000.5);
  EXPECT_EQ(m.y[0], 7000000.25);
  EXPECT_EQ(m.z[0], -100.0);  // ZPOSITIVE Depth: z is elevation in Lode
  EXPECT_EQ(m.z[3], -103.0);
  EXPECT_EQ(m.z[4], 3.0);  // the second object's z is already elevation
  EXPECT_EQ(m.z[6], 9.0);
}

TEST(IoGocad, SegmentsChainIntoOpenAndClosedPolylines) {
  const Polylines p = read_lines(
      "GOCAD PLine 1\n"
      "HEADER {\nname:lines\n}\n"
      "GOCAD_ORIGINAL_COORDINATE_SYSTEM\nZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n"
      "ILINE\n"
      "VRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 1 1 0\nVRTX 4 0 1 0\n"
      "SEG 1 2\nSEG 2 3\nSEG 3 4\nSEG 4 1\n"  // back to the start: closed
      "ILINE\n"
      "PVRTX 7 5 5 5 0.1\nATOM 8 3\nVRTX 9 6 6 6\n"
      "SEG 7 8\nSEG 8 9\n"  // open, through the atom (a copy of vertex 3)
      "SEG 2 3\n"           // does not continue 9: a new polyline
      "ILINE\n"
      "VRTX 100 9 9 9\nVRTX 101 8 8 8\n"
      "SEG 100 101\nSEG 101 100\n"  // a closed polyline of 2 points
      "END\n"
      "GOCAD TSurf 1\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n"  // skipped
      "GOCAD PLine 1\n"
      "GOCAD_ORIGINAL_COORDINATE_SYSTEM\nZPOSITIVE Depth\nEND_ORIGINAL_COORDINATE_SYSTEM\n"
      "ILINE\nVRTX 1 1 2 30\nVRTX 2 1 3 40\nSEG 1 2\nEND\n",
      Format::pl);
  ASSERT_EQ(p.num_polylines(), 5u);
  EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 4, 7, 9, 11, 13}));
  EXPECT_EQ(p.closed, (std::vector<uint8_t>{1, 0, 0, 1, 0}));
  using T = std::tuple<double, double, double>;
  EXPECT_EQ(points(p, 1), (std::vector<T>{{5, 5, 5}, {1, 1, 0}, {6, 6, 6}}));
  EXPECT_EQ(points(p, 2), (std::vector<T>{{1, 0, 0}, {1, 1, 0}}));
  EXPECT_EQ(points(p, 4), (std::vector<T>{{1, 2, -30}, {1, 3, -40}}));
  // The mesh reader takes the TSurf from the same file.
  EXPECT_EQ(read_text(std::string("GOCAD PLine 1\nILINE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nSEG 1 2\nEND\n") +
                          "GOCAD TSurf 1\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n",
                      Format::pl)
                .num_faces(),
            1u);
}

TEST(IoGocad, ErrorsNameTheLine) {
  const std::string head = "GOCAD TSurf 1\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\n";
  EXPECT_TRUE(
      contains(message_of([&] { read_text(head + "TRGL 1 2 4\nEND\n", Format::ts, "f.ts"); }), "f.ts:6: vertex id 4"));
  EXPECT_TRUE(contains(message_of([&] { read_text(head + "VRTX 2 5 5 5\nEND\n", Format::ts, "f.ts"); }), "f.ts:6:"));
  EXPECT_TRUE(contains(message_of([&] { read_text(head + "TRGL 1 2 3\n", Format::ts, "f.ts"); }), "f.ts:1: "));
  EXPECT_TRUE(contains(message_of([&] { read_text(head + "ATOM 9 7\nEND\n", Format::ts, "f.ts"); }), "f.ts:6:"));
  EXPECT_TRUE(contains(message_of([&] { read_text("GOCAD TSurf 1\nTFACE\nVRTX 1 0 0\nEND\n", Format::ts, "f.ts"); }),
                       "f.ts:3: missing z coordinate"));
  EXPECT_TRUE(contains(message_of([&] { read_text("solid x\n", Format::ts, "f.ts"); }), "f.ts:1: "));
}

// ---------------------------------------------------------------------------------------------
// DXF

namespace {

// A DXF from "code value" pairs written one per line as "code\nvalue".
std::string dxf(std::initializer_list<std::pair<int, std::string>> pairs, const char* eol = "\n") {
  std::string out;
  for (const auto& [code, value] : pairs) {
    out += std::to_string(code) + eol + value + eol;
  }
  return out;
}

std::string face(double a[3], double b[3], double c[3], double d[3]) {
  std::string out = "0\n3DFACE\n8\nLAYER\n";
  double* corners[4] = {a, b, c, d};
  for (int k = 0; k < 4; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%d\n%.17g\n", 10 * (axis + 1) + k, corners[k][axis]);
      out += buf;
    }
  }
  return out;
}

}  // namespace

TEST(IoDxf, FacesOfEveryStyleAreWeldedExactly) {
  double p0[3] = {500000.1, 7000000.1, 10}, p1[3] = {500010.1, 7000000.1, 10}, p2[3] = {500010.1, 7000010.1, 10},
         p3[3] = {500000.1, 7000010.1, 10}, p4[3] = {500020.1, 7000000.1, 11};
  const std::string text =
      "999\nwritten by hand\n" + dxf({{0, "SECTION"}, {2, "HEADER"}, {9, "$ACADVER"}, {1, "AC1009"}, {0, "ENDSEC"}}) +
      dxf({{0, "SECTION"}, {2, "BLOCKS"}, {0, "BLOCK"}, {2, "B"}}) + face(p4, p4, p4, p4) +  // in a block: skipped
      dxf({{0, "ENDBLK"}, {0, "ENDSEC"}}) + "  0\r\nSECTION \r\n  2\r\nENTITIES\r\n" +
      face(p0, p1, p2, p2) +  // AutoCAD: the third corner repeated
      face(p0, p2, p3, p0) +  // Vulcan: the first corner repeated
      dxf({{0, "LINE"}, {8, "0"}, {10, "1"}, {20, "2"}, {30, "3"}, {11, "4"}, {21, "5"}, {31, "6"}}) +  // skipped
      face(p1, p4, p2, p3) +  // a true quad: two triangles
      dxf({{0, "3DFACE"}, {10, "1"}, {20, "2"}, {11, "3"}, {21, "2"}, {12, "3"}, {22, "5"}}) +  // 3 corners, no z
      dxf({{0, "TEXT"}, {1, "hello"}, {10, "0"}, {20, "0"}}) + dxf({{0, "ENDSEC"}, {0, "EOF"}});
  const Mesh m = read_text(text, Format::dxf);
  ASSERT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 1, 4, 2, 1, 2, 3, 5, 6, 7}));
  EXPECT_EQ(m.x[3], 500000.1);
  EXPECT_EQ(m.y[3], 7000010.1);
  EXPECT_EQ(m.z[4], 11.0);
  EXPECT_EQ(m.z[7], 0.0);
}

TEST(IoDxf, PolyfaceMeshes) {
  // Positions (flag 192) and faces (flag 128, 1-based, negative = invisible edge); the header's
  // counts (71/72) are wrong on purpose. The last position repeats the first's bits: welded.
  std::string text = dxf({{0, "SECTION"},
                          {2, "ENTITIES"},
                          {0, "POLYLINE"},
                          {8, "0"},
                          {66, "1"},
                          {10, "0"},
                          {20, "0"},
                          {30, "0"},
                          {70, "64"},
                          {71, "99"},
                          {72, "1"}});
  const char* positions[][3] = {{"500000.5", "7000000.5", "1"},
                                {"500001.5", "7000000.5", "2"},
                                {"500001.5", "7000001.5", "3"},
                                {"500000.5", "7000001.5", "4"},
                                {"500000.5", "7000000.5", "1"}};
  for (const auto& p : positions) {
    text += dxf({{0, "VERTEX"}, {8, "0"}, {10, p[0]}, {20, p[1]}, {30, p[2]}, {70, "192"}});
  }
  text +=
      dxf({{0, "VERTEX"}, {8, "0"}, {10, "0"}, {20, "0"}, {30, "0"}, {70, "128"}, {71, "1"}, {72, "-2"}, {73, "3"}});
  text += dxf({{0, "VERTEX"}, {70, "128"}, {71, "5"}, {72, "3"}, {73, "-4"}, {74, "0"}});
  text += dxf({{0, "VERTEX"}, {70, "128"}, {71, "2"}, {72, "3"}, {73, "4"}, {74, "1"}});  // a quad
  text += dxf({{0, "SEQEND"}, {8, "0"}});
  double a[3] = {500002, 7000002, 9}, b[3] = {500003, 7000002, 9}, c[3] = {500001.5, 7000001.5, 3};
  text += face(a, b, c, c);  // shares a position with the polyface: welded
  text += dxf({{0, "ENDSEC"}, {0, "EOF"}});
  const Mesh m = read_text(text, Format::dxf);
  ASSERT_EQ(m.num_vertices(), 6u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 1, 2, 3, 1, 3, 0, 4, 5, 2}));
  EXPECT_EQ(m.y[3], 7000001.5);
  EXPECT_EQ(m.z[3], 4.0);
}

TEST(IoDxf, PolygonMeshGridIsTriangulated) {
  std::string text = dxf({{0, "SECTION"}, {2, "ENTITIES"}, {0, "POLYLINE"}, {70, "16"}, {71, "2"}, {72, "3"}});
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) {
      text += dxf({{0, "VERTEX"}, {10, std::to_string(j)}, {20, std::to_string(i)}, {30, "0"}, {70, "64"}});
    }
  }
  text += dxf({{0, "SEQEND"}, {0, "ENDSEC"}, {0, "EOF"}});
  const Mesh m = read_text(text, Format::dxf);
  EXPECT_EQ(m.num_vertices(), 6u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4}));
}

TEST(IoDxf, PolylinesFrom3dPolylinesLwpolylinesAnd2dPolylines) {
  std::string text = dxf({{0, "SECTION"}, {2, "ENTITIES"}});
  // A closed 3D polyline (flag 8 + 1), with a spline frame point (flag 16) that is skipped.
  text += dxf({{0, "POLYLINE"}, {8, "0"}, {66, "1"}, {10, "0"}, {20, "0"}, {30, "0"}, {70, "9"}});
  text += dxf({{0, "VERTEX"}, {10, "500000.25"}, {20, "7000000.5"}, {30, "100"}, {70, "32"}});
  text += dxf({{0, "VERTEX"}, {10, "500001.25"}, {20, "7000000.5"}, {30, "101"}, {70, "32"}});
  text += dxf({{0, "VERTEX"}, {10, "9"}, {20, "9"}, {30, "9"}, {70, "16"}});
  text += dxf({{0, "VERTEX"}, {10, "500001.25"}, {20, "7000001.5"}, {30, "102"}, {70, "32"}});
  text += dxf({{0, "SEQEND"}});
  // An open LWPOLYLINE at elevation 38, and a closed one by flag.
  text += dxf({{0, "LWPOLYLINE"},
               {8, "0"},
               {90, "3"},
               {70, "0"},
               {38, "250.5"},
               {10, "1"},
               {20, "2"},
               {42, "0.5"},
               {10, "3"},
               {20, "4"},
               {10, "5"},
               {20, "6"}});
  text +=
      dxf({{0, "LWPOLYLINE"}, {90, "3"}, {70, "1"}, {10, "1"}, {20, "1"}, {10, "2"}, {20, "1"}, {10, "2"}, {20, "2"}});
  // A 2D polyline at the elevation of its 30, and an LWPOLYLINE seen from below (extrusion -Z:
  // x and z change sign).
  text += dxf({{0, "POLYLINE"}, {66, "1"}, {10, "0"}, {20, "0"}, {30, "-12.5"}, {70, "0"}});
  text += dxf({{0, "VERTEX"}, {10, "7"}, {20, "8"}, {0, "VERTEX"}, {10, "9"}, {20, "10"}, {0, "SEQEND"}});
  text += dxf(
      {{0, "LWPOLYLINE"}, {38, "5"}, {10, "1"}, {20, "2"}, {10, "3"}, {20, "4"}, {210, "0"}, {220, "0"}, {230, "-1"}});
  // Mesh entities are skipped by the polyline reader; an open polyline ending on its start is closed.
  text += dxf({{0, "3DFACE"}, {10, "0"}, {20, "0"}, {11, "1"}, {21, "0"}, {12, "0"}, {22, "1"}});
  text += dxf({{0, "POLYLINE"},
               {70, "8"},
               {0, "VERTEX"},
               {10, "0"},
               {20, "0"},
               {30, "0"},
               {0, "VERTEX"},
               {10, "1"},
               {20, "0"},
               {30, "0"},
               {0, "VERTEX"},
               {10, "1"},
               {20, "1"},
               {30, "0"},
               {0, "VERTEX"},
               {10, "0"},
               {20, "0"},
               {30, "0"},
               {0, "SEQEND"}});
  text += dxf({{0, "ENDSEC"}, {0, "EOF"}});
  const Polylines p = read_lines(text, Format::dxf);
  ASSERT_EQ(p.num_polylines(), 6u);
  EXPECT_EQ(p.closed, (std::vector<uint8_t>{1, 0, 1, 0, 0, 1}));
  using T = std::tuple<double, double, double>;
  EXPECT_EQ(points(p, 0),
            (std::vector<T>{{500000.25, 7000000.5, 100}, {500001.25, 7000000.5, 101}, {500001.25, 7000001.5, 102}}));
  EXPECT_EQ(points(p, 1), (std::vector<T>{{1, 2, 250.5}, {3, 4, 250.5}, {5, 6, 250.5}}));
  EXPECT_EQ(points(p, 2), (std::vector<T>{{1, 1, 0}, {2, 1, 0}, {2, 2, 0}}));
  EXPECT_EQ(points(p, 3), (std::vector<T>{{7, 8, -12.5}, {9, 10, -12.5}}));
  EXPECT_EQ(points(p, 4), (std::vector<T>{{-1, 2, -5}, {-3, 4, -5}}));
  EXPECT_EQ(points(p, 5), (std::vector<T>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}));
  // The mesh reader takes the 3DFACE.
  EXPECT_EQ(read_text(text, Format::dxf).num_faces(), 1u);
}

TEST(IoDxf, ErrorsNameTheLine) {
  const std::string head = dxf({{0, "SECTION"}, {2, "ENTITIES"}});  // lines 1-4
  EXPECT_TRUE(contains(message_of([&] { read_text(head + "0\n3DFACE\n10\n1x\n", Format::dxf, "f.dxf"); }),
                       "f.dxf:8: malformed x coordinate '1x'"));
  EXPECT_TRUE(
      contains(message_of([&] { read_text(head + "0\n3DFACE\nten\n1\n", Format::dxf, "f.dxf"); }), "f.dxf:7: "));
  EXPECT_TRUE(contains(message_of([&] { read_text(head + "0\n3DFACE\n10\n", Format::dxf, "f.dxf"); }), "f.dxf:7: "));
  EXPECT_TRUE(
      contains(message_of([&] { read_text(head + "0\nVERTEX\n0\nENDSEC\n", Format::dxf, "f.dxf"); }), "f.dxf:6: "));
  EXPECT_TRUE(contains(message_of([&] { read_text("AutoCAD Binary DXF\r\n\x1a", Format::dxf, "f.dxf"); }),
                       "f.dxf: byte 0: binary DXF"));
}

// ---------------------------------------------------------------------------------------------
// Surpac

TEST(IoSurpac, StringsSegmentsDescriptionsAndTheEndRecord) {
  const Polylines p = read_lines(
      "pit, 1-Jan-24, purpose, styles.ssi\n"
      "0, 7000000.000, 500000.000, 0.000, 7001000.000, 501000.000, 100.000\n"
      "1, 7000000.5, 500000.25, 100, first point, more\n"
      "1, 7000001.5, 500000.25, 101\n"
      "1, 7000001.5, 500001.25, 102,\n"
      "1, 7000000.5, 500000.25, 100, closes the segment\n"
      "0, 0.000, 0.000, 0.000,\n"
      "\n"
      "7, 1, 2, 3\n"
      "7, 4, 5, 6\n"
      "8, 7, 8, 9\n"  // another string number without a separator: a new polyline
      "8, 10, 11, 12\n"
      "0, 0, 0, 0,\n"
      "0, 0.000, 0.000, 0.000, END\n"
      "anything after the end is not read\n",
      Format::str);
  ASSERT_EQ(p.num_polylines(), 3u);
  EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 3, 5, 7}));
  EXPECT_EQ(p.closed, (std::vector<uint8_t>{1, 0, 0}));
  using T = std::tuple<double, double, double>;
  EXPECT_EQ(points(p, 0),
            (std::vector<T>{{500000.25, 7000000.5, 100}, {500000.25, 7000001.5, 101}, {500001.25, 7000001.5, 102}}));
  EXPECT_EQ(points(p, 1), (std::vector<T>{{2, 1, 3}, {5, 4, 6}}));  // Y comes first in the file
  EXPECT_TRUE(contains(message_of([] { read_lines("h\n0,0,0,0\n1, 2, 3, 4\n1, 5, 6, 7\n", Format::str, "s.str"); }),
                       "s.str: the file ends without the end record"));
  EXPECT_TRUE(contains(message_of([] { read_lines("h\n1, 2, 3, 4\n", Format::str, "s.str"); }),
                       "s.str:2: expected the axis record"));
}

TEST_F(IoMiningTest, DtmPointNumbersCountPointRecordsAcrossSegmentsAndStrings) {
  // Two strings, three segments: the separators and the axis record are not numbered.
  write_all(path("s.str"),
            "s,,,\n0, 0, 0, 0, 0, 0, 0\n"
            "5, 7000000, 500000, 10\n5, 7000000, 500001, 11\n0, 0, 0, 0,\n"
            "5, 7000001, 500000, 12\n0, 0, 0, 0,\n"
            "9, 7000001, 500001, 13, description\n9, 7000002, 500002, 14\n"
            "0, 0.000, 0.000, 0.000, END\n");
  write_all(path("s.dtm"),
            "s.str,0123;algorithm=standard;fields=x,y\n"
            "0, 0.000, 0.000, 0.000, END\n"
            "OBJECT, 1,\n"
            "TRISOLATION, 1, neighbours=yes,validated=true,closed=no\n"
            "1, 1, 2, 3, 0, 2, 0,\n"
            "2, 2, 4, 3, 0, 0, 1,\n"
            "OBJECT, 2,\n"
            "TRISOLATION, 1, neighbours=no\n"
            "1, 4, 2, 5\n"  // no neighbours
            "END\n");
  const Mesh m = lode::io::read_mesh(path("s.dtm"));
  ASSERT_EQ(m.num_vertices(), 5u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 3, 1, 4}));
  EXPECT_EQ(m.x[2], 500000.0);
  EXPECT_EQ(m.y[2], 7000001.0);
  EXPECT_EQ(m.z[3], 13.0);
  // Point numbers beyond the string file name both files.
  write_all(path("s.dtm"), "s.str\nOBJECT, 1\nTRISOLATION, 1\n1, 1, 2, 6\nEND\n");
  const std::string e = message_of([&] { (void)lode::io::read_mesh(path("s.dtm")); });
  EXPECT_TRUE(contains(e, path("s.dtm").string() + ":4: point number 6") && contains(e, path("s.str").string())) << e;
  // The same through bytes in memory.
  EXPECT_EQ(
      lode::io::read_surpac_dtm_bytes("x\nTRISOLATION\n1, 1, 2, 3\nEND\n", read_all(path("s.str")), "a.dtm", "a.str")
          .num_faces(),
      1u);
  // An error in the string file names the string file.
  const std::string se = message_of([] {
    lode::io::read_surpac_dtm_bytes("x\nTRISOLATION\n1, 1, 2, 3\nEND\n", "h\n0,0,0,0\n1, 2, x, 3\n", "a.dtm", "a.str");
  });
  EXPECT_TRUE(contains(se, "a.str:3: malformed x coordinate")) << se;
}

TEST_F(IoMiningTest, DtmWithoutItsStringFileIsAnIoErrorNamingBoth) {
  write_all(path("lonely.dtm"), "lonely.str\nOBJECT, 1\nTRISOLATION, 1\n1, 1, 2, 3\nEND\n");
  EXPECT_THROW((void)lode::io::read_mesh(path("lonely.dtm")), lode::IoError);
  const std::string m = message_of([&] { (void)lode::io::read_mesh(path("lonely.dtm")); });
  EXPECT_TRUE(contains(m, path("lonely.dtm").string()) && contains(m, path("lonely.str").string())) << m;
  EXPECT_THROW((void)lode::io::read_mesh(path("missing.dtm")), lode::IoError);
}

// ---------------------------------------------------------------------------------------------
// GMT

TEST(IoGmt, SegmentsCommentsSeparatorsAndMissingZ) {
  const Polylines p = read_lines(
      "# comment\n"
      "1 2 3\n"  // data before the first '>' is a segment
      "4\t5\t6\n"
      "> -Z10 segment header\n"
      ">\n"                     // an empty segment: skipped
      "500000.5, 7000000.25\n"  // commas, and no z: z = 0
      "500001.5,7000000.25, 7 extra columns\n"
      "500001.5 7000001.25 8 # trailing comment\n"
      "  # indented comment\n"
      "500000.5, 7000000.25\n"  // repeats the first point: closed
      ">\n"
      "9 9 9\n10 10\n",
      Format::gmt);
  ASSERT_EQ(p.num_polylines(), 3u);
  EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 2, 5, 7}));
  EXPECT_EQ(p.closed, (std::vector<uint8_t>{0, 1, 0}));
  using T = std::tuple<double, double, double>;
  EXPECT_EQ(points(p, 1),
            (std::vector<T>{{500000.5, 7000000.25, 0}, {500001.5, 7000000.25, 7}, {500001.5, 7000001.25, 8}}));
  EXPECT_EQ(p.z[6], 0.0);
  EXPECT_TRUE(
      contains(message_of([] { read_lines("1 2\n3 x\n", Format::gmt, "t.utm"); }), "t.utm:2: malformed y coordinate"));
  EXPECT_TRUE(contains(message_of([] { read_lines("1 2\n3 4\n>\n5 6\n", Format::gmt, "t.utm"); }),
                       "t.utm:4: segment with only 1 point"));
  EXPECT_TRUE(contains(message_of([] { read_lines("# nothing\n>\n", Format::gmt, "t.utm"); }), "t.utm: no polylines"));
}

// ---------------------------------------------------------------------------------------------
// real samples (../shared/data/real/PROVENANCE.md)

TEST_F(IoMiningTest, Kirra2dWallStrAndDtm) {
  const fs::path dtm = lode::test::real_path("kirra2d/24m-west-wall-presplits.dtm");
  const Mesh m = lode::io::read_mesh(dtm);
  EXPECT_EQ(m.num_vertices(), 219u);
  EXPECT_EQ(m.num_faces(), 292u);
  // The first point record of the .str is "32000, 6771826.348, 477743.285, 334.000" (Y first).
  EXPECT_EQ(m.x[0], 477743.285);
  EXPECT_EQ(m.y[0], 6771826.348);
  EXPECT_EQ(m.z[0], 334.0);
  EXPECT_EQ(m.x[218], 478342.248);
  // The first triangle is "1, 2, 3, 1, ...": point numbers from 1.
  EXPECT_EQ((std::vector<uint32_t>(m.tri.begin(), m.tri.begin() + 3)), (std::vector<uint32_t>{1, 2, 0}));
  // The numbering is right when the surface is coherent: every triangle counter-clockwise seen
  // from above, every point used, no edge in more than two triangles, 144 border edges.
  std::vector<int> used(m.num_vertices(), 0);
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t a = m.tri[3 * f], b = m.tri[3 * f + 1], c = m.tri[3 * f + 2];
    const double area2 = (m.x[b] - m.x[a]) * (m.y[c] - m.y[a]) - (m.y[b] - m.y[a]) * (m.x[c] - m.x[a]);
    EXPECT_GT(area2, 0.0) << "triangle " << f + 1;
    for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      ++edges[{std::min(u, v), std::max(u, v)}];
      ++used[u];
    }
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
  int border = 0;
  for (const auto& [e, n] : edges) {
    EXPECT_LE(n, 2);
    border += n == 1;
  }
  EXPECT_EQ(border, 144);
  // The string file alone is one segment of 219 points.
  const Polylines s = lode::io::read_polylines(lode::test::real_path("kirra2d/24m-west-wall-presplits.str"));
  ASSERT_EQ(s.num_polylines(), 1u);
  EXPECT_EQ(s.num_points(), 219u);
  EXPECT_EQ(s.closed[0], 0);
  // Round trips through every mesh format that keeps ids.
  for (const char* name : {"wall.dtm", "wall.ts"}) {
    lode::io::write_mesh(m, path(name));
    expect_bit_identical(m, lode::io::read_mesh(path(name)), name);
  }
  lode::io::write_polylines(s, path("wall.str"));
  expect_bit_identical(s, lode::io::read_polylines(path("wall.str")), "wall.str");
}

TEST_F(IoMiningTest, CaseronDxfIsCaseronOffAfterWelding) {
  const Mesh dxf = lode::io::read_mesh(lode::test::real_path("blastsight/caseron.dxf"));  // Vulcan: repeats the first corner
  const Mesh off = lode::io::read_mesh(lode::test::real_path("blastsight/caseron.off"));
  ASSERT_EQ(dxf.num_vertices(), 12u);
  ASSERT_EQ(dxf.num_faces(), 20u);
  EXPECT_EQ(dxf.x[0], 73698.643);
  EXPECT_EQ(dxf.y[0], 57518.109);
  EXPECT_EQ(dxf.z[0], 376.217);
  // The OFF is the same shape moved to its centre (73736.554, 57510.047, 362.913): once moved the
  // same way the DXF gives the OFF's vertices bit for bit, in the same order, and the same faces.
  Mesh moved = dxf;
  for (std::size_t i = 0; i < moved.num_vertices(); ++i) {
    moved.x[i] -= 73736.554;
    moved.y[i] -= 57510.047;
    moved.z[i] -= 362.913;
  }
  expect_bit_identical(off, moved, "caseron");
  lode::io::write_mesh(dxf, path("caseron.dxf"));
  expect_bit_identical(dxf, lode::io::read_mesh(path("caseron.dxf")), "caseron.dxf");
}

TEST_F(IoMiningTest, ScecFaultTsurfsAndTrace) {
  const Mesh native = lode::io::read_mesh(lode::test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_native.ts"));
  EXPECT_EQ(native.num_vertices(), 181u);
  EXPECT_EQ(native.num_faces(), 308u);
  EXPECT_EQ(native.x[0], 476129.5625);
  EXPECT_EQ(native.y[0], 3764348.375);
  EXPECT_EQ(native.z[0], 488.115905761719);
  EXPECT_EQ(native.z[180], -11678.109375);
  EXPECT_EQ((std::vector<uint32_t>(native.tri.begin(), native.tri.begin() + 3)), (std::vector<uint32_t>{35, 31, 32}));
  const Mesh coarse = lode::io::read_mesh(lode::test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_2000m.ts"));
  EXPECT_EQ(coarse.num_vertices(), 109u);
  EXPECT_EQ(coarse.num_faces(), 181u);

  const Polylines trace = lode::io::read_polylines(lode::test::real_path("scec_cfm/PNRA-SJFZ-SBRN-Rialto_Colton_fault-CFM4_trace.utm"));
  ASSERT_EQ(trace.num_polylines(), 1u);
  EXPECT_EQ(trace.num_points(), 23u);
  EXPECT_EQ(trace.closed[0], 0);
  EXPECT_EQ(trace.x[0], 476129.5625);
  EXPECT_EQ(trace.y[0], 3764348.375);
  EXPECT_EQ(trace.z[0], 488.1159);
  EXPECT_EQ(trace.x[22], 465192.6563);
  EXPECT_EQ(trace.y[22], 3772795.75);
  // The trace starts on the native mesh's first vertex (the border of the fault).
  EXPECT_EQ(trace.x[0], native.x[0]);
  EXPECT_EQ(trace.y[0], native.y[0]);

  for (const Mesh* m : {&native, &coarse}) {
    lode::io::write_mesh(*m, path("f.ts"));
    expect_bit_identical(*m, lode::io::read_mesh(path("f.ts")), "f.ts");
  }
  for (const char* name : {"trace.utm", "trace.gmt", "trace.pl"}) {
    lode::io::write_polylines(trace, path(name));
    expect_bit_identical(trace, lode::io::read_polylines(path(name)), name);
  }
}

TEST_F(IoMiningTest, HechoThreeFaultSurfacesMerged) {
  const Mesh m = lode::io::read_mesh(lode::test::real_path("implicit_benchmark/Hecho_AllFaultSurfaces.ts"));
  // Three TSurf objects (F1Surf 55 vertices / 80 triangles, F2Surf 105 / 168, F3Surf 77 / 120),
  // each numbering its vertices from 1, merged into one mesh of three separate components.
  EXPECT_EQ(m.num_vertices(), 237u);
  EXPECT_EQ(m.num_faces(), 368u);
  EXPECT_EQ(component_face_counts(m), (std::vector<std::size_t>{80, 168, 120}));
  EXPECT_EQ(m.x[0], 6.4244685173034668);
  EXPECT_EQ(m.z[0], 1.2043708562850952);
  EXPECT_EQ(m.x[160], 10.885191917419434);  // F3Surf's VRTX 1
  EXPECT_EQ(m.z[160], 2.1041200160980225);
  // Its last TRGL (F3Surf "TRGL 76 66 77") refers to F3Surf's own vertices.
  EXPECT_EQ((std::vector<uint32_t>(m.tri.end() - 3, m.tri.end())),
            (std::vector<uint32_t>{160 + 75, 160 + 65, 160 + 76}));
  lode::io::write_mesh(m, path("hecho.ts"));
  expect_bit_identical(m, lode::io::read_mesh(path("hecho.ts")), "hecho.ts");
}

TEST_F(IoMiningTest, GeodeClosedLinesPline) {
  const Polylines p = lode::io::read_polylines(lode::test::real_path("geode/closed_lines.pl"));
  ASSERT_EQ(p.num_polylines(), 74u);
  EXPECT_EQ(p.num_points(), 9395u);
  EXPECT_EQ(std::count(p.closed.begin(), p.closed.end(), 1), 74);
  EXPECT_EQ(p.start[1], 54u);  // the first ILINE: VRTX 1..54, SEG 54 1 closes it
  EXPECT_EQ(p.x[0], 314590.0);
  EXPECT_EQ(p.y[0], 6074560.0);
  EXPECT_EQ(p.z[0], -353.70407104492188);
  for (const char* name : {"c.pl", "c.dxf", "c.str", "c.gmt"}) {
    lode::io::write_polylines(p, path(name));
    expect_bit_identical(p, lode::io::read_polylines(path(name)), name);
  }
}

TEST_F(IoMiningTest, BabbittSurpacStringsAsTxt) {
  const fs::path txt = lode::test::real_path("babbitt/surpac_strings.txt");
  EXPECT_THROW((void)lode::io::read_polylines(txt), lode::InvalidInput);  // .txt says nothing
  const Polylines p = lode::io::read_polylines_as(txt, Format::str);
  ASSERT_EQ(p.num_polylines(), 4u);
  EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 17, 32, 47, 50}));
  EXPECT_EQ(p.closed, (std::vector<uint8_t>{1, 0, 0, 0}));  // string 1 ends on its first point
  EXPECT_EQ(p.x[0], 2443.66);
  EXPECT_EQ(p.y[0], 6749.12);
  EXPECT_EQ(p.z[0], 155.249);
  EXPECT_EQ(p.x[49], 2440.6);  // string 93's third point
  lode::io::write_polylines(p, path("b.str"));
  expect_bit_identical(p, lode::io::read_polylines(path("b.str")), "b.str");
}

// ---------------------------------------------------------------------------------------------
// malformed corpus (the new formats' part; tests/io_test.cpp runs the whole manifest too)

TEST(IoMiningMalformed, EveryNewFormatFileIsRefusedWithItsLocation) {
  std::ifstream in(data_dir / "malformed" / "MANIFEST.tsv");
  std::string line;
  int checked = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string file, reader, location, defect;
    std::getline(fields, file, '\t');
    std::getline(fields, reader, '\t');
    std::getline(fields, location, '\t');
    std::getline(fields, defect, '\t');
    const std::string ext = fs::path(file).extension().string();
    if (ext != ".ts" && ext != ".pl" && ext != ".dxf" && ext != ".str" && ext != ".dtm" && ext != ".gmt" &&
        ext != ".utm") {
      continue;
    }
    ++checked;
    const fs::path p = data_dir / "malformed" / file;
    std::string message;
    try {
      if (reader == "mesh") {
        (void)lode::io::read_mesh(p);
      } else {
        (void)lode::io::read_polylines(p);
      }
      ADD_FAILURE() << file << " (" << defect << ") was accepted";
      continue;
    } catch (const lode::InvalidInput& e) {
      message = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << file << ": not InvalidInput: " << e.what();
      continue;
    }
    std::string expected = p.string();
    if (location.starts_with("line ")) {
      expected += ":" + location.substr(5) + ":";
    } else if (location.starts_with("byte ")) {
      expected += ": " + location + ":";
    } else {
      expected += ": ";
    }
    EXPECT_TRUE(contains(message, expected))
        << file << " (" << defect << "): expected '" << expected << "' in: " << message;
  }
  EXPECT_GE(checked, 50);
}

// ---------------------------------------------------------------------------------------------
// mutated inputs: truncations and byte flips give a value or InvalidInput, never a crash, a hang
// or another exception (run under the asan preset to check memory safety too)

TEST_F(IoMiningTest, MutatedInputsNeverCrash) {
  const Mesh mesh = mine_mesh();
  const Polylines lines = mine_lines();
  struct Sample {
    std::string bytes;
    Format format;
    bool mesh;
  };
  std::vector<Sample> samples;
  for (const char* name : {"s.ts", "s.dxf"}) {
    lode::io::write_mesh(mesh, path(name));
    samples.push_back({read_all(path(name)).substr(0, 3000), lode::io::format_of(name), true});
  }
  for (const char* name : {"s.pl", "s.dxf", "s.str", "s.gmt"}) {
    lode::io::write_polylines(lines, path(name));
    samples.push_back({read_all(path(name)), lode::io::format_of(name), false});
  }
  samples.push_back({read_all(lode::test::real_path("blastsight/caseron.dxf")).substr(0, 2500), Format::dxf, true});
  samples.push_back({read_all(lode::test::real_path("implicit_benchmark/Hecho_AllFaultSurfaces.ts")).substr(0, 2500), Format::ts, true});
  samples.push_back({read_all(lode::test::real_path("babbitt/surpac_strings.txt")), Format::str, false});

  std::mt19937 random(2024);
  const char interesting[] = {'\0', '\n', '\r', ' ', '-', ',', '#', '>', '{', '}', '9', 'e', '.', '0', '\xff'};
  int accepted = 0, refused = 0;
  auto attempt = [&](const std::string& bytes, Format format, bool as_mesh) {
    try {
      if (as_mesh) {
        (void)lode::io::read_mesh_bytes(bytes, format, "mutant");
      } else {
        (void)lode::io::read_polylines_bytes(bytes, format, "mutant");
      }
      ++accepted;
    } catch (const lode::InvalidInput& e) {
      ++refused;
      ASSERT_TRUE(std::string(e.what()).starts_with("mutant")) << e.what();
    } catch (const std::exception& e) {
      FAIL() << "unexpected exception: " << e.what();
    }
  };
  for (const auto& s : samples) {
    for (std::size_t n = 0; n < s.bytes.size(); n += 1 + s.bytes.size() / 200)
      attempt(s.bytes.substr(0, n), s.format, s.mesh);
    for (int round = 0; round < 600; ++round) {
      std::string mutant = s.bytes;
      const int flips = 1 + static_cast<int>(random() % 4);
      for (int k = 0; k < flips; ++k) {
        const std::size_t at = random() % mutant.size();
        mutant[at] = (random() % 2) ? interesting[random() % sizeof interesting] : static_cast<char>(random());
      }
      attempt(mutant, s.format, s.mesh);
      attempt(mutant, s.format, !s.mesh);  // the other reader on the same bytes
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);

  // DTM: mutate the .dtm and its .str.
  const std::string dtm = read_all(lode::test::real_path("kirra2d/24m-west-wall-presplits.dtm"));
  const std::string str = read_all(lode::test::real_path("kirra2d/24m-west-wall-presplits.str"));
  for (int round = 0; round < 600; ++round) {
    std::string d = dtm, s = str;
    std::string& target = round % 2 ? d : s;
    target[random() % target.size()] = interesting[random() % sizeof interesting];
    if (round % 5 == 0) target.resize(random() % target.size());
    try {
      (void)lode::io::read_surpac_dtm_bytes(d, s, "mutant.dtm", "mutant.str");
    } catch (const lode::InvalidInput& e) {
      ASSERT_TRUE(std::string(e.what()).starts_with("mutant.")) << e.what();
    } catch (const std::exception& e) {
      FAIL() << "unexpected exception: " << e.what();
    }
  }
}

// Headers that promise a lot cannot make a small file allocate much: ids and counts only cost
// what the file holds.
TEST(IoMiningLimits, HugeIdsAndCountsAreCheap) {
  const Mesh m = read_text(
      "GOCAD TSurf 1\nTFACE\nVRTX 9000000000000000000 0 0 0\nVRTX 4000000000 1 0 0\nVRTX 7 0 1 0\n"
      "TRGL 9000000000000000000 4000000000 7\nEND\n",
      Format::ts);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2}));
  // A polyface header claiming billions of vertices, and a polygon mesh whose M x N disagrees.
  const std::string polyface =
      dxf({{0, "SECTION"},     {2, "ENTITIES"}, {0, "POLYLINE"}, {70, "64"},    {71, "2000000000"},
           {72, "2000000000"}, {0, "VERTEX"},   {10, "0"},       {20, "0"},     {70, "192"},
           {0, "VERTEX"},      {10, "1"},       {20, "0"},       {70, "192"},   {0, "VERTEX"},
           {10, "0"},          {20, "1"},       {70, "192"},     {0, "VERTEX"}, {70, "128"},
           {71, "1"},          {72, "2"},       {73, "3"},       {0, "SEQEND"}, {0, "ENDSEC"}});
  EXPECT_EQ(read_text(polyface, Format::dxf).num_faces(), 1u);
  const std::string grid = dxf({{0, "SECTION"},
                                {2, "ENTITIES"},
                                {0, "POLYLINE"},
                                {70, "16"},
                                {71, "60000"},
                                {72, "60000"},
                                {0, "VERTEX"},
                                {10, "0"},
                                {20, "0"},
                                {70, "64"},
                                {0, "SEQEND"},
                                {0, "ENDSEC"}});
  EXPECT_THROW(read_text(grid, Format::dxf), lode::InvalidInput);
}

// The mining writers print coordinates without exponents where that is reasonable, still as the
// shortest form that reads back to the same double.
TEST(IoMiningNumbers, PlainShortestDoublesRoundTrip) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double magnitude = std::pow(10.0, -8.0 + 26.0 * unit(random));
    const double value = (i % 2 ? -1 : 1) * magnitude * unit(random);
    std::string text;
    lode::io::detail::append_double_plain(text, value);
    double back = 0;
    const char* end = lode::io::detail::parse_double(text.data(), text.data() + text.size(), back);
    ASSERT_EQ(end, text.data() + text.size()) << text;
    ASSERT_TRUE(same_bits(value, back)) << text;
    const double a = std::abs(value);
    if (a >= 1e-4 && a < 1e15) {
      ASSERT_EQ(text.find('e'), std::string::npos) << text;
    }
    std::string shortest;
    lode::io::detail::append_double(shortest, value);
    if (a >= 1e-4 && a < 1e15 && shortest.find('e') == std::string::npos) {
      ASSERT_EQ(text, shortest);
    }
  }
  std::string text;
  for (const double v : {7000000.0, 500000.0, -0.0, 0.0, 1e-310, 1.7976931348623157e308, 0.1, 123456.789}) {
    lode::io::detail::append_double_plain(text, v);
    text += ' ';
  }
  EXPECT_EQ(text, "7000000 500000 -0 0 1e-310 1.7976931348623157e+308 0.1 123456.789 ");
}
