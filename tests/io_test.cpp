// Mesh and polyline readers and writers (lode/io.hpp): round trips of every format, the format
// variants the readers accept, the malformed-input corpus in tests/data/malformed/, the real
// samples in ../shared/data/real/, and atomic writing.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "engine/io/text_scanner.hpp"
#include "lode/error.hpp"
#include "support/test_support.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"

namespace fs = std::filesystem;
using lode::Mesh;
using lode::Polylines;
using lode::io::Format;

namespace {

const fs::path data_dir = LODE_TEST_DATA_DIR;

// A fresh directory per test, removed afterwards.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("lode_io_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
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

// Bit-exact comparison (operator== would let -0.0 equal 0.0).
void expect_bit_identical(const Mesh& expected, const Mesh& actual) {
  ASSERT_EQ(expected.num_vertices(), actual.num_vertices());
  ASSERT_EQ(expected.tri, actual.tri);
  for (std::size_t i = 0; i < expected.num_vertices(); ++i) {
    ASSERT_TRUE(same_bits(expected.x[i], actual.x[i])) << "x of vertex " << i << ": " << expected.x[i] << " vs " << actual.x[i];
    ASSERT_TRUE(same_bits(expected.y[i], actual.y[i])) << "y of vertex " << i;
    ASSERT_TRUE(same_bits(expected.z[i], actual.z[i])) << "z of vertex " << i;
  }
}

// Values that break naive formatting: negative zero, subnormals, extremes, thirds, and mine
// coordinates whose low digits float32 cannot hold.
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
  m.add_face(1, 1, 4);  // degenerate on purpose: readers keep it
  return m;
}

// A grid at mine coordinates with offsets that are not representable in float32.
Mesh mine_mesh() {
  Mesh m;
  const int n = 12;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.add_vertex(500000.0 + 3.141592653589793 * i + 1e-7 * j, 7000000.0 + 2.718281828459045 * j + 1e-9 * i,
                   450.0 + 0.123456789012345 * (i * j % 7));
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

// The mesh as STL gives it back: corners rounded to float32 and welded in order of appearance.
Mesh as_float_welded(const Mesh& m) {
  Mesh out;
  std::vector<std::tuple<float, float, float>> keys;
  for (const uint32_t v : m.tri) {
    const auto key = std::make_tuple(static_cast<float>(m.x[v]), static_cast<float>(m.y[v]), static_cast<float>(m.z[v]));
    uint32_t id = 0;
    for (; id < keys.size(); ++id) {
      if (std::memcmp(&keys[id], &key, sizeof key) == 0) break;
    }
    if (id == keys.size()) {
      keys.push_back(key);
      out.add_vertex(std::get<0>(key), std::get<1>(key), std::get<2>(key));
    }
    out.tri.push_back(id);
  }
  return out;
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

}  // namespace

// ---------------------------------------------------------------------------------------------
// format_of and dispatch

TEST(IoFormat, ExtensionsAreCaseInsensitive) {
  EXPECT_EQ(lode::io::format_of("a/b.obj"), Format::obj);
  EXPECT_EQ(lode::io::format_of("B.PLY"), Format::ply);
  EXPECT_EQ(lode::io::format_of("c.Stl"), Format::stl);
  EXPECT_EQ(lode::io::format_of("d.off"), Format::off);
  EXPECT_EQ(lode::io::format_of("e.CSV"), Format::csv);
  EXPECT_THROW(lode::io::format_of("f.xyz"), lode::InvalidInput);
  EXPECT_THROW(lode::io::format_of("noextension"), lode::InvalidInput);
  EXPECT_NE(message_of([] { lode::io::format_of("model.xyz"); }).find("model.xyz"), std::string::npos);
}

TEST(IoFormat, WrongKindOfFileIsRefused) {
  EXPECT_THROW(read_text("id,x,y,z\na,0,0,0\na,1,1,1\n", Format::csv), lode::InvalidInput);
  EXPECT_THROW(read_lines("OFF\n0 0 0\n", Format::off), lode::InvalidInput);
  EXPECT_THROW(lode::io::write_mesh(tricky_mesh(), "never_written.csv"), lode::InvalidInput);
  Polylines lines;
  lines.begin_polyline();
  lines.add_point(0, 0, 0);
  lines.add_point(1, 0, 0);
  EXPECT_THROW(lode::io::write_polylines(lines, "never_written.ply"), lode::InvalidInput);
  EXPECT_FALSE(fs::exists("never_written.csv"));
}

TEST(IoFormat, EmptyInputNamesTheSource) {
  for (const Format f : {Format::obj, Format::ply, Format::stl, Format::off}) {
    const std::string m = message_of([&] { read_text("", f, "upload-17"); });
    EXPECT_NE(m.find("upload-17"), std::string::npos) << m;
    EXPECT_NE(m.find("empty"), std::string::npos) << m;
  }
  EXPECT_THROW(read_lines("", Format::csv), lode::InvalidInput);
  EXPECT_THROW(read_lines("", Format::obj), lode::InvalidInput);
}

TEST(IoScanner, IntegersAndTheirLimits) {
  auto parse = [](std::string_view t, int64_t& v) {
    const char* end = lode::io::detail::parse_int(t.data(), t.data() + t.size(), v);
    return end == t.data() + t.size();
  };
  int64_t v = 0;
  EXPECT_TRUE(parse("9223372036854775807", v));
  EXPECT_EQ(v, INT64_MAX);
  EXPECT_TRUE(parse("-9223372036854775808", v));
  EXPECT_EQ(v, INT64_MIN);
  EXPECT_TRUE(parse("+000000000000000000000000042", v));
  EXPECT_EQ(v, 42);
  EXPECT_FALSE(parse("9223372036854775808", v));
  EXPECT_FALSE(parse("99999999999999999999", v));
  EXPECT_FALSE(parse("-", v));
  EXPECT_FALSE(parse("+-1", v));
  EXPECT_FALSE(parse("", v));
}

// The readers take a view: bytes just past its end must never be read.
TEST(IoScanner, ReadersStopAtTheEndOfTheView) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 9 9 9\nf 1 2 34";
  EXPECT_EQ(read_text(std::string_view(obj).substr(0, obj.size() - 1), Format::obj).tri,
            (std::vector<uint32_t>{0, 1, 2}));
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 23";
  EXPECT_EQ(read_text(std::string_view(off).substr(0, off.size() - 1), Format::off).tri, (std::vector<uint32_t>{0, 1, 2}));
  const std::string csv = "a,0,0,0\na,1,1,12";
  EXPECT_EQ(read_lines(std::string_view(csv).substr(0, csv.size() - 1), Format::csv).z[1], 1.0);
}

