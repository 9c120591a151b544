// Open Mining Format: the real samples of ../shared/data/real/omf read (OMF 2 and OMF 1), round
// trips of every mesh and polyline format through OMF 2 bit for bit, the Parquet subset (GZIP,
// dictionary / RLE pages, the hybrid decoder on hand-encoded bytes), malformed inputs, the CLI's
// --element and exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "engine/io/omf_detail.hpp"
#include "lode/check.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"
#include "lode/points.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace lode;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

// The same bits, coordinate by coordinate (operator== on doubles would take -0.0 for 0.0).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Segments a polyline set stands for: consecutive points, plus the closing one.
std::size_t segments(const Polylines& p) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.num_polylines(); ++i) n += p.size(i) - 1 + (p.closed[i] ? 1 : 0);
  return n;
}

std::string expect_invalid(const std::string& bytes, const std::string& name) {
  try {
    (void)io::read_omf_bytes(bytes, name);
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not InvalidInput: " << e.what();
    return {};
  }
  ADD_FAILURE() << "read without an error";
  return {};
}

// `patched` is `good` with bytes of its members changed in place: the same archive with the
// members' CRC-32 recomputed, so the reader gets past the ZIP to the damage inside.
std::string rezip(const std::string& good, const std::string& patched) {
  std::vector<io::detail::ZipInput> members;
  for (const auto& m : io::detail::read_zip(good, "good")) {
    const auto at = static_cast<std::size_t>(m.data.data() - good.data());
    members.push_back({m.name, patched.substr(at, m.data.size())});
  }
  return io::detail::write_zip(members, io::detail::zip_comment(good, "good"));
}

Mesh small_lens() { return test::make_fan_pole_lens(24, 6, 2.0); }

Polylines two_lines() {
  Polylines p;
  p.begin_polyline(false);
  p.add_point(500000.125, 7000000.5, 250.25);
  p.add_point(500010.3, 7000001.7, 251.1);
  p.add_point(500020.9, 7000003.1, 249.75);
  p.begin_polyline(true);
  p.add_point(500000.0, 7000010.0, -0.0);  // a signed zero must keep its sign
  p.add_point(500005.0, 7000015.0, 240.5);
  p.add_point(500000.0, 7000020.0, 241.0);
  p.add_point(499995.5, 7000015.0, 239.5);
  return p;
}

}  // namespace

// ---- the real samples ----

TEST(OmfReal, BunnyEqualsItsObj) {
  const io::OmfProject p = io::read_omf(test::real_path("omf/bunny.omf"));
  ASSERT_EQ(p.surfaces.size(), 1u);
  EXPECT_EQ(p.surfaces[0].name, "Bunny surface");
  EXPECT_EQ(p.version, "Open Mining Format 2.0-beta.1");
  const Mesh& m = p.surfaces[0].mesh;
  ASSERT_EQ(m.num_vertices(), 69634u);
  ASSERT_EQ(m.num_faces(), 69630u);
  const Mesh obj = io::read_mesh(test::real_path("omf/bunny.obj"));
  ASSERT_EQ(obj.num_vertices(), m.num_vertices());
  EXPECT_EQ(obj.tri, m.tri);  // the same faces, in order
  // The OBJ prints two decimals; the OMF holds float32 (about 1e-4 at these magnitudes).
  double worst = 0;
  for (std::size_t i = 0; i < m.num_vertices(); ++i) {
    worst = std::max({worst, std::abs(m.x[i] - obj.x[i]), std::abs(m.y[i] - obj.y[i]), std::abs(m.z[i] - obj.z[i])});
  }
  EXPECT_LE(worst, 0.005 + 2.5e-4);
  // Through the generic reader: the file's only surface.
  std::vector<std::string> warnings;
  io::ReadOptions o;
  o.warnings = &warnings;
  EXPECT_EQ(io::read_mesh(test::real_path("omf/bunny.omf"), o), m);
  EXPECT_TRUE(warnings.empty());
}

