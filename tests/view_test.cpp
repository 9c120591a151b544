// `lode view` (lode/view.hpp): signed displacement (signs, exact zeros), the page's buffers (decoded
// back to the meshes), the ghost and its decimation, the outline, and bad input (library and CLI:
// exit 2, nothing written). The page in a browser is tested by tests/view_browser_test.sh.
#include <gtest/gtest.h>
#include <zlib.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>

#include "engine/src/view_internal.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/view.hpp"
#include "support/test_support.hpp"

using namespace lode;
using Json = nlohmann::json;

namespace {

// An (n+1) x (n+1) grid on z = 0 at mine coordinates, faces counter-clockwise seen from +z.
Mesh grid(int n, double step = 1.0) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex(500000.25 + i * step, 7000000.5 + j * step, 250.0);
  auto id = [n](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

std::string unbase64(std::string_view s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    acc = acc << 6 | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// The page's metadata and buffers, decoded as view.js does.
struct Page {
  Json meta;
  std::vector<std::string> raw;  ///< each buffer's bytes, inflated and (for indices) delta-decoded
};

std::string block(const std::string& html, const std::string& id) {
  const std::string open = "id=\"" + id + "\">";
  const std::size_t a = html.find(open);
  if (a == std::string::npos) return {};
  const std::size_t b = html.find("</script>", a);
  return html.substr(a + open.size(), b - a - open.size());
}

Page parse(const std::string& html) {
  Page p;
  p.meta = Json::parse(block(html, "lode-meta"));
  for (std::size_t i = 0; i < p.meta["buffers"].size(); ++i) {
    const Json& b = p.meta["buffers"][i];
    std::string bytes = unbase64(block(html, "lode-buf-" + std::to_string(i)));
    if (b["encoding"] == "deflate") {
      std::string out(b["bytes"].get<std::size_t>(), '\0');
      uLongf len = static_cast<uLongf>(out.size());
      EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(out.data()), &len, reinterpret_cast<const Bytef*>(bytes.data()),
                           static_cast<uLong>(bytes.size())),
                Z_OK);
      EXPECT_EQ(len, out.size());
      bytes = out;
    }
    EXPECT_EQ(bytes.size(), b["bytes"].get<std::size_t>());
    const std::size_t words = bytes.size() / 4;
    if (b["shuffle"].get<bool>()) {
      const std::string planes = bytes;
      for (std::size_t w = 0; w < words; ++w)
        for (std::size_t k = 0; k < 4; ++k) bytes[4 * w + k] = planes[k * words + w];
    }
    if (const std::size_t delta = b["delta"].get<std::size_t>(); delta > 0 && words > 0) {
      std::vector<uint32_t> v(words);
      std::memcpy(v.data(), bytes.data(), 4 * words);
      for (std::size_t k = delta; k < v.size(); ++k) v[k] += v[k - delta];
      std::memcpy(bytes.data(), v.data(), 4 * words);
    }
    p.raw.push_back(bytes);
  }
  return p;
}

template <class T>
std::vector<T> as(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

}  // namespace

TEST(ViewDisplacement, GridMovedUpAndDownHasSignsAndExactZeros) {
  const Mesh before = grid(20);
  Mesh after = before;
  // Interior vertices: a few up by 2, a few down by 0.5; the rest keep their bits.
  const uint32_t up[] = {5 * 21 + 5, 5 * 21 + 6}, down[] = {14 * 21 + 14};
  for (uint32_t v : up) after.z[v] += 2.0;
  for (uint32_t v : down) after.z[v] -= 0.5;
  const std::vector<double> d = signed_displacement(before, after);
  ASSERT_EQ(d.size(), after.num_vertices());
  for (uint32_t v = 0; v < d.size(); ++v) {
    if (v == up[0] || v == up[1]) EXPECT_NEAR(d[v], 2.0, 1e-9) << v;
    else if (v == down[0]) EXPECT_NEAR(d[v], -0.5, 1e-9) << v;
    else EXPECT_EQ(d[v], 0.0) << v;  // exactly: bit-identical vertices are not queried
  }
}

TEST(ViewDisplacement, ClosedLensOutwardPositiveInwardNegativeEvenWithMixedFaceOrder) {
  GenerateParams g;
  g.triangles = 2000;
  Mesh before = generate_orebody(g);
  Mesh after = before;
  // Scale about the centre: x > centre outward (x1.01), x < centre inward (x0.99).
  for (std::size_t v = 0; v < after.num_vertices(); ++v) {
    const double f = after.x[v] > g.centre_x + 100 ? 1.01 : after.x[v] < g.centre_x - 100 ? 0.99 : 1.0;
    if (f == 1.0) continue;
    after.x[v] = g.centre_x + (after.x[v] - g.centre_x) * f;
    after.y[v] = g.centre_y + (after.y[v] - g.centre_y) * f;
    after.z[v] = g.centre_z + (after.z[v] - g.centre_z) * f;
  }
  // Flip every third face of the old mesh: the sign must not depend on the face order.
  for (std::size_t f = 0; f < before.num_faces(); f += 3) std::swap(before.tri[3 * f + 1], before.tri[3 * f + 2]);
  const std::vector<double> d = signed_displacement(before, after);
  std::size_t pos = 0, neg = 0;
  for (std::size_t v = 0; v < d.size(); ++v) {
    if (before.x[v] > g.centre_x + 100) {
      EXPECT_GT(d[v], 0) << v;
      ++pos;
    } else if (before.x[v] < g.centre_x - 100) {
      EXPECT_LT(d[v], 0) << v;
      ++neg;
    } else {
      EXPECT_EQ(d[v], 0.0) << v;
    }
  }
  EXPECT_GT(pos, 100u);
  EXPECT_GT(neg, 100u);
}

TEST(ViewDisplacement, NoOldFacesGivesNaN) {
  const Mesh after = grid(2);
  const std::vector<double> d = signed_displacement(Mesh{}, after);
  ASSERT_EQ(d.size(), after.num_vertices());
  for (double x : d) EXPECT_TRUE(std::isnan(x));
}

TEST(ViewPage, CarriesTheMeshesAsBuffersRelativeToTheOrigin) {
  if (!view_available()) GTEST_SKIP() << "built without viewer/node_modules: no three.js to inline";
  const Mesh before = grid(30);
  Mesh after = before;
  after.z[15 * 31 + 15] += 3.0;
  Polylines lines;
  lines.begin_polyline(false);
  lines.add_point(500001, 7000001, 251);
  lines.add_point(500010, 7000010, 252);
  PointSet pts;
  pts.x = {500005}, pts.y = {7000005}, pts.z = {253};
  ViewInput in;
  in.after = &after;
  in.before = &before;
  in.lines.push_back({"control", &lines});
  in.points = &pts;
  in.report_json = R"({"command":"update","snap_ratio":1,"note":"</script><!-- x"})";
  in.title = "grid </script> test";
  const ViewResult r = make_view(in);
  EXPECT_EQ(r.report.vertices_moved, 1u);
  EXPECT_EQ(r.report.outline_segments, 6u);  // the hexagon around the moved vertex's 6 faces
  EXPECT_NEAR(r.report.max_displacement, 3.0, 1e-9);
  EXPECT_EQ(r.report.min_displacement, 0.0);
  EXPECT_EQ(r.report.ghost_shared_faces, before.num_faces() - 6);
  EXPECT_EQ(r.report.ghost_faces, 6u);
  EXPECT_EQ(r.report.bytes, r.html.size());
  const std::string& html = r.html;
  EXPECT_EQ(html.find("@@"), std::string::npos);
  // three.js and OrbitControls, inlined deflated: they inflate back to the files built in.
  const view_detail::Assets& assets = view_detail::assets();
  for (const auto& [id, text] : {std::pair{"lode-src-three-core", assets.three_core},
                                 std::pair{"lode-src-three-module", assets.three_module},
                                 std::pair{"lode-src-orbit-controls", assets.orbit_controls}}) {
    const std::string z = unbase64(block(html, id));
    std::string out(text.size(), '\0');
    uLongf len = static_cast<uLongf>(out.size());
    ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(out.data()), &len, reinterpret_cast<const Bytef*>(z.data()),
                         static_cast<uLong>(z.size())),
              Z_OK)
        << id;
    EXPECT_EQ(out, text) << id;
  }
  EXPECT_NE(assets.three_core.find("REVISION"), std::string::npos);
  EXPECT_NE(assets.orbit_controls.find("class OrbitControls"), std::string::npos);
  EXPECT_NE(html.find("window.lode"), std::string::npos);  // the view script, as text
  // The report and title cannot end the metadata block early.
  EXPECT_EQ(block(html, "lode-meta").find('<'), std::string::npos);

  const Page p = parse(html);
  const Json& meta = p.meta;
  EXPECT_EQ(meta["title"], "grid </script> test");
  EXPECT_EQ(meta["report"]["note"], "</script><!-- x");
  const double ox = meta["origin"][0], oy = meta["origin"][1], oz = meta["origin"][2];
  EXPECT_NEAR(ox, 500015, 1);
  EXPECT_NEAR(oy, 7000015, 1);
  const auto pos = as<float>(p.raw[meta["mesh"]["position"].get<int>()]);
  ASSERT_EQ(pos.size(), 3 * after.num_vertices());
  for (std::size_t v = 0; v < after.num_vertices(); ++v) {
    EXPECT_NEAR(pos[3 * v] + ox, after.x[v], 1e-5);
    EXPECT_NEAR(pos[3 * v + 1] + oy, after.y[v], 1e-5);
    EXPECT_NEAR(pos[3 * v + 2] + oz, after.z[v], 1e-5);
  }
  EXPECT_EQ(as<uint32_t>(p.raw[meta["mesh"]["index"].get<int>()]), after.tri);
  const auto disp = as<float>(p.raw[meta["mesh"]["displacement"].get<int>()]);
  ASSERT_EQ(disp.size(), after.num_vertices());
  for (std::size_t v = 0; v < disp.size(); ++v) EXPECT_EQ(disp[v], v == 15 * 31 + 15 ? 3.0f : 0.0f);
  // Ghost: a bit for each shared face, the 6 changed old faces as their own mesh.
  const auto bits = as<uint8_t>(p.raw[meta["ghost"]["shared"].get<int>()]);
  std::size_t shared = 0;
  for (std::size_t f = 0; f < after.num_faces(); ++f) shared += (bits[f / 8] >> (f % 8)) & 1;
  EXPECT_EQ(shared, before.num_faces() - 6);
  EXPECT_EQ(as<uint32_t>(p.raw[meta["ghost"]["index"].get<int>()]).size(), 18u);
  ASSERT_EQ(meta["lines"].size(), 1u);
  EXPECT_EQ(meta["lines"][0]["name"], "control");
  EXPECT_EQ(as<float>(p.raw[meta["lines"][0]["position"].get<int>()]).size(), 6u);
  EXPECT_EQ(meta["points"]["count"], 1);
  EXPECT_EQ(meta["outline"]["segments"], 6);
}