// ---------------------------------------------------------------------------------------------
// round trips

TEST_F(IoTest, RoundTripIsBitExactForObjOffAndPly) {
  const Mesh m = tricky_mesh();
  for (const char* name : {"m.obj", "m.off", "m.ply"}) {
    lode::io::write_mesh(m, path(name));
    expect_bit_identical(m, lode::io::read_mesh(path(name)));
  }
  lode::io::write_mesh(m, path("ascii.ply"), {.binary = false});
  EXPECT_EQ(read_all(path("ascii.ply")).substr(0, 22), "ply\nformat ascii 1.0\nc");
  expect_bit_identical(m, lode::io::read_mesh(path("ascii.ply")));
  EXPECT_NE(read_all(path("m.ply")).find("format binary_little_endian 1.0"), std::string::npos);
}

TEST_F(IoTest, MineCoordinatesSurviveRoundTripsExactly) {
  const Mesh m = mine_mesh();
  // The test only means something if float32 would lose these coordinates.
  ASSERT_NE(static_cast<double>(static_cast<float>(m.x[13])), m.x[13]);
  ASSERT_NE(static_cast<double>(static_cast<float>(m.y[13])), m.y[13]);
  for (const char* name : {"mine.obj", "mine.off", "mine.ply"}) {
    lode::io::write_mesh(m, path(name));
    expect_bit_identical(m, lode::io::read_mesh(path(name)));
  }
  lode::io::write_mesh(m, path("mine_ascii.ply"), {.binary = false});
  expect_bit_identical(m, lode::io::read_mesh(path("mine_ascii.ply")));
}

TEST_F(IoTest, StlRoundTripIsFloatExact) {
  for (const Mesh& m : {mine_mesh(), tricky_mesh()}) {
    Mesh finite = m;
    // 1.79e308 does not fit in float32: STL refuses it (tested below); keep the rest.
    if (m.num_vertices() == 5) finite.z[1] = 1e30;
    const Mesh expected = as_float_welded(finite);
    for (const bool binary : {true, false}) {
      lode::io::write_mesh(finite, path("m.stl"), {.binary = binary});
      const std::string bytes = read_all(path("m.stl"));
      EXPECT_EQ(bytes.starts_with("solid"), !binary);
      if (binary) {
        EXPECT_EQ(bytes.size(), 84 + 50 * finite.num_faces());
      }
      expect_bit_identical(expected, lode::io::read_mesh(path("m.stl")));
    }
  }
}

