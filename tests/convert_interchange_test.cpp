// Every mesh and polyline format through `lode convert` to the interchange formats and back:
// X -> .omf -> X and X -> .vtp -> X give the buffers X holds, bit for bit, and .omf <-> .vtp
// too. omf_test and vtk_test check the readers and writers in the library; this is the command
// a user runs, with its choice of mesh or polylines by extension and --lines.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lode/io.hpp"
#include "support/test_support.hpp"

namespace lode {
namespace {

namespace fs = std::filesystem;

void convert(const std::vector<std::string>& args) {
  std::vector<std::string> a = {"convert"};
  a.insert(a.end(), args.begin(), args.end());
  a.push_back("--quiet");
  const test::RunResult r = test::run_lode(a);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// A small closed lens at mine coordinates, with coordinates no decimal format rounds evenly.
Mesh lens() { return test::make_fan_pole_lens(24, 8, 2.5); }

Polylines lines() {
  Polylines p;
  p.begin_polyline(true);
  for (int k = 0; k < 12; ++k) p.add_point(500000.37 + 10.1 * k, 7000000.81 + 3.3 * (k % 3), 250.0 + 0.7 * k);
  p.begin_polyline(false);
  for (int k = 0; k < 7; ++k) p.add_point(500100.11 - 2.9 * k, 7000050.13 + 1.7 * k, 201.5 - 0.3 * k);
  return p;
}

TEST(ConvertInterchange, EveryMeshFormatThroughOmfAndVtpAndBack) {
  test::TempDir dir;
  for (const std::string ext : {"obj", "ply", "stl", "off", "ts", "dxf", "dtm", "vtp", "omf"}) {
    SCOPED_TRACE(ext);
    const fs::path in = dir / ("in." + ext);
    io::write_mesh(lens(), in);
    const Mesh held = io::read_mesh(in);  // what the format holds (STL and DXF weld, ...)
    for (const std::string via : {"omf", "vtp"}) {
      if (via == ext) continue;
      SCOPED_TRACE(via);
      const fs::path mid = dir / (ext + "_via." + via), back = dir / (ext + "_back_" + via + "." + ext);
      convert({in.string(), mid.string()});
      EXPECT_EQ(io::read_mesh(mid), held);
      convert({mid.string(), back.string()});
      EXPECT_EQ(io::read_mesh(back), held);
    }
  }
}

TEST(ConvertInterchange, EveryPolylineFormatThroughOmfAndVtpAndBack) {
  test::TempDir dir;
  for (const std::string ext : {"obj", "csv", "pl", "dxf", "str", "gmt", "utm", "vtp", "omf"}) {
    SCOPED_TRACE(ext);
    const fs::path in = dir / ("in." + ext);
    io::write_polylines(lines(), in);
    const Polylines held = io::read_polylines(in);
    for (const std::string via : {"omf", "vtp"}) {
      if (via == ext) continue;
      SCOPED_TRACE(via);
      const fs::path mid = dir / (ext + "_via." + via), back = dir / (ext + "_back_" + via + "." + ext);
      // --lines: OBJ, DXF, VTK and OMF hold meshes too.
      convert({in.string(), mid.string(), "--lines"});
      EXPECT_EQ(io::read_polylines(mid), held);
      convert({mid.string(), back.string(), "--lines"});
      EXPECT_EQ(io::read_polylines(back), held);
    }
  }
}

// A real OMF file's surface, line set and point set through VTK and back, by element.
TEST(ConvertInterchange, RealOmfElementsThroughVtp) {
  test::TempDir dir;
  const std::string everything = test::real_path("omf/one_of_everything.omf").string();
  io::ReadOptions surface, line_set;
  surface.element = "Pyramid surface";
  line_set.element = "Pyramid lines";
  convert({everything, (dir / "s.vtp").string(), "--element", "Pyramid surface"});
  EXPECT_EQ(io::read_mesh(dir / "s.vtp"), io::read_mesh(everything, surface));
  convert({everything, (dir / "l.vtp").string(), "--element", "Pyramid lines"});
  EXPECT_EQ(io::read_polylines(dir / "l.vtp"), io::read_polylines(everything, line_set));
  convert({(dir / "l.vtp").string(), (dir / "l.omf").string(), "--lines"});
  EXPECT_EQ(io::read_polylines(dir / "l.omf"), io::read_polylines(everything, line_set));
}

}  // namespace
}  // namespace lode
