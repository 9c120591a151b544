// VTK XML: .vtp written (raw and base64 appended) and read back bit for bit, meshes and
// polylines (closed ones too), .vtu written, hand-written ASCII and inline-binary PolyData read,
// point data, malformed files, and `lode update --displacement-field`.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "lode/error.hpp"
#include "lode/io.hpp"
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

Polylines some_lines() {
  Polylines p;
  p.begin_polyline(false);
  p.add_point(500000.125, 7000000.5, 250.25);
  p.add_point(500010.3, 7000001.7, 251.1);
  p.begin_polyline(true);
  p.add_point(1, 2, 3);
  p.add_point(4, 5, 6.5);
  p.add_point(7, 8.25, 9);
  return p;
}

std::string invalid_message(const std::string& bytes, bool mesh) {
  try {
    if (mesh) (void)io::read_mesh_bytes(bytes, io::Format::vtp, "bad.vtp");
    else (void)io::read_polylines_bytes(bytes, io::Format::vtp, "bad.vtp");
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not InvalidInput: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no error";
  return {};
}

}  // namespace

TEST(Vtk, MeshRoundTripRawAndBase64) {
  test::TempDir dir;
  const Mesh m = test::make_fan_pole_lens(30, 8, 2.0);
  for (const bool binary : {true, false}) {
    io::WriteOptions w;
    w.binary = binary;
    io::write_mesh(m, dir / "m.vtp", w);
    EXPECT_EQ(io::read_mesh(dir / "m.vtp"), m) << binary;
    const std::string text = read_all(dir / "m.vtp");
    EXPECT_NE(text.find(binary ? "encoding=\"raw\"" : "encoding=\"base64\""), std::string::npos);
    io::write_mesh(m, dir / "m2.vtp", w);
    EXPECT_EQ(read_all(dir / "m2.vtp"), text);  // deterministic bytes
  }
  io::write_mesh(m, dir / "m.vtu");
  const std::string vtu = read_all(dir / "m.vtu");
  EXPECT_NE(vtu.find("type=\"UnstructuredGrid\""), std::string::npos);
  EXPECT_NE(vtu.find("NumberOfCells=\"" + std::to_string(m.num_faces()) + "\""), std::string::npos);
  EXPECT_THROW(io::read_mesh(dir / "m.vtu"), InvalidInput);  // written, not read
}

TEST(Vtk, PolylinesRoundTripWithClosedLines) {
  test::TempDir dir;
  const Polylines p = some_lines();
  for (const bool binary : {true, false}) {
    io::WriteOptions w;
    w.binary = binary;
    io::write_polylines(p, dir / "l.vtp", w);
    EXPECT_EQ(io::read_polylines(dir / "l.vtp"), p);
  }
  io::write_polylines(p, dir / "l.vtu");
  EXPECT_NE(read_all(dir / "l.vtu").find("NumberOfCells=\"2\""), std::string::npos);
  // Every mesh and polyline format through .vtp, bit for bit.
  const Mesh lens = test::make_fan_pole_lens(20, 6, 2.0);
  for (const std::string ext : {"obj", "ply", "stl", "off", "ts", "dxf", "omf"}) {
    io::write_mesh(lens, dir / ("a." + ext));
    const Mesh m = io::read_mesh(dir / ("a." + ext));
    io::write_mesh(m, dir / "a.vtp");
    EXPECT_EQ(io::read_mesh(dir / "a.vtp"), m) << ext;
  }
  for (const std::string ext : {"obj", "csv", "pl", "dxf", "str", "gmt", "omf"}) {
    io::write_polylines(p, dir / ("b." + ext));
    const Polylines q = io::read_polylines(dir / ("b." + ext));
    io::write_polylines(q, dir / "b.vtp");
    EXPECT_EQ(io::read_polylines(dir / "b.vtp"), q) << ext;
  }
}