TEST_F(IoTest, StlWriterRefusesCoordinatesBeyondFloat) {
  const std::string m = message_of([&] { lode::io::write_mesh(tricky_mesh(), path("big.stl")); });
  EXPECT_NE(m.find("float32"), std::string::npos) << m;
  EXPECT_NE(m.find("big.stl"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(path("big.stl")));
}

TEST_F(IoTest, StlWritesUnitNormals) {
  Mesh m;
  m.add_vertex(0, 0, 0);
  m.add_vertex(2, 0, 0);
  m.add_vertex(0, 2, 0);
  m.add_face(0, 1, 2);
  lode::io::write_mesh(m, path("n.stl"));
  const std::string bytes = read_all(path("n.stl"));
  float normal[3];
  std::memcpy(normal, bytes.data() + 84, sizeof normal);
  EXPECT_EQ(normal[0], 0.0f);
  EXPECT_EQ(normal[1], 0.0f);
  EXPECT_EQ(normal[2], 1.0f);
}

TEST_F(IoTest, PolylineRoundTripObjAndCsv) {
  Polylines lines;
  lines.begin_polyline(false);
  lines.add_point(500000.1, 7000000.2, 300.3);
  lines.add_point(500010.123456789, 7000001.5, -0.0);
  lines.add_point(500020.5, 7000002.5, 1e-310);
  lines.begin_polyline(true);
  lines.add_point(0, 0, 0);
  lines.add_point(1, 0, 0);
  lines.add_point(1, 1, 0);
  lines.add_point(0, 1, 0);
  lines.begin_polyline(true);  // a closed polyline of 2 points still reads back closed
  lines.add_point(5, 5, 5);
  lines.add_point(6, 6, 6);
  for (const char* name : {"l.obj", "l.csv"}) {
    lode::io::write_polylines(lines, path(name));
    const Polylines back = lode::io::read_polylines(path(name));
    ASSERT_EQ(back.start, lines.start) << name;
    ASSERT_EQ(back.closed, lines.closed) << name;
    for (std::size_t i = 0; i < lines.num_points(); ++i) {
      EXPECT_TRUE(same_bits(lines.x[i], back.x[i]) && same_bits(lines.y[i], back.y[i]) && same_bits(lines.z[i], back.z[i]))
          << name << " point " << i;
    }
  }
  EXPECT_TRUE(read_all(path("l.csv")).starts_with("id,x,y,z\n0,"));
}

TEST_F(IoTest, WritersRefuseInconsistentMeshes) {
  Mesh bad = tricky_mesh();
  bad.tri.push_back(99);
  bad.tri.push_back(0);
  bad.tri.push_back(1);
  for (const char* name : {"bad.obj", "bad.ply", "bad.stl", "bad.off"}) {
    const std::string m = message_of([&] { lode::io::write_mesh(bad, path(name)); });
    EXPECT_NE(m.find(name), std::string::npos) << m;
    EXPECT_NE(m.find("99"), std::string::npos) << m;
    EXPECT_FALSE(fs::exists(path(name)));
  }
  Mesh nan = mine_mesh();
  nan.y[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(lode::io::write_mesh(nan, path("nan.obj")), lode::InvalidInput);
  Mesh ragged = mine_mesh();
  ragged.z.pop_back();
  EXPECT_THROW(lode::io::write_mesh(ragged, path("ragged.ply")), lode::InvalidInput);
  Polylines one_point;
  one_point.begin_polyline();
  one_point.add_point(1, 2, 3);
  EXPECT_THROW(lode::io::write_polylines(one_point, path("one.csv")), lode::InvalidInput);
  EXPECT_FALSE(fs::exists(path("one.csv")));
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST(IoObj, NegativeIndicesSlashFormsAndPolygons) {
  const Mesh m = read_text(
      "# a comment\r\n"
      "mtllib a.mtl\n"
      "o thing\n"
      "v 0 0 0\n"
      "v 1 0 0 1.0\n"      // optional w
      "v 1 1 0 0.5 0.5 0.5\n"  // vertex colour
      "v 0 1 0\n"
      "vt 0 0\nvn 0 0 1\nvp 0.5\n"
      "g group\ns 1\nusemtl red\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"  // quad -> 2 triangles
      "v 2 0 0\n"
      "f -1//1 -4//1 -3//1\n"    // relative to 5 vertices: 5 2 3
      "f -2/1 -1/1 1/1\n"        // 4 5 1
      "f 1 1 2\n"                // degenerate: kept
      "unknownrecord 1 2 3\n"
      "l 1 2\n",
      Format::obj);
  ASSERT_EQ(m.num_vertices(), 5u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 1, 2, 3, 4, 0, 0, 0, 1}));
  EXPECT_EQ(m.x[4], 2.0);
}

TEST(IoObj, PentagonIsFanTriangulatedAndForwardReferencesWork) {
  const Mesh m = read_text("f 1 2 3 4 5\nv 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\n", Format::obj);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
}

TEST(IoObj, AcceptsPlusSignsExponentsAndNoFinalNewline) {
  const Mesh m = read_text("v +1.5 -2e3 .25\nv 1E+2 0 0\nv 0 1 0\nf 1 2 3", Format::obj);
  EXPECT_EQ(m.x[0], 1.5);
  EXPECT_EQ(m.y[0], -2000.0);
  EXPECT_EQ(m.z[0], 0.25);
  EXPECT_EQ(m.x[1], 100.0);
  EXPECT_EQ(m.num_faces(), 1u);
}

TEST(IoObj, PolylinesFromLRecords) {
  const Polylines p = read_lines(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "l 1 2 3 4 1\n"   // closed: repeated first index dropped
      "l 4/1 3/2\n"     // open
      "l -1 -2 -3\n"    // relative indices
      "f 1 2 3\n",      // faces are ignored by the polyline reader
      Format::obj);
  ASSERT_EQ(p.num_polylines(), 3u);
  EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 4, 6, 9}));
  EXPECT_EQ(p.closed, (std::vector<uint8_t>{1, 0, 0}));
  EXPECT_EQ(p.x[4], 0.0);
  EXPECT_EQ(p.y[4], 1.0);
  EXPECT_EQ(p.y[6], 1.0);  // -1 is vertex 4 (0, 1, 0)
}