TEST(ViewPage, IdenticalMeshesShowNoMotion) {
  if (!view_available()) GTEST_SKIP() << "built without viewer/node_modules";
  GenerateParams g;
  g.triangles = 3000;
  const Mesh m = generate_orebody(g);
  const ViewResult r = make_view({&m, &m, {}, nullptr, "", "same"});
  EXPECT_EQ(r.report.vertices_moved, 0u);
  EXPECT_EQ(r.report.vertices_queried, 0u);
  EXPECT_EQ(r.report.outline_segments, 0u);
  EXPECT_EQ(r.report.ghost_faces, 0u);
  EXPECT_EQ(r.report.ghost_shared_faces, m.num_faces());
  // Without an old mesh there is nothing to colour by: no displacement buffer, no ghost.
  const Page p = parse(make_view({&m, nullptr, {}, nullptr, "", ""}).html);
  EXPECT_FALSE(p.meta["mesh"].contains("displacement"));
  EXPECT_FALSE(p.meta.contains("ghost"));
}

TEST(ViewGhost, OnlyTheGhostIsDecimated) {
  const Mesh before = grid(100);  // 20,000 faces, all changed below
  std::vector<uint32_t> keep(before.num_faces());
  for (uint32_t f = 0; f < keep.size(); ++f) keep[f] = f;
  const view_detail::Ghost small = view_detail::build_ghost(before, keep, 2000);
  EXPECT_TRUE(small.decimated);
  EXPECT_LE(small.mesh.num_faces(), 2000u);
  EXPECT_GT(small.mesh.num_faces(), 200u);
  const view_detail::Ghost full = view_detail::build_ghost(before, keep, 20000);
  EXPECT_FALSE(full.decimated);
  EXPECT_EQ(full.mesh.num_faces(), 20000u);
  if (!view_available()) return;
  Mesh after = before;
  for (double& z : after.z) z += 1.0;
  ViewParams params;
  params.ghost_max_faces = 2000;
  const ViewResult r = make_view({&after, &before, {}, nullptr, "", ""}, params);
  EXPECT_TRUE(r.report.ghost_decimated);
  EXPECT_LE(r.report.ghost_faces, 2000u);
  EXPECT_EQ(r.report.faces, after.num_faces());  // the coloured mesh keeps every face
  EXPECT_EQ(parse(r.html).meta["mesh"]["faces"], after.num_faces());
  EXPECT_NEAR(r.report.min_displacement, 1.0, 1e-9);
  EXPECT_NEAR(r.report.max_displacement, 1.0, 1e-9);
}