TEST(OmfReal, PyramidSurfaceAndOutline) {
  const io::OmfProject p = io::read_omf(test::real_path("omf/pyramid.omf"));
  EXPECT_EQ(p.name, "Pyramid");
  ASSERT_EQ(p.surfaces.size(), 1u);
  ASSERT_EQ(p.line_sets.size(), 1u);
  EXPECT_EQ(p.surfaces[0].name, "Pyramid surface");
  EXPECT_EQ(p.surfaces[0].mesh.num_vertices(), 5u);
  EXPECT_EQ(p.surfaces[0].mesh.num_faces(), 6u);
  EXPECT_EQ(p.line_sets[0].name, "Pyramid outline");
  const Polylines& l = p.line_sets[0].lines;
  EXPECT_EQ(segments(l), 8u);  // the base square (closed) and four edges up to the apex
  ASSERT_GE(l.num_polylines(), 1u);
  EXPECT_EQ(l.closed[0], 1);
  EXPECT_EQ(l.size(0), 4u);
  EXPECT_TRUE(p.skipped.empty());
  // The mesh reader takes the surface, the polyline reader the outline; each warns of the other.
  std::vector<std::string> w;
  io::ReadOptions o;
  o.warnings = &w;
  EXPECT_EQ(io::read_mesh(test::real_path("omf/pyramid.omf"), o), p.surfaces[0].mesh);
  EXPECT_EQ(io::read_polylines(test::real_path("omf/pyramid.omf"), o), l);
  EXPECT_EQ(w.size(), 2u);
}

TEST(OmfReal, OneOfEverythingReadsThreeGeometriesAndSkipsFive) {
  const io::OmfProject p = io::read_omf(test::real_path("omf/one_of_everything.omf"));
  EXPECT_EQ(p.name, "One of everything");
  // Surface, LineSet and PointSet, the Composite's children included.
  ASSERT_EQ(p.surfaces.size(), 3u);
  EXPECT_EQ(p.surfaces[0].name, "Pyramid surface");
  EXPECT_EQ(p.surfaces[1].name, "Composite/Cube faces");
  EXPECT_EQ(p.surfaces[2].name, "Textured");
  EXPECT_EQ(p.surfaces[1].mesh.num_faces(), 12u);
  ASSERT_EQ(p.line_sets.size(), 2u);
  EXPECT_EQ(p.line_sets[0].name, "Pyramid lines");
  ASSERT_EQ(p.point_sets.size(), 1u);
  EXPECT_EQ(p.point_sets[0].name, "Pyramid points");
  EXPECT_EQ(p.point_sets[0].points.size(), 5u);
  const std::vector<std::string> skipped{"Pyramid grid surface (GridSurface)", "Regular block model (BlockModel)",
                                         "Tensor block model (BlockModel)",
                                         "Sub-blocked block model, regular (BlockModel)",
                                         "Sub-blocked block model, free-form (BlockModel)"};
  EXPECT_EQ(p.skipped, skipped);
  // A warning names each skipped element and each attribute left out.
  for (const char* s : {"Pyramid grid surface", "Regular block model", "attribute 'Numbers'"}) {
    EXPECT_TRUE(std::any_of(p.warnings.begin(), p.warnings.end(), [&](const std::string& w) { return w.find(s) != std::string::npos; }))
        << s;
  }
  // Several surfaces: read_mesh wants --element, and its error lists them.
  try {
    (void)io::read_mesh(test::real_path("omf/one_of_everything.omf"));
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("one_of_everything.omf"), std::string::npos) << m;
    EXPECT_NE(m.find("'Composite/Cube faces'"), std::string::npos) << m;
  }
  io::ReadOptions o;
  o.element = "Composite/Cube faces";
  EXPECT_EQ(io::read_mesh(test::real_path("omf/one_of_everything.omf"), o), p.surfaces[1].mesh);
  o.element = "#3";
  EXPECT_EQ(io::read_mesh(test::real_path("omf/one_of_everything.omf"), o), p.surfaces[2].mesh);
  o.element = "no such";
  EXPECT_THROW(io::read_mesh(test::real_path("omf/one_of_everything.omf"), o), InvalidInput);
  // The point set as points (snap --points, model --points).
  const PointSet pts = io::read_points(test::real_path("omf/one_of_everything.omf"));
  EXPECT_EQ(pts.x, p.point_sets[0].points.x);
  EXPECT_EQ(pts.z, p.point_sets[0].points.z);
  EXPECT_THROW(io::read_points(test::real_path("omf/bunny.omf")), InvalidInput);
}