// ---------------------------------------------------------------------------------------------
// PLY

namespace {

template <class T>
void put(std::string& out, T value, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

}  // namespace

TEST(IoPly, BigEndianWithExtraPropertiesListsAndElements) {
  for (const bool big : {true, false}) {
    std::string f = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\n"
                    "comment made by hand\n"
                    "obj_info nothing\n"
                    "element vertex 4\n"
                    "property uchar red\n"
                    "property float64 x\n"
                    "property list uint8 int16 weights\n"
                    "property double y\n"
                    "property float z\n"
                    "property ushort flags\n"
                    "element edge 2\n"
                    "property list uchar int pair\n"
                    "property short crease\n"
                    "element face 2\n"
                    "property int8 tag\n"
                    "property list ushort uint16 vertex_index\n"
                    "property list uchar float texcoord\n"
                    "end_header\n";
    const double xs[4] = {500000.125, 500001.0, 500001.0, 500000.0};
    const double ys[4] = {7000000.000001, 7000000.0, 7000001.0, 7000001.0};
    const float zs[4] = {1.5f, -2.0f, 3.25f, 0.0f};
    for (int v = 0; v < 4; ++v) {
      put<uint8_t>(f, 200, big);
      put<double>(f, xs[v], big);
      put<uint8_t>(f, static_cast<uint8_t>(v), big);  // v weights
      for (int k = 0; k < v; ++k) put<int16_t>(f, -7, big);
      put<double>(f, ys[v], big);
      put<float>(f, zs[v], big);
      put<uint16_t>(f, 0xBEEF, big);
    }
    for (int e = 0; e < 2; ++e) {
      put<uint8_t>(f, 2, big);
      put<int32_t>(f, e, big);
      put<int32_t>(f, e + 1, big);
      put<int16_t>(f, 1, big);
    }
    put<int8_t>(f, -1, big);  // a quad
    put<uint16_t>(f, 4, big);
    for (const uint16_t i : {0, 1, 2, 3}) put<uint16_t>(f, i, big);
    put<uint8_t>(f, 2, big);
    put<float>(f, 0.5f, big);
    put<float>(f, 0.5f, big);
    put<int8_t>(f, 2, big);  // a triangle
    put<uint16_t>(f, 3, big);
    for (const uint16_t i : {3, 2, 1}) put<uint16_t>(f, i, big);
    put<uint8_t>(f, 0, big);

    const Mesh m = read_text(f, Format::ply);
    ASSERT_EQ(m.num_vertices(), 4u);
    for (int v = 0; v < 4; ++v) {
      EXPECT_EQ(m.x[v], xs[v]);
      EXPECT_EQ(m.y[v], ys[v]);
      EXPECT_EQ(m.z[v], static_cast<double>(zs[v]));
    }
    EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 3, 2, 1}));
  }
}

TEST(IoPly, FixedLayoutOfEveryScalarType) {
  const char* types[][2] = {{"char", "int8"},   {"uchar", "uint8"}, {"short", "int16"},  {"ushort", "uint16"},
                            {"int", "int32"},   {"uint", "uint32"}, {"float", "float32"}, {"double", "float64"}};
  for (const auto& pair : types) {
    for (const char* type : pair) {
      for (const bool big : {false, true}) {
        std::string f = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                        " 1.0\nelement vertex 3\n";
        for (const char* axis : {"x", "y", "z"}) f += std::string("property ") + type + " " + axis + "\n";
        f += std::string("element face 1\nproperty list ") + type + " " + type + " vertex_indices\nend_header\n";
        const std::string t = type;
        auto value = [&](int v) {
          if (t == "char" || t == "int8") put<int8_t>(f, static_cast<int8_t>(v), big);
          if (t == "uchar" || t == "uint8") put<uint8_t>(f, static_cast<uint8_t>(v), big);
          if (t == "short" || t == "int16") put<int16_t>(f, static_cast<int16_t>(v), big);
          if (t == "ushort" || t == "uint16") put<uint16_t>(f, static_cast<uint16_t>(v), big);
          if (t == "int" || t == "int32") put<int32_t>(f, v, big);
          if (t == "uint" || t == "uint32") put<uint32_t>(f, static_cast<uint32_t>(v), big);
          if (t == "float" || t == "float32") put<float>(f, static_cast<float>(v), big);
          if (t == "double" || t == "float64") put<double>(f, v, big);
        };
        for (int v = 0; v < 3; ++v) {
          value(v + 10);
          value(v + 20);
          value(v + 30);
        }
        if (t == "float" || t == "float32" || t == "double" || t == "float64") {
          EXPECT_THROW(read_text(f, Format::ply), lode::InvalidInput) << type;  // float list counts
          continue;
        }
        value(3);
        value(2);
        value(0);
        value(1);
        const Mesh m = read_text(f, Format::ply);
        ASSERT_EQ(m.num_vertices(), 3u) << type;
        EXPECT_EQ(m.x[2], 12.0) << type;
        EXPECT_EQ(m.y[1], 21.0) << type;
        EXPECT_EQ(m.z[0], 30.0) << type;
        EXPECT_EQ(m.tri, (std::vector<uint32_t>{2, 0, 1})) << type;
      }
    }
  }
}