TEST(ViewPage, BadInputIsRefused) {
  const Mesh good = grid(2);
  Mesh bad = good;
  bad.tri[4] = 99;
  try {
    (void)signed_displacement(bad, good);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("face 1 of the old mesh uses vertex 99"), std::string::npos) << e.what();
  }
  Mesh ragged = good;
  ragged.z.pop_back();
  EXPECT_THROW((void)signed_displacement(good, ragged), InvalidInput);
  if (!view_available()) {
    EXPECT_THROW((void)make_view({&good, nullptr, {}, nullptr, "", ""}), InvalidInput);
    return;
  }
  EXPECT_THROW((void)make_view({}), InvalidInput);
  EXPECT_THROW((void)make_view({&bad, nullptr, {}, nullptr, "", ""}), InvalidInput);
  EXPECT_THROW((void)make_view({&good, &bad, {}, nullptr, "", ""}), InvalidInput);
  EXPECT_THROW((void)make_view({&good, nullptr, {}, nullptr, "{not json", ""}), InvalidInput);
  EXPECT_THROW((void)make_view({&good, nullptr, {}, nullptr, "[1, 2]", ""}), InvalidInput);
  Mesh nan = good;
  nan.x[0] = std::nan("");
  EXPECT_THROW((void)make_view({&nan, nullptr, {}, nullptr, "", ""}), InvalidInput);
}