TEST(OmfReal, Omf1FilesWithTheirElementNames) {
  const io::OmfProject a = io::read_omf(test::real_path("omf/plane_surface.omf"));
  EXPECT_EQ(a.version, "OMF-v0.9.0");
  EXPECT_EQ(a.name, "Plane surface");
  ASSERT_EQ(a.surfaces.size(), 1u);
  EXPECT_EQ(a.surfaces[0].name, "plane");
  EXPECT_EQ(a.surfaces[0].mesh.num_vertices(), 90u);
  EXPECT_EQ(a.surfaces[0].mesh.num_faces(), 144u);
  ASSERT_EQ(a.elements.size(), 1u);
  EXPECT_EQ(a.elements[0].first, "plane");
  EXPECT_EQ(a.elements[0].second, "Surface");
  validate_mesh(a.surfaces[0].mesh);

  const io::OmfProject b = io::read_omf(test::real_path("omf/test_proj.omf"));
  EXPECT_EQ(b.version, "OMF-v0.9.0");
  ASSERT_EQ(b.elements.size(), b.surfaces.size() + b.line_sets.size() + b.point_sets.size() + b.skipped.size());
  ASSERT_GE(b.surfaces.size(), 2u);
  for (std::size_t i = 0; i < b.surfaces.size(); ++i) {
    EXPECT_EQ(b.surfaces[i].name, b.elements[i].first);  // the file's names (empty in this sample)
    EXPECT_GT(b.surfaces[i].mesh.num_faces(), 0u);
    validate_mesh(b.surfaces[i].mesh);
  }
}

// ---- round trips through OMF 2, bit for bit ----

TEST(OmfRoundTrip, EveryMeshFormat) {
  test::TempDir dir;
  const Mesh lens = small_lens();
  for (const std::string ext : {"obj", "ply", "stl", "off", "ts", "dxf", "dtm"}) {
    SCOPED_TRACE(ext);
    const fs::path in = dir / ("in." + ext);
    io::write_mesh(lens, in);
    const Mesh m = io::read_mesh(in);  // what the format holds
    const fs::path omf = dir / ("via_" + ext + ".omf");
    io::write_mesh(m, omf);
    const Mesh back = io::read_mesh(omf);
    EXPECT_EQ(back.tri, m.tri);
    EXPECT_TRUE(same_bits(back.x, m.x) && same_bits(back.y, m.y) && same_bits(back.z, m.z));
  }
}

TEST(OmfRoundTrip, EveryPolylineFormat) {
  test::TempDir dir;
  const Polylines lines = two_lines();
  for (const std::string ext : {"obj", "csv", "pl", "dxf", "str", "gmt"}) {
    SCOPED_TRACE(ext);
    const fs::path in = dir / ("in." + ext);
    io::write_polylines(lines, in);
    const Polylines p = io::read_polylines(in);
    const fs::path omf = dir / ("via_" + ext + ".omf");
    io::write_polylines(p, omf);
    const Polylines back = io::read_polylines(omf);
    EXPECT_EQ(back, p);
    EXPECT_TRUE(same_bits(back.x, p.x) && same_bits(back.y, p.y) && same_bits(back.z, p.z));
  }
}