TEST(IoPly, AsciiWithIntegerCoordinatesCrlfAndPolygons) {
  const Mesh m = read_text(
      "ply\r\nformat ascii 1.0\r\ncomment x\r\nelement vertex 5\r\nproperty int x\r\nproperty int y\r\n"
      "property float z\r\nproperty list uchar int extra\r\nelement face 2\r\nproperty list uchar uint vertex_indices\r\n"
      "property uchar flag\r\nelement material 1\r\nproperty list uchar float colour\r\nend_header\r\n"
      "0 0 0.5 0\r\n1 0 0 2 7 7\r\n1 1 0 0\r\n0 1 0 1 9\r\n2 2 -1e2 0\r\n"
      "4 0 1 2 3 1\r\n3 4 2 1 0\r\n3 0.1 0.2 0.3\r\n",
      Format::ply);
  ASSERT_EQ(m.num_vertices(), 5u);
  EXPECT_EQ(m.z[0], 0.5);
  EXPECT_EQ(m.z[4], -100.0);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 2, 1}));
}

TEST(IoPly, FacesMayComeBeforeVertices) {
  const Mesh m = read_text(
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "3 2 1 0\n0 0 0\n1 0 0\n0 1 0\n",
      Format::ply);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{2, 1, 0}));
  EXPECT_EQ(m.x[1], 1.0);
}

// ---------------------------------------------------------------------------------------------
// STL

TEST(IoStl, AsciiIsWeldedExactlyInOrderOfAppearance) {
  const Mesh m = read_text(
      "solid two\n"
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n"
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\n"
      " FACET NORMAL 0 0 1\n  OUTER LOOP\n   VERTEX -0 0 0\n   VERTEX 1 1 0\n   VERTEX 0 1.00000001 0\n  ENDLOOP\n ENDFACET\n"
      "endsolid two\n"
      "solid second\nfacet normal 0 0 0\nouter loop\nvertex 5 5 5\nvertex 6 5 5\nvertex 6 6 5\nendloop\nendfacet\nendsolid\n",
      Format::stl);
  // -0 differs from 0 in its bits, so it is a separate vertex; 1.00000001 rounds to 1.0f.
  ASSERT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 2, 3, 5, 6, 7}));
  EXPECT_TRUE(std::signbit(m.x[4]));
}

TEST(IoStl, BinaryWhoseHeaderSaysSolidIsReadAsBinary) {
  std::string f = "solid this is really binary";
  f.resize(80, ' ');
  const uint32_t count = 2;
  f.append(reinterpret_cast<const char*>(&count), 4);
  const float corners[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto& c : corners) {
    const float normal[3] = {0, 0, 1};
    f.append(reinterpret_cast<const char*>(normal), 12);
    f.append(reinterpret_cast<const char*>(c), 36);
    f.append(2, '\0');
  }
  const Mesh m = read_text(f, Format::stl);
  EXPECT_EQ(m.num_vertices(), 4u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

// ---------------------------------------------------------------------------------------------
// OFF

TEST(IoOff, VariantsCommentsPolygonsAndColours) {
  const Mesh m = read_text(
      "# leading comment\n"
      "COFF 5 2 0\n"
      "\n"
      "0 0 0 255 0 0 255\n"
      "1 0 0 0 255 0 255  # comment\n"
      "1 1 0 0 0 255 255\n"
      "# comment between vertices\n"
      "0 1 0 1 1 1 1\n"
      "2 2 2 0 0 0 0\n"
      "4 0 1 2 3 0.5 0.5 0.5\n"
      "3  4 3 2\n"
      "\n# trailing comment\n",
      Format::off);
  ASSERT_EQ(m.num_vertices(), 5u);
  EXPECT_EQ(m.x[4], 2.0);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 3, 2}));
  EXPECT_EQ(read_text("NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n", Format::off).num_faces(), 1u);
}