TEST(Vtk, HandWrittenAsciiAndInlineBinary) {
  // A quad (fan-triangulated) and a triangle, ASCII, UInt32 headers by default.
  const std::string ascii = R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints="5" NumberOfPolys="2">
      <Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">
        0 0 0  1 0 0  1 1 0  0 1 0  0.5 0.5 1
      </DataArray></Points>
      <Polys>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3 0 1 4</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">4 7</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)";
  const Mesh m = io::read_mesh_bytes(ascii, io::Format::vtp, "ascii.vtp");
  EXPECT_EQ(m.num_vertices(), 5u);
  EXPECT_EQ(m.tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 4}));
  EXPECT_EQ(m.z[4], 1.0);
  // Inline binary (base64 of a UInt32 byte count, then of the data): offsets [3] as Int32.
  // "DAAAAA==" = 12 (three Int32), "AAAAAAEAAAACAAAA" = 0 1 2; "BAAAAA==" = 4, "AwAAAA==" = 3.
  const std::string binary = R"(<VTKFile type="PolyData" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints="3" NumberOfPolys="1">
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points>
<Polys><DataArray type="Int32" Name="connectivity" format="binary">DAAAAA==AAAAAAEAAAACAAAA</DataArray>
<DataArray type="Int32" Name="offsets" format="binary">BAAAAA==AwAAAA==</DataArray></Polys>
</Piece></PolyData></VTKFile>)";
  EXPECT_EQ(io::read_mesh_bytes(binary, io::Format::vtp, "b64.vtp").tri, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(Vtk, MalformedFilesAndPointData) {
  const Mesh m = test::make_box(0, 0, 0, 1, 1, 1);
  test::TempDir dir;
  io::write_mesh(m, dir / "box.vtp");
  const std::string good = read_all(dir / "box.vtp");
  for (std::size_t cut : {std::size_t{10}, good.size() / 3, good.size() / 2, good.size() - 40}) {
    const std::string msg = invalid_message(good.substr(0, cut), true);
    EXPECT_NE(msg.find("bad.vtp"), std::string::npos) << msg;
  }
  std::string compressed = good;
  compressed.insert(compressed.find("header_type"), "compressor=\"vtkZLibDataCompressor\" ");
  EXPECT_NE(invalid_message(compressed, true).find("vtkZLibDataCompressor"), std::string::npos);
  EXPECT_NE(invalid_message(good, false).find("no lines"), std::string::npos);
  std::string out_of_range = good;
  const std::size_t polys = out_of_range.find("NumberOfPoints=\"8\"");
  ASSERT_NE(polys, std::string::npos);
  out_of_range.replace(polys, 18, "NumberOfPoints=\"7\"");
  EXPECT_NE(invalid_message(out_of_range, true).find("out of range"), std::string::npos);
  // Point data: written to VTK only, one value per vertex.
  io::WriteOptions w;
  w.point_data.push_back({"d", std::vector<double>(m.num_vertices(), 0.5)});
  io::write_mesh(m, dir / "pd.vtp", w);
  EXPECT_NE(read_all(dir / "pd.vtp").find("Name=\"d\""), std::string::npos);
  EXPECT_EQ(io::read_mesh(dir / "pd.vtp"), m);
  EXPECT_THROW(io::write_mesh(m, dir / "pd.ply", w), InvalidInput);
  EXPECT_FALSE(fs::exists(dir / "pd.ply"));
  w.point_data[0].values.pop_back();
  EXPECT_THROW(io::write_mesh(m, dir / "short.vtp", w), InvalidInput);
  EXPECT_FALSE(fs::exists(dir / "short.vtp"));
}

TEST(VtkCli, UpdateWritesTheDisplacementField) {
  test::TempDir dir;
  auto r = test::run_lode({"generate", "--triangles", "3000", "--out", (dir / "m.ply").string(), "--lines-out",
                           (dir / "l.csv").string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_lode({"update", "--mesh", (dir / "m.ply").string(), "--lines", (dir / "l.csv").string(), "--out",
                      (dir / "u.vtp").string(), "--displacement-field", "--quiet"});
  EXPECT_LE(r.exit_code, 1) << r.err;
  const std::string vtp = read_all(dir / "u.vtp");
  EXPECT_NE(vtp.find("<PointData Scalars=\"displacement\">"), std::string::npos);
  const Mesh u = io::read_mesh(dir / "u.vtp");
  EXPECT_GT(u.num_faces(), 0u);
  // Not a VTK output: exit 2, nothing written.
  r = test::run_lode({"update", "--mesh", (dir / "m.ply").string(), "--lines", (dir / "l.csv").string(), "--out",
                      (dir / "u.ply").string(), "--displacement-field"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--displacement-field"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "u.ply"));
  // Files for VTK's own reader (vtk_reader_check in ctest; skipped without python3-vtk9).
  const fs::path check = fs::path(LODE_VTK_CHECK_DIR);
  fs::create_directories(check);
  io::write_mesh(u, check / "mesh.vtp");
  io::WriteOptions b64;
  b64.binary = false;
  io::write_mesh(u, check / "mesh_base64.vtp", b64);
  io::write_polylines(some_lines(), check / "lines.vtp");
  fs::copy_file(dir / "u.vtp", check / "update.vtp", fs::copy_options::overwrite_existing);
}