TEST(OmfRoundTrip, ProjectOfEveryKindAndDeterministicBytes) {
  io::OmfProject p;
  p.name = "Lode test";
  p.description = "two surfaces, a line set and points";
  p.surfaces.push_back({"lens", "generated", small_lens()});
  p.surfaces.push_back({"box", "", test::make_box(0, 0, 0, 1, 2, 3)});
  p.line_sets.push_back({"lines", "", two_lines()});
  PointSet pts;
  pts.x = {1.5, 2.5};
  pts.y = {3.5, 4.5};
  pts.z = {-1.0, 7e6};
  p.point_sets.push_back({"contacts", "", pts});
  const std::string bytes = io::write_omf_bytes(p, "mem.omf");
  EXPECT_EQ(io::write_omf_bytes(p, "mem.omf"), bytes);
  EXPECT_EQ(bytes.substr(bytes.size() - 22), "Open Mining Format 2.0");
  const io::OmfProject q = io::read_omf_bytes(bytes, "mem.omf");
  EXPECT_EQ(q.name, p.name);
  EXPECT_EQ(q.description, p.description);
  ASSERT_EQ(q.surfaces.size(), 2u);
  EXPECT_EQ(q.surfaces[0].name, "lens");
  EXPECT_EQ(q.surfaces[0].description, "generated");
  EXPECT_EQ(q.surfaces[0].mesh, p.surfaces[0].mesh);
  EXPECT_EQ(q.surfaces[1].mesh, p.surfaces[1].mesh);
  ASSERT_EQ(q.line_sets.size(), 1u);
  EXPECT_EQ(q.line_sets[0].lines, p.line_sets[0].lines);
  ASSERT_EQ(q.point_sets.size(), 1u);
  EXPECT_EQ(q.point_sets[0].points.x, pts.x);
  EXPECT_EQ(q.point_sets[0].points.z, pts.z);
}

// Files for the independent Python check (omf_python_check in ctest runs after this test).
TEST(OmfRoundTrip, WritesFilesForThePythonCheck) {
  const fs::path dir = fs::path(LODE_OMF_CHECK_DIR);
  fs::create_directories(dir);
  io::write_mesh(small_lens(), dir / "lens.omf");
  io::write_polylines(two_lines(), dir / "lines.omf");
  EXPECT_TRUE(fs::exists(dir / "lens.omf"));
}

// ---- the Parquet subset ----

TEST(Parquet, RleHybridOnHandEncodedBytes) {
  // Bit width 2: a bit-packed group of 8 (header 1<<1|1) holding 0,1,2,1,0,0,0,0 (LSB first:
  // 0b01'10'01'00 = 0x64, then 0x00), then an RLE run of 4 threes (header 4<<1, one value byte).
  const std::string bytes{'\x03', '\x64', '\x00', '\x08', '\x03'};
  std::vector<uint32_t> out;
  io::detail::decode_rle_hybrid(bytes, 2, 12, out, "hand");
  EXPECT_EQ(out, (std::vector<uint32_t>{0, 1, 2, 1, 0, 0, 0, 0, 3, 3, 3, 3}));
  EXPECT_THROW(io::detail::decode_rle_hybrid(bytes, 2, 13, out, "hand"), InvalidInput);  // runs out
}