// ---------------------------------------------------------------------------------------------
// CSV polylines

TEST(IoCsv, EverySeparatorWithAndWithoutHeader) {
  const std::string rows[] = {"a{0}0{0}0{0}0\n", "a{0}1{0}0{0}0\n", "a{0}1{0}1{0}0\n", "a{0}0{0}0{0}0\n",  // closed
                              "b{0}5{0}5{0}5\n", "b{0}6{0}5{0}5\n",                                          // open
                              "a{0}9{0}9{0}9\n", "a{0}8{0}9{0}9\n"};  // id a again: another polyline
  for (const char sep : {',', ';', '\t'}) {
    for (const bool header : {true, false}) {
      std::string text = header ? std::string("ID{0}East{0}North{0}RL\n") : std::string();
      for (const auto& r : rows) text += r;
      std::string expanded;
      for (std::size_t i = 0; i < text.size(); ++i) {
        if (text.compare(i, 3, "{0}") == 0) {
          expanded += sep;
          i += 2;
        } else {
          expanded += text[i];
        }
      }
      const Polylines p = read_lines(expanded, Format::csv);
      ASSERT_EQ(p.num_polylines(), 3u) << sep << header;
      EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 3, 5, 7}));
      EXPECT_EQ(p.closed, (std::vector<uint8_t>{1, 0, 0}));
      EXPECT_EQ(p.x[5], 9.0);
    }
  }
}

TEST(IoCsv, QuotesBomCrlfSpacesAndExtraColumns) {
  const Polylines p = read_lines(
      "\xEF\xBB\xBF\"id\",\"x\",\"y\",\"z\",\"note\"\r\n"
      "\"DH-1\", 500000.5 , 7000000.25 ,100,first\r\n"
      "\r\n"
      "\"DH-1\",500001.5,7000001.25,99,second\r\n"
      "DH-2,1,2,3\r\nDH-2,4,5,6",
      Format::csv);
  ASSERT_EQ(p.num_polylines(), 2u);
  EXPECT_EQ(p.start, (std::vector<uint32_t>{0, 2, 4}));
  EXPECT_EQ(p.x[0], 500000.5);
  EXPECT_EQ(p.y[1], 7000001.25);
  EXPECT_EQ(p.z[3], 6.0);
}

TEST(IoCsv, IdsAreComparedAsStrings) {
  // "1" and "01" are different ids even though they are the same number.
  const Polylines p = read_lines("1,0,0,0\n1,1,0,0\n01,2,0,0\n01,3,0,0\n", Format::csv);
  EXPECT_EQ(p.num_polylines(), 2u);
}

// ---------------------------------------------------------------------------------------------
// real samples (../shared/data/real/PROVENANCE.md)

TEST(IoReal, CaseronOff) {
  const Mesh m = lode::io::read_mesh(lode::test::real_path("blastsight/caseron.off"));
  EXPECT_EQ(m.num_vertices(), 12u);
  EXPECT_EQ(m.num_faces(), 20u);
  EXPECT_EQ(m.x[0], -37.911000000007334);
  EXPECT_EQ(m.z[11], 13.303999999999974);
}

TEST_F(IoTest, BabbittMpzStl) {
  const Mesh m = lode::io::read_mesh(lode::test::real_path("babbitt/Mpz.stl"));
  EXPECT_EQ(m.num_faces(), 63749u);
  EXPECT_EQ(m.num_vertices(), 31873u);  // distinct float corners, counted independently
  EXPECT_EQ(m.x[0], 2289334.0);
  EXPECT_EQ(m.y[0], 415258.1875);
  // Through PLY and back changes nothing (double holds every float exactly).
  lode::io::write_mesh(m, path("mpz.ply"));
  expect_bit_identical(m, lode::io::read_mesh(path("mpz.ply")));
  lode::io::write_mesh(m, path("mpz.stl"));
  expect_bit_identical(m, lode::io::read_mesh(path("mpz.stl")));
}

// ---------------------------------------------------------------------------------------------
// malformed corpus: one defect per file, listed in MANIFEST.tsv with where the error must point

namespace {

struct Case {
  std::string file, reader, location, defect;
};

std::vector<Case> manifest() {
  std::ifstream in(data_dir / "malformed" / "MANIFEST.tsv");
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Case c;
    std::getline(fields, c.file, '\t');
    std::getline(fields, c.reader, '\t');
    std::getline(fields, c.location, '\t');
    std::getline(fields, c.defect, '\t');
    cases.push_back(c);
  }
  return cases;
}

}  // namespace