TEST(ViewCli, WritesAPageAndRefusesBadInputWithExit2) {
  test::TempDir tmp;
  const Mesh before = grid(10);
  Mesh after = before;
  after.z[60] += 1.5;
  io::write_mesh(before, tmp / "before.ply");
  io::write_mesh(after, tmp / "after.ply");
  const auto page = tmp / "view.html";
  if (!view_available()) {
    const auto r = test::run_lode({"view", "--mesh", (tmp / "after.ply").string(), "--out", page.string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("no 3D viewer"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(page));
    GTEST_SKIP() << "built without viewer/node_modules";
  }
  auto ok = test::run_lode({"view", "--mesh", (tmp / "after.ply").string(), "--before", (tmp / "before.ply").string(),
                            "--out", page.string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.err.find("1 vertices moved"), std::string::npos) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(page));
  std::filesystem::remove(page);

  // A malformed polyline file: the error names the file and line, nothing is written.
  {
    std::ofstream(tmp / "bad.csv") << "id,x,y,z\n1,500000,7000000,250\n1,500001,oops,250\n";
  }
  auto badl = test::run_lode({"view", "--mesh", (tmp / "after.ply").string(), "--lines", (tmp / "bad.csv").string(),
                              "--out", page.string()});
  EXPECT_EQ(badl.exit_code, 2);
  EXPECT_NE(badl.err.find("bad.csv"), std::string::npos) << badl.err;
  EXPECT_NE(badl.err.find("bad.csv:3"), std::string::npos) << badl.err;
  EXPECT_FALSE(std::filesystem::exists(page));
  {
    std::ofstream(tmp / "report.json") << "{\"a\": 1,\n \"b\": }\n";
  }
  auto badr = test::run_lode({"view", "--mesh", (tmp / "after.ply").string(), "--report", (tmp / "report.json").string(),
                              "--out", page.string()});
  EXPECT_EQ(badr.exit_code, 2);
  EXPECT_NE(badr.err.find("report.json"), std::string::npos) << badr.err;
  EXPECT_NE(badr.err.find("line 2"), std::string::npos) << badr.err;
  EXPECT_FALSE(std::filesystem::exists(page));
  EXPECT_EQ(test::run_lode({"view", "--mesh", (tmp / "missing.ply").string(), "--out", page.string()}).exit_code, 2);
  EXPECT_EQ(test::run_lode({"view", "--mesh", (tmp / "after.ply").string(), "--out", (tmp / "v.png").string()}).exit_code, 2);
  EXPECT_EQ(test::run_lode({"view", "--mesh", (tmp / "after.ply").string(), "--out", (tmp / "after.ply").string()}).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(page));
  EXPECT_FALSE(std::filesystem::exists(tmp / "v.png"));

  // --view on an editing command: a bad name is refused before anything is written.
  {
    std::ofstream(tmp / "lines.csv") << "id,x,y,z\n1,500002,7000002,251\n1,500008,7000008,251\n";
  }
  auto upd = test::run_lode({"update", "--mesh", (tmp / "before.ply").string(), "--lines", (tmp / "lines.csv").string(),
                             "--out", (tmp / "up.ply").string(), "--view", (tmp / "up.txt").string()});
  EXPECT_EQ(upd.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(tmp / "up.ply"));
  auto upd2 = test::run_lode({"update", "--mesh", (tmp / "before.ply").string(), "--lines", (tmp / "lines.csv").string(),
                              "--out", (tmp / "up.ply").string(), "--view", (tmp / "up.html").string()});
  EXPECT_LE(upd2.exit_code, 1) << upd2.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "up.html"));
  const Page p = parse(test::read_text(tmp / "up.html"));
  EXPECT_EQ(p.meta["report"]["command"], "update");
  EXPECT_EQ(p.meta["lines"].size(), 1u);
  EXPECT_GT(p.meta["displacement"]["moved"].get<int>(), 0);
}