TEST(Parquet, DictionaryAndGzipPagesReadBack) {
  const std::vector<double> x{1.5, -2.25, 1.5, 1.5, 7e6, -2.25, 0.0, 1.5, 3.0, 3.0, 1.5};
  const std::vector<double> y(x.rbegin(), x.rend());
  for (const bool gzip : {false, true}) {
    for (const bool dictionary : {false, true}) {
      io::detail::ParquetWriteOptions o;
      o.gzip = gzip;
      o.dictionary = dictionary;
      const std::string f = io::detail::write_parquet_doubles({"x", "y"}, {&x, &y}, o);
      const auto cols = io::detail::read_parquet(f, 100, "t.parquet");
      ASSERT_EQ(cols.size(), 2u);
      EXPECT_EQ(cols[0].real, x) << gzip << dictionary;
      EXPECT_EQ(cols[1].real, y);
      const std::vector<std::vector<uint32_t>> ab{{0, 4000000000u, 7, 7, 7, 7, 7, 7, 7, 1}, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}};
      const std::string g = io::detail::write_parquet_uint32({"a", "b"}, ab, o);
      const auto ints = io::detail::read_parquet(g, 100, "t.parquet");
      ASSERT_EQ(ints.size(), 2u);
      EXPECT_EQ(ints[0].integer, (std::vector<int64_t>{0, 4000000000, 7, 7, 7, 7, 7, 7, 7, 1}));  // unsigned
      EXPECT_EQ(ints[1].integer.back(), 10);
    }
  }
}

// ---- malformed inputs: InvalidInput naming the file and the element or member ----