TEST(IoMalformed, EveryFileIsRefusedWithItsLocation) {
  const auto cases = manifest();
  ASSERT_GE(cases.size(), 60u);
  for (const auto& c : cases) {
    const fs::path p = data_dir / "malformed" / c.file;
    std::string message;
    try {
      if (c.reader == "mesh") {
        (void)lode::io::read_mesh(p);
      } else {
        (void)lode::io::read_polylines(p);
      }
      ADD_FAILURE() << c.file << " (" << c.defect << ") was accepted";
      continue;
    } catch (const lode::InvalidInput& e) {
      message = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << c.file << ": not InvalidInput: " << e.what();
      continue;
    }
    std::string expected = p.string();
    if (c.location.starts_with("line ")) {
      expected += ":" + c.location.substr(5) + ":";
    } else if (c.location.starts_with("byte ")) {
      expected += ": " + c.location + ":";
    } else {
      expected += ": ";
    }
    EXPECT_NE(message.find(expected), std::string::npos)
        << c.file << " (" << c.defect << "): expected '" << expected << "' in: " << message;
  }
}

TEST(IoMalformed, EveryFileIsInTheManifest) {
  std::set<std::string> listed;
  for (const auto& c : manifest()) listed.insert(c.file);
  for (const auto& entry : fs::directory_iterator(data_dir / "malformed")) {
    const std::string name = entry.path().filename().string();
    if (name == "MANIFEST.tsv" || name == "generate.py") continue;
    EXPECT_TRUE(listed.count(name)) << name << " is not in MANIFEST.tsv";
  }
}

TEST_F(IoTest, UnreadableFilesAreIoErrors) {
  EXPECT_THROW(lode::io::read_mesh(path("missing.obj")), lode::IoError);
  EXPECT_NE(message_of([&] { lode::io::read_mesh(path("missing.obj")); }).find("missing.obj"), std::string::npos);
  fs::create_directory(path("folder.ply"));
  const std::string m = message_of([&] { lode::io::read_mesh(path("folder.ply")); });
  EXPECT_NE(m.find("folder.ply"), std::string::npos) << m;
  EXPECT_NE(m.find("directory"), std::string::npos) << m;
  EXPECT_THROW(lode::io::read_polylines(path("folder.ply") / "x.csv"), lode::IoError);
  write_all(path("empty.stl"), "");
  EXPECT_THROW(lode::io::read_mesh(path("empty.stl")), lode::InvalidInput);
}