TEST(OmfMalformed, InvalidInputNamingWhatIsWrong) {
  const std::string good = io::write_omf_bytes([] {
    io::OmfProject p;
    p.surfaces.push_back({"lens", "", small_lens()});
    return p;
  }(), "x");
  // Truncations at many places: always InvalidInput, never a crash or another exception.
  for (std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{100}, good.size() / 2, good.size() - 30, good.size() - 1}) {
    const std::string m = expect_invalid(good.substr(0, cut), "cut.omf");
    EXPECT_NE(m.find("cut.omf"), std::string::npos) << m;
  }
  // An unsupported codec (SNAPPY) in the vertex array's column chunk: named, with the column.
  {
    std::string bad = good;
    const std::string pattern = std::string("\x19\x18\x01x\x15\x00", 6);
    const std::size_t at = bad.find(pattern);
    ASSERT_NE(at, std::string::npos);
    bad[at + 5] = '\x02';
    const std::string m = expect_invalid(rezip(good, bad), "codec.omf");
    EXPECT_NE(m.find("SNAPPY"), std::string::npos) << m;
    EXPECT_NE(m.find("element 'lens'"), std::string::npos) << m;
    EXPECT_NE(m.find("column 'x'"), std::string::npos) << m;
  }
  // An unsupported encoding (DELTA_BINARY_PACKED) in the first data page.
  {
    std::string bad = good;
    const std::size_t page = bad.find("PAR1") + 4;  // the first page header of 1.parquet
    const std::size_t sub = bad.find('\x2c', page);  // field 5, the data page header struct
    ASSERT_NE(sub, std::string::npos);
    std::size_t p = sub + 2;  // past 0x15, the num_values varint
    while (static_cast<unsigned char>(bad[p]) & 0x80) ++p;
    ++p;
    ASSERT_EQ(bad.substr(p, 2), std::string("\x15\x00", 2));
    bad[p + 1] = '\x0a';  // zigzag(5)
    const std::string m = expect_invalid(rezip(good, bad), "enc.omf");
    EXPECT_NE(m.find("DELTA_BINARY_PACKED"), std::string::npos) << m;
  }
  // A triangle index out of range: named with the element.
  {
    Mesh m = small_lens();
    io::OmfProject p;
    p.surfaces.push_back({"s", "", m});
    std::string bytes = io::write_omf_bytes(p, "x");
    // 2.parquet holds the triangles: raise the first index to the vertex count.
    const std::size_t tri = bytes.find("PAR1", bytes.find("2.parquet")) ;
    ASSERT_NE(tri, std::string::npos);
    std::size_t page = tri + 4;
    const std::size_t sub = bytes.find('\x2c', page);
    std::size_t q = sub + 2;
    while (static_cast<unsigned char>(bytes[q]) & 0x80) ++q;
    q += 1 + 6 + 2;  // the varint's last byte, encoding and the two level encodings, the two stops
    const auto nv = static_cast<uint32_t>(m.num_vertices());
    const char v[4] = {static_cast<char>(nv & 0xff), static_cast<char>((nv >> 8) & 0xff), static_cast<char>((nv >> 16) & 0xff),
                       static_cast<char>(nv >> 24)};
    bytes.replace(q, 4, v, 4);
    const std::string msg = expect_invalid(rezip(io::write_omf_bytes(p, "x"), bytes), "range.omf");
    EXPECT_NE(msg.find("element 's'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  }
  // A damaged byte in a stored member: caught by its CRC-32, the member named.
  {
    std::string bad = good;
    bad[bad.find("PAR1") + 40] ^= 0x10;
    const std::string m = expect_invalid(bad, "crc.omf");
    EXPECT_NE(m.find("member '1.parquet'"), std::string::npos) << m;
    EXPECT_NE(m.find("CRC"), std::string::npos) << m;
  }
  // Not an OMF at all; OMF 1 with a bad JSON offset.
  EXPECT_NE(expect_invalid("hello world", "x.omf").find("not an OMF"), std::string::npos);
  std::string omf1(60, '\0');
  omf1[0] = '\x84', omf1[1] = '\x83', omf1[2] = '\x82', omf1[3] = '\x81';
  omf1[52] = '\x7f';
  EXPECT_NE(expect_invalid(omf1, "v1.omf").find("v1.omf"), std::string::npos);
  // OMF 1 real file truncated before its JSON ends, and with a corrupt zlib array.
  const std::string real1 = read_all(test::real_path("omf/plane_surface.omf"));
  expect_invalid(real1.substr(0, real1.size() - 10), "trunc1.omf");
  std::string corrupt = real1;
  // The plane's vertices: the Vector3Array at byte 2319 (280 bytes), as the file's JSON says.
  for (std::size_t k = 2325; k < 2400; ++k) corrupt[k] = static_cast<char>(corrupt[k] ^ 0x5a);
  const std::string m = expect_invalid(corrupt, "z1.omf");
  EXPECT_NE(m.find("z1.omf: element 'plane'"), std::string::npos) << m;
}

// ---- the CLI ----

TEST(OmfCli, ConvertElementAndExitCodes) {
  test::TempDir dir;
  const std::string everything = test::real_path("omf/one_of_everything.omf").string();
  // Several surfaces without --element: exit 2 listing them, nothing written.
  auto r = test::run_lode({"convert", everything, (dir / "a.obj").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("'Textured'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "a.obj"));
  // --element picks one; the skipped elements are warned about on stderr.
  r = test::run_lode({"convert", everything, (dir / "a.obj").string(), "--element", "Pyramid surface"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Regular block model"), std::string::npos) << r.err;
  EXPECT_EQ(io::read_mesh(dir / "a.obj").num_faces(), 6u);
  // Every command's --out writes OMF; check reads it back.
  r = test::run_lode({"convert", test::real_path("omf/bunny.omf").string(), (dir / "b.omf").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = test::run_lode({"repair", "--mesh", (dir / "b.omf").string(), "--out", (dir / "c.omf").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = test::run_lode({"check", "--mesh", (dir / "c.omf").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // A malformed OMF: exit 2, the file named, nothing written.
  const std::string good = read_all(dir / "b.omf");
  write_all(dir / "bad.omf", good.substr(0, good.size() / 2));
  r = test::run_lode({"convert", (dir / "bad.omf").string(), (dir / "bad.ply").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.omf"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "bad.ply"));
  // Polylines through OMF by the CLI.
  r = test::run_lode({"convert", test::real_path("omf/pyramid.omf").string(), (dir / "outline.csv").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = test::run_lode({"convert", (dir / "outline.csv").string(), (dir / "outline.omf").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_polylines(dir / "outline.omf"), io::read_polylines(dir / "outline.csv"));
  // An OMF of line sets only converts as polylines to a format that holds both, without --lines.
  r = test::run_lode({"convert", (dir / "outline.omf").string(), (dir / "outline.vtp").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_polylines(dir / "outline.vtp"), io::read_polylines(dir / "outline.csv"));
}

// ---- units: what the file says (GOCAD AXIS_UNIT, OMF units), --units, into reports and views ----

TEST(Units, FromTheFileIntoReportsAndTheView) {
  test::TempDir dir;
  EXPECT_EQ(io::normalise_length_unit("Metres"), "m");
  EXPECT_EQ(io::normalise_length_unit("\"ft\""), "ft");
  EXPECT_EQ(io::normalise_length_unit("furlong"), "");
  // GOCAD: the first AXIS_UNIT.
  const Mesh box = test::make_box(0, 0, 0, 10, 10, 10);
  io::write_mesh(box, dir / "box.ts");
  EXPECT_EQ(io::length_unit_of(dir / "box.ts"), "m");  // Lode's writer says metres
  std::string ts = read_all(dir / "box.ts");
  const std::size_t at = ts.find("AXIS_UNIT");
  ASSERT_NE(at, std::string::npos);
  ts.replace(at, ts.find('\n', at) - at, "AXIS_UNIT \"ft\" \"ft\" \"ft\"");
  write_all(dir / "feet.ts", ts);
  EXPECT_EQ(io::length_unit_of(dir / "feet.ts"), "ft");
  EXPECT_EQ(io::length_unit_of(dir / "box.ply"), "");
  // OMF: the project's units, written in OMF 2 metadata and read back.
  io::OmfProject p;
  p.units = "feet";
  p.surfaces.push_back({"box", "", box});
  io::write_omf(p, dir / "feet.omf");
  EXPECT_EQ(io::read_omf(dir / "feet.omf").units, "feet");
  EXPECT_EQ(io::length_unit_of(dir / "feet.omf"), "ft");
  EXPECT_EQ(io::length_unit_of(test::real_path("omf/bunny.omf")), "");
  // Reports say the unit: the file's, or --units.
  for (const std::string in : {"feet.ts", "feet.omf"}) {
    auto r = test::run_lode({"check", "--mesh", (dir / in).string(), "--report", (dir / "r.json").string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(read_all(dir / "r.json").find("\"units\": \"ft\""), std::string::npos) << in;
  }
  auto r = test::run_lode({"check", "--mesh", (dir / "feet.ts").string(), "--report", (dir / "r.json").string(),
                           "--units", "m", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_all(dir / "r.json").find("\"units\": \"m\""), std::string::npos);
  // convert to OMF keeps the unit.
  r = test::run_lode({"convert", (dir / "feet.ts").string(), (dir / "feet2.omf").string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::length_unit_of(dir / "feet2.omf"), "ft");
  EXPECT_EQ(io::read_mesh(dir / "feet2.omf"), io::read_mesh(dir / "feet.ts"));
  r = test::run_lode({"check", "--mesh", (dir / "feet.ts").string(), "--units", "yd"});
  EXPECT_EQ(r.exit_code, 2);
  // The view's metadata carries the unit its legend shows.
  r = test::run_lode({"view", "--mesh", (dir / "feet.omf").string(), "--out", (dir / "v.html").string(), "--quiet"});
  if (r.exit_code == 0) {
    EXPECT_NE(read_all(dir / "v.html").find("\"units\":\"ft\""), std::string::npos);
  } else {
    EXPECT_NE(r.err.find("viewer"), std::string::npos) << r.err;  // a build without the viewer
  }
}

// ---- lode batch: OMF in and out, the element as a job parameter ----

TEST(OmfCli, BatchJobsReadAndWriteOmf) {
  test::TempDir dir;
  const std::string everything = test::real_path("omf/one_of_everything.omf").string();
  const std::string manifest = R"({"jobs": [
    {"command": "convert", "params": {"input": ")" + everything + R"(", "output": ")" + (dir / "t.omf").string() +
                               R"(", "element": "Textured"}},
    {"command": "check", "params": {"mesh": ")" + everything + R"(", "element": "Composite/Cube faces"}},
    {"command": "check", "params": {"mesh": ")" + everything + R"("}}]})";
  write_all(dir / "m.json", manifest);
  const auto r = test::run_lode({"batch", (dir / "m.json").string(), "--summary", (dir / "s.json").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;  // the third job fails: several surfaces and no element
  EXPECT_NE(r.err.find("job 2 (check) failed, exit 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 ok"), std::string::npos) << r.err;
  const io::OmfProject all = io::read_omf(everything);
  EXPECT_EQ(io::read_mesh(dir / "t.omf"), all.surfaces[2].mesh);
}

// --element over a command's inputs: each OMF input reads the named elements of its kind, and
// a name that no input read is an error (exit 2, what the files hold listed), nothing written.
TEST(OmfCli, ElementPicksByKindAcrossInputs) {
  test::TempDir dir;
  const std::string pyramid = test::real_path("omf/pyramid.omf").string();
  const std::string everything = test::real_path("omf/one_of_everything.omf").string();
  // One file, two kinds: the only surface as the mesh, the named line set as the lines.
  auto r = test::run_lode({"snap", "--mesh", pyramid, "--lines", pyramid, "--element", "Pyramid outline", "--out",
                           (dir / "s.obj").string(), "--report", (dir / "s.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  io::ReadOptions outline;
  outline.element = "Pyramid outline";
  const std::string lines_total = "\"lines\": {\n    \"total\": " +
                                  std::to_string(io::read_polylines(pyramid, outline).num_polylines()) + ",";
  EXPECT_NE(test::read_text(dir / "s.json").find(lines_total), std::string::npos) << lines_total;
  // Two names, two kinds, one file: a mesh and lines of one_of_everything.
  r = test::run_lode({"update", "--mesh", everything, "--lines", everything, "--element", "Pyramid surface", "--element",
                      "Pyramid lines", "--out", (dir / "u.ply").string(), "--quiet"});
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  // A misspelt surface: named in the error with the file's elements.
  r = test::run_lode({"check", "--mesh", everything, "--element", "Pyramid surfac"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("'Pyramid surfac' names none of the surfaces"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'Composite/Cube faces'"), std::string::npos) << r.err;
  // A name of a kind the command does not read.
  r = test::run_lode({"check", "--mesh", everything, "--element", "Pyramid surface", "--element", "Pyramid points"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--element 'Pyramid points': no input read an element so named"), std::string::npos) << r.err;
  // reconstruct and loft take it too (they did not before).
  r = test::run_lode({"reconstruct", "--mesh", everything, "--element", "Composite/Cube faces", "--edge", "0.2", "--out",
                      (dir / "cube.ply").string(), "--quiet"});
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  EXPECT_TRUE(fs::exists(dir / "cube.ply"));
  r = test::run_lode({"loft", "--lines", everything, "--element", "Nope", "--out", (dir / "loft.ply").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir / "loft.ply"));
  // lode batch: a name or a list.
  const std::string manifest = R"({"jobs": [
    {"command": "check", "params": {"mesh": ")" + everything + R"(", "element": ["Pyramid surface"]}},
    {"command": "snap", "params": {"mesh": ")" + pyramid + R"(", "lines": ")" + pyramid + R"(",
      "element": "Pyramid outline", "out": ")" + (dir / "bs.obj").string() + R"("}},
    {"command": "check", "params": {"mesh": ")" + everything + R"(", "element": "Nope"}}]})";
  write_all(dir / "m.json", manifest);
  r = test::run_lode({"batch", (dir / "m.json").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("job 2 (check) failed, exit 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 ok"), std::string::npos) << r.err;
  EXPECT_EQ(io::read_mesh(dir / "bs.obj"), io::read_mesh(dir / "s.obj"));
}