// Truncations and byte flips of valid files: every outcome must be a mesh or InvalidInput, never a
// crash, a hang or another exception (run under the asan preset to check memory safety too).
TEST_F(IoTest, MutatedInputsNeverCrash) {
  const Mesh m = tricky_mesh();
  Mesh stl_mesh = mine_mesh();
  std::vector<std::pair<std::string, Format>> samples;
  for (const char* name : {"s.obj", "s.off", "s.ply"}) {
    lode::io::write_mesh(m, path(name));
    samples.emplace_back(read_all(path(name)), lode::io::format_of(name));
  }
  lode::io::write_mesh(m, path("a.ply"), {.binary = false});
  samples.emplace_back(read_all(path("a.ply")), Format::ply);
  stl_mesh.tri.resize(30);
  lode::io::write_mesh(stl_mesh, path("s.stl"));
  samples.emplace_back(read_all(path("s.stl")), Format::stl);
  lode::io::write_mesh(stl_mesh, path("a.stl"), {.binary = false});
  samples.emplace_back(read_all(path("a.stl")).substr(0, 1500), Format::stl);

  std::mt19937 random(12345);
  const char interesting[] = {'\0', '\n', '\r', ' ', '-', '/', '#', '9', 'e', '.', '\xff', '\x7f'};
  int accepted = 0, refused = 0;
  auto attempt = [&](const std::string& bytes, Format format) {
    try {
      (void)lode::io::read_mesh_bytes(bytes, format, "mutant");
      ++accepted;
    } catch (const lode::InvalidInput& e) {
      ++refused;
      ASSERT_TRUE(std::string(e.what()).starts_with("mutant")) << e.what();
    } catch (const std::exception& e) {
      FAIL() << "unexpected exception: " << e.what();
    }
  };
  for (const auto& [bytes, format] : samples) {
    for (std::size_t n = 0; n < bytes.size(); n += 1 + bytes.size() / 300) attempt(bytes.substr(0, n), format);
    for (int round = 0; round < 1500; ++round) {
      std::string mutant = bytes;
      const int flips = 1 + static_cast<int>(random() % 4);
      for (int k = 0; k < flips; ++k) {
        const std::size_t at = random() % mutant.size();
        mutant[at] = (random() % 2) ? interesting[random() % sizeof interesting] : static_cast<char>(random());
      }
      attempt(mutant, format);
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);

  // Polyline readers too.
  const std::string csv = "id,x,y,z\na,0,0,0\na,1,0,0\na,1,1,0\na,0,0,0\nb,5,5,5\nb,6,6,6\n";
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3 1\nl -1 -2\n";
  for (const auto& [bytes, format] : {std::pair{csv, Format::csv}, std::pair{obj, Format::obj}}) {
    for (int round = 0; round < 2000; ++round) {
      std::string mutant = bytes;
      mutant[random() % mutant.size()] = interesting[random() % sizeof interesting];
      if (round % 3 == 0) mutant.resize(random() % mutant.size());
      try {
        (void)lode::io::read_polylines_bytes(mutant, format, "mutant");
      } catch (const lode::InvalidInput&) {
      } catch (const std::exception& e) {
        FAIL() << "unexpected exception: " << e.what();
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// atomic writing and same-file protection

TEST_F(IoTest, WriteFileAtomicallyReplacesAndLeavesNoTemporaries) {
  const fs::path target = path("out.txt");
  lode::io::write_file_atomically(target, "first");
  EXPECT_EQ(read_all(target), "first");
  ::chmod(target.c_str(), 0640);
  lode::io::write_file_atomically(target, "second, longer");
  EXPECT_EQ(read_all(target), "second, longer");
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  lode::io::write_file_atomically(target, "");
  EXPECT_EQ(read_all(target), "");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST_F(IoTest, WriteFileAtomicallyFailuresAreIoErrorsNamingThePath) {
  const fs::path missing_dir = path("no_such_dir") / "out.obj";
  std::string m = message_of([&] { lode::io::write_file_atomically(missing_dir, "x"); });
  EXPECT_NE(m.find(missing_dir.string()), std::string::npos) << m;
  EXPECT_THROW(lode::io::write_file_atomically(missing_dir, "x"), lode::IoError);

  write_all(path("plain_file"), "x");
  EXPECT_THROW(lode::io::write_file_atomically(path("plain_file") / "out.obj", "x"), lode::IoError);

  // Renaming over a directory fails after the temporary was written: it must be removed.
  fs::create_directory(path("taken.obj"));
  fs::create_directory(path("taken.obj") / "child");
  m = message_of([&] { lode::io::write_mesh(mine_mesh(), path("taken.obj")); });
  EXPECT_NE(m.find("taken.obj"), std::string::npos) << m;
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }

  if (::geteuid() != 0) {  // root ignores permissions
    fs::create_directory(path("locked"));
    fs::permissions(path("locked"), fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(lode::io::write_file_atomically(path("locked") / "out.obj", "x"), lode::IoError);
    fs::permissions(path("locked"), fs::perms::owner_all);
  }
}

// The streamed writers (PLY, STL) write in pieces of about 1 MB: a mesh of several pieces comes
// back exact, and an AtomicFileWriter given up before commit() leaves the old target whole and
// no temporary behind.
TEST_F(IoTest, StreamedWritesAreWholeOrNothing) {
  const Mesh m = lode::generate_orebody({.seed = 3, .triangles = 120000});  // ~3 MB of binary PLY
  for (const char* name : {"big.ply", "big_ascii.ply", "big.stl"}) {
    lode::io::WriteOptions o;
    o.binary = std::string(name) != "big_ascii.ply";
    lode::io::write_mesh(m, path(name), o);
    const Mesh back = lode::io::read_mesh(path(name));
    ASSERT_EQ(back.num_faces(), m.num_faces()) << name;
    if (std::string(name) != "big.stl") {  // STL welds by float position; PLY keeps everything
      EXPECT_EQ(back.x, m.x) << name;
      EXPECT_EQ(back.z, m.z) << name;
      EXPECT_EQ(back.tri, m.tri) << name;
    }
  }
  write_all(path("kept.ply"), "old");
  {
    lode::io::AtomicFileWriter w(path("kept.ply"));
    w.write(std::string(3u << 20, 'x'));
  }  // destroyed without commit, as when an exception unwinds a writer
  EXPECT_EQ(read_all(path("kept.ply")), "old");
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(IoTest, EnsureNotSameFile) {
  write_all(path("in.obj"), "v 0 0 0\n");
  EXPECT_THROW(lode::io::ensure_not_same_file(path("in.obj"), path("in.obj")), lode::InvalidInput);
  EXPECT_THROW(lode::io::ensure_not_same_file(dir_ / "sub" / ".." / "in.obj", path("in.obj")), lode::InvalidInput);
  fs::create_hard_link(path("in.obj"), path("hard.obj"));
  EXPECT_THROW(lode::io::ensure_not_same_file(path("hard.obj"), path("in.obj")), lode::InvalidInput);
  fs::create_symlink(path("in.obj"), path("soft.obj"));
  EXPECT_THROW(lode::io::ensure_not_same_file(path("soft.obj"), path("in.obj")), lode::InvalidInput);
  const std::string m = message_of([&] { lode::io::ensure_not_same_file(path("hard.obj"), path("in.obj")); });
  EXPECT_NE(m.find("hard.obj"), std::string::npos) << m;
  EXPECT_NO_THROW(lode::io::ensure_not_same_file(path("out.obj"), path("in.obj")));
  write_all(path("other.obj"), "v 0 0 0\n");
  EXPECT_NO_THROW(lode::io::ensure_not_same_file(path("other.obj"), path("in.obj")));
}
