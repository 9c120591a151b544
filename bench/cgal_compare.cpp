// Lode against CGAL 5.5 (Debian's libcgal-dev) in one process, on the same inputs: a generated
// lens orebody at mine coordinates (lode/generate.hpp, seed 1). Built only when CMake finds CGAL
// (bench/CMakeLists.txt; not part of the default build), run by scripts/bench.sh.
//
//   closest point   Lode's Scene::closest_points batch (Embree, answers refined in double) vs
//                   CGAL AABB_tree over the faces with accelerate_distance_queries, one thread each;
//   deformation     Lode's deform_roi (Laplacian, cotangent weights clamped to [0.01, 100], Eigen
//                   SimplicialLDLT) vs CGAL Surface_mesh_deformation (its default SPOKES_AND_RIMS,
//                   raw cotangent weights, Eigen SparseLU) on the same ROI, control vertices and
//                   targets: its first iteration (iterations = 1, rotations still identity: the
//                   Laplacian solution) and ARAP (its defaults: 5 iterations, tolerance 1e-4), with
//                   the distance between results (the weights differ where a cotangent is negative
//                   or huge, so the Laplacian results differ by a few percent of the lift);
//   clipping        Lode's snap + clip at the plane's section line (the line lies on the mesh, so
//                   snapping only embeds it) vs PMP::clip by the same plane (corefinement);
//   self-intersect. Lode's exact self_intersections vs PMP::does_self_intersect and
//                   PMP::self_intersections (Sequential_tag);
//   reconstruction  Lode's reconstruct (level set, snapped features, relaxation; Li et al. 2021
//                   section 2.2) vs PMP::isotropic_remeshing (Botsch & Kobbelt 2004: splits,
//                   collapses, flips, tangential relaxation) at the same target edge, 3
//                   iterations, edges sharper than 60 degrees (PMP::detect_sharp_edges) kept as
//                   constraints, on a generated lens of --reconstruct-triangles and on any
//                   --reconstruct-mesh files: time, min angle, share under 20 degrees, faces
//                   under 5 and the two-sided sampled Hausdorff distance (vertices and face
//                   centroids, measured the same way for both outputs).
//
// Every timing is the best of --repeat runs (the machine is shared; the best run is the one least
// disturbed). Ratios are CGAL time / Lode time, one thread each (tbb::global_control); Lode at
// the machine's thread count is printed beside. --json FILE writes every figure.
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "engine/src/mesh_view.hpp"
#include "kernels/deform/laplacian_deform.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/self_intersection.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/geometry/measures.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "lode/reconstruct.hpp"
#include "lode/snap.hpp"
#include "support/bench_support.hpp"

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SM = CGAL::Surface_mesh<K::Point_3>;
using VD = SM::Vertex_index;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<SM>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
namespace PMP = CGAL::Polygon_mesh_processing;

using Clock = std::chrono::steady_clock;

double seconds(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// Best of `repeat` runs of f; `prepare` (not timed) runs before each.
double best_of(int repeat, const std::function<void()>& f, const std::function<void()>& prepare = {}) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r) {
    if (prepare) prepare();
    best = std::min(best, seconds(f));
  }
  return best;
}

SM to_cgal(const lode::Mesh& m) {
  SM sm;
  sm.reserve(static_cast<SM::size_type>(m.num_vertices()), static_cast<SM::size_type>(3 * m.num_faces() / 2),
             static_cast<SM::size_type>(m.num_faces()));
  for (std::size_t v = 0; v < m.num_vertices(); ++v) sm.add_vertex(K::Point_3(m.x[v], m.y[v], m.z[v]));
  for (std::size_t f = 0; f < m.num_faces(); ++f)
    if (sm.add_face(VD(m.tri[3 * f]), VD(m.tri[3 * f + 1]), VD(m.tri[3 * f + 2])) == SM::null_face())
      throw std::runtime_error("CGAL refused face " + std::to_string(f));
  return sm;
}

double area(const lode::Mesh& m) {
  double a = 0;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t i = m.tri[3 * f], j = m.tri[3 * f + 1], k = m.tri[3 * f + 2];
    const double ux = m.x[j] - m.x[i], uy = m.y[j] - m.y[i], uz = m.z[j] - m.z[i];
    const double vx = m.x[k] - m.x[i], vy = m.y[k] - m.y[i], vz = m.z[k] - m.z[i];
    a += 0.5 * std::sqrt((uy * vz - uz * vy) * (uy * vz - uz * vy) + (uz * vx - ux * vz) * (uz * vx - ux * vz) +
                         (ux * vy - uy * vx) * (ux * vy - uy * vx));
  }
  return a;
}

// Figures in print order, also written as JSON.
struct Report {
  std::vector<std::pair<std::string, double>> values;
  void add(const std::string& key, double v) {
    values.emplace_back(key, v);
    std::printf("  %-52s %.6g\n", key.c_str(), v);
    std::fflush(stdout);
  }
  void ratio(const std::string& key, double cgal_s, double lode_s, double floor) {
    const double r = cgal_s / lode_s;
    values.emplace_back(key, r);
    std::printf("  %-52s %.2fx %s\n", key.c_str(), r,
                floor > 0 ? (r >= floor ? ("(target >= " + fmt(floor) + "x: met)").c_str()
                                        : ("(target >= " + fmt(floor) + "x: MISSED)").c_str())
                          : "");
    std::fflush(stdout);
  }
  static std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
};

struct Options {
  std::size_t triangles = 1000000, queries = 200000;
  uint32_t rings = 55;
  int repeat = 3;
  std::string json;
  bool clip = true, self_intersections = true;
  std::size_t reconstruct_triangles = 100000;  ///< 0: no generated lens in the reconstruction case
  std::vector<std::string> reconstruct_meshes;
  bool only_reconstruct = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++i];
    };
    if (a == "--triangles") o.triangles = std::stoul(next());
    else if (a == "--queries") o.queries = std::stoul(next());
    else if (a == "--rings") o.rings = static_cast<uint32_t>(std::stoul(next()));
    else if (a == "--repeat") o.repeat = std::stoi(next());
    else if (a == "--json") o.json = next();
    else if (a == "--no-clip") o.clip = false;
    else if (a == "--no-self-intersections") o.self_intersections = false;
    else if (a == "--reconstruct-triangles") o.reconstruct_triangles = std::stoul(next());
    else if (a == "--reconstruct-mesh") o.reconstruct_meshes.push_back(next());
    else if (a == "--only-reconstruct") o.only_reconstruct = true;
    else if (a == "--help" || a == "-h") {
      std::printf(
          "bench_cgal_compare [--triangles N (1000000)] [--queries Q (200000)] [--rings R (55)] [--repeat K (3)]\n"
          "                   [--json FILE] [--no-clip] [--no-self-intersections]\n"
          "                   [--reconstruct-triangles N (100000; 0: none)] [--reconstruct-mesh FILE[@EDGE]]... [--only-reconstruct]\n");
      std::exit(0);
    } else throw std::runtime_error("unknown option " + a);
  }
  return o;
}


lode::Mesh from_cgal(const SM& sm) {
  lode::Mesh m;
  std::map<VD, uint32_t> id;
  for (VD v : sm.vertices()) {
    const auto& q = sm.point(v);
    id[v] = static_cast<uint32_t>(m.num_vertices());
    m.add_vertex(q.x(), q.y(), q.z());
  }
  for (SM::Face_index f : sm.faces()) {
    std::vector<uint32_t> c;
    for (VD v : CGAL::vertices_around_face(sm.halfedge(f), sm)) c.push_back(id[v]);
    if (c.size() == 3) m.add_face(c[0], c[1], c[2]);
  }
  return m;
}

// What is compared, measured the same way for both outputs.
struct Quality {
  double min_angle = 180, share_under_20 = 0, hausdorff = 0;
  std::size_t faces = 0, under_5 = 0, self_pairs = 0;
};

Quality quality(const lode::Mesh& in, const lode::Mesh& out) {
  Quality q;
  q.faces = out.num_faces();
  std::size_t under20 = 0;
  for (std::size_t f = 0; f < out.num_faces(); ++f) {
    double best = 180;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = out.tri[3 * f + k], b = out.tri[3 * f + (k + 1) % 3], c = out.tri[3 * f + (k + 2) % 3];
      const double ux = out.x[b] - out.x[a], uy = out.y[b] - out.y[a], uz = out.z[b] - out.z[a];
      const double vx = out.x[c] - out.x[a], vy = out.y[c] - out.y[a], vz = out.z[c] - out.z[a];
      const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
      best = std::min(best, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ux * vx + uy * vy + uz * vz) * 180 / M_PI);
    }
    q.min_angle = std::min(q.min_angle, best);
    under20 += best < 20 ? 1 : 0;
    q.under_5 += best < 5 ? 1 : 0;
  }
  q.share_under_20 = out.num_faces() ? static_cast<double>(under20) / static_cast<double>(out.num_faces()) : 0;
  // One side's samples (vertices and face centroids) against the other's triangles, exact.
  auto one_way = [](const lode::Mesh& from, const lode::Mesh& to) {
    std::vector<double> x, y, z;
    std::vector<uint8_t> used(from.num_vertices(), 0);  // loose vertices are not on the surface
    for (const uint32_t v : from.tri) used[v] = 1;
    for (std::size_t v = 0; v < from.num_vertices(); ++v)
      if (used[v]) x.push_back(from.x[v]), y.push_back(from.y[v]), z.push_back(from.z[v]);
    for (std::size_t f = 0; f < from.num_faces(); ++f) {
      const uint32_t a = from.tri[3 * f], b = from.tri[3 * f + 1], c = from.tri[3 * f + 2];
      x.push_back((from.x[a] + from.x[b] + from.x[c]) / 3), y.push_back((from.y[a] + from.y[b] + from.y[c]) / 3);
      z.push_back((from.z[a] + from.z[b] + from.z[c]) / 3);
    }
    std::vector<double> d(x.size());
    const lode::kernels::Scene scene(lode::view(to));
    scene.closest_distances(lode::view(to), x, y, z, d);
    return *std::max_element(d.begin(), d.end());
  };
  q.hausdorff = std::max(one_way(in, out), one_way(out, in));
  q.self_pairs = lode::kernels::self_intersections(lode::view(out)).size();
  return q;
}

// Lode's reconstruct and CGAL's isotropic remeshing of `in` at l_rec = its mean edge.
// `edge` <= 0: l_rec = the input's mean edge.
void reconstruct_case(const lode::Mesh& in, const std::string& name, double edge, const Options& opt, Report& rep) {
  const bool mean = !(edge > 0);
  if (mean) edge = lode::kernels::mean_edge_length(lode::view(in));
  std::printf("\nreconstruction of %s (%zu triangles) at l_rec = %.6g%s\n", name.c_str(), in.num_faces(), edge,
              mean ? " (its mean edge)" : "");
  lode::ReconstructParams p;
  p.edge = edge;
  p.report_distances = false;  // measured below, as for CGAL's output
  lode::ReconstructResult lr;
  double lode_1 = 0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    lode_1 = best_of(opt.repeat, [&] { lr = lode::reconstruct(in, p); });
  }
  const double lode_n = best_of(opt.repeat, [&] { lr = lode::reconstruct(in, p); });
  SM cm;
  const double cgal_s = best_of(
      opt.repeat,
      [&] {
        auto ecm = cm.add_property_map<SM::Edge_index, bool>("e:sharp", false).first;
        PMP::detect_sharp_edges(cm, 60.0, ecm);
        PMP::isotropic_remeshing(faces(cm), edge, cm, CGAL::parameters::number_of_iterations(3).edge_is_constrained_map(ecm));
      },
      [&] { cm = to_cgal(in); });
  const lode::Mesh cgal_out = from_cgal(cm);
  const Quality ql = quality(in, lr.mesh), qc = quality(in, cgal_out);
  const std::string k = "reconstruct." + name + ".";
  rep.add(k + "lode_s_1thread", lode_1);
  rep.add(k + "lode_s_all_threads", lode_n);
  rep.add(k + "cgal_isotropic_remeshing_s", cgal_s);
  for (const auto& [who, q] : {std::pair<std::string, Quality>{"lode", ql}, {"cgal", qc}}) {
    rep.add(k + who + "_faces", static_cast<double>(q.faces));
    rep.add(k + who + "_min_angle_deg", q.min_angle);
    rep.add(k + who + "_share_under_20_deg", q.share_under_20);
    rep.add(k + who + "_faces_under_5_deg", static_cast<double>(q.under_5));
    rep.add(k + who + "_hausdorff_l_rec", q.hausdorff / edge);
    rep.add(k + who + "_self_intersecting_pairs", static_cast<double>(q.self_pairs));
  }
  rep.ratio(k + "ratio_cgal_over_lode_1thread", cgal_s, lode_1, 0);
  rep.ratio(k + "ratio_cgal_over_lode_all_threads", cgal_s, lode_n, 3);
}

void reconstruct_cases(const Options& opt, Report& rep) {
  if (opt.reconstruct_triangles > 0) {
    lode::GenerateParams g;
    g.triangles = opt.reconstruct_triangles;
    reconstruct_case(lode::generate_orebody(g), "lens" + std::to_string(opt.reconstruct_triangles), 0, opt, rep);
  }
  // FILE or FILE@EDGE.
  for (std::size_t i = 0; i < opt.reconstruct_meshes.size(); ++i) {
    const std::string& a = opt.reconstruct_meshes[i];
    const std::size_t at = a.rfind('@');
    const double edge = at == std::string::npos ? 0 : std::stod(a.substr(at + 1));
    reconstruct_case(lode::io::read_mesh(a.substr(0, at)), "mesh" + std::to_string(i), edge, opt, rep);
  }
}

void write_json(const Options& opt, const Report& rep) {
  if (!opt.json.empty()) {
    std::ofstream out(opt.json);
    out << "{\n  \"cgal_version\": \"" << CGAL_VERSION_STR << "\",\n  \"repeat\": " << opt.repeat << ",\n  \"rings\": " << opt.rings
        << ",\n  \"queries\": " << opt.queries << ",\n  \"figures\": {\n";
    for (std::size_t i = 0; i < rep.values.size(); ++i) {
      char b[64];
      std::snprintf(b, sizeof b, "%.9g", rep.values[i].second);
      const std::string& key = rep.values[i].first;
      out << "    \"" << key.substr(0, key.find(' ')) << "\": " << b << (i + 1 < rep.values.size() ? ",\n" : "\n");
    }
    out << "  }\n}\n";
    std::printf("\nwrote %s\n", opt.json.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const Options opt = parse(argc, argv);
  const int all_threads = tbb::info::default_concurrency();
  Report rep;
  if (opt.only_reconstruct) {
    std::printf("Lode vs CGAL %s, reconstruction only, best of %d runs\n", CGAL_VERSION_STR, opt.repeat);
    reconstruct_cases(opt, rep);
    write_json(opt, rep);
    return 0;
  }
  std::printf("Lode vs CGAL %s, generated lens, %zu requested triangles, best of %d runs, Lode at 1 and %d threads\n",
              CGAL_VERSION_STR, opt.triangles, opt.repeat, all_threads);

  lode::GenerateParams g;
  g.triangles = opt.triangles;
  const lode::Mesh mesh = lode::generate_orebody(g);
  const lode::kernels::MeshView mv = lode::view(mesh);
  SM sm;
  const double cgal_convert_s = seconds([&] { sm = to_cgal(mesh); });
  std::printf("model: %zu vertices, %zu triangles (CGAL Surface_mesh made in %.3f s)\n", mesh.num_vertices(),
              mesh.num_faces(), cgal_convert_s);
  rep.values.emplace_back("triangles", static_cast<double>(mesh.num_faces()));
  rep.values.emplace_back("vertices", static_cast<double>(mesh.num_vertices()));
  rep.values.emplace_back("lode_threads_all", all_threads);

  // ---- closest point ----
  {
    std::printf("\nclosest point: %zu queries within 5 m of the surface\n", opt.queries);
    const lode::bench::Points q = lode::bench::points_near(mesh, opt.queries, 5.0);
    std::vector<lode::kernels::SurfacePoint> out(q.x.size());
    double lode_build = 0, lode_1 = 0, lode_n = 0;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      std::unique_ptr<lode::kernels::Scene> scene;
      lode_build = best_of(opt.repeat, [&] { scene = std::make_unique<lode::kernels::Scene>(mv); },
                           [&] { scene.reset(); });
      lode_1 = best_of(opt.repeat, [&] { scene->closest_points(mv, q.x, q.y, q.z, out); });
    }
    {
      const lode::kernels::Scene scene(mv);
      lode_n = best_of(opt.repeat, [&] { scene.closest_points(mv, q.x, q.y, q.z, out); });
    }
    std::unique_ptr<Tree> tree;
    const double cgal_build = best_of(
        opt.repeat,
        [&] {
          tree = std::make_unique<Tree>(faces(sm).first, faces(sm).second, sm);
          tree->build();
          tree->accelerate_distance_queries();
        },
        [&] { tree.reset(); });
    std::vector<K::Point_3> cp(q.x.size());
    const double cgal_1 = best_of(opt.repeat, [&] {
      for (std::size_t i = 0; i < q.x.size(); ++i) cp[i] = tree->closest_point(K::Point_3(q.x[i], q.y[i], q.z[i]));
    });
    double max_diff = 0;
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      const double dc = std::sqrt(CGAL::squared_distance(cp[i], K::Point_3(q.x[i], q.y[i], q.z[i])));
      max_diff = std::max(max_diff, std::fabs(dc - out[i].distance));
    }
    const auto n = static_cast<double>(q.x.size());
    rep.add("closest.lode_build_s_1thread", lode_build);
    rep.add("closest.cgal_build_s (tree + kd-tree)", cgal_build);
    rep.add("closest.lode_queries_per_s_1thread", n / lode_1);
    rep.add("closest.lode_queries_per_s_all_threads", n / lode_n);
    rep.add("closest.cgal_queries_per_s", n / cgal_1);
    rep.add("closest.max_distance_difference_m", max_diff);
    rep.ratio("closest.ratio_cgal_over_lode_1thread", cgal_1, lode_1, 5.0);
    rep.ratio("closest.ratio_cgal_over_lode_all_threads", cgal_1, lode_n, 0);
    rep.ratio("closest.ratio_incl_build_1thread", cgal_1 + cgal_build, lode_1 + lode_build, 0);
  }

  // ---- deformation ----
  {
    const lode::bench::DeformCase dc = lode::bench::deform_case(mesh, opt.rings);
    std::printf("\ndeformation: ROI %zu vertices (%u rings), %zu control vertices lifted 4 m\n", dc.roi.size(), opt.rings,
                dc.seeds.size());
    rep.values.emplace_back("deform.roi_vertices", static_cast<double>(dc.roi.size()));
    rep.values.emplace_back("deform.control_vertices", static_cast<double>(dc.seeds.size()));
    lode::kernels::CornerTable ct;
    const double ct_s = seconds([&] { ct = lode::kernels::build_corner_table(mesh.tri, mesh.num_vertices()); });
    lode::kernels::IndexScratch target;
    target.ensure(mesh.num_vertices());
    for (std::size_t k = 0; k < dc.seeds.size(); ++k) target.set(dc.seeds[k], static_cast<uint32_t>(k));
    lode::kernels::DeformParams dp;  // Laplacian, cotangent, Eigen SimplicialLDLT
    dp.backend = lode::kernels::SolverBackend::eigen_ldlt;
    std::vector<double> u(3 * dc.roi.size());
    lode::kernels::DeformStats st1, stn;
    double lode_1 = 0, lode_n = 0;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      // The stage times printed are those of the best run.
      lode_1 = std::numeric_limits<double>::infinity();
      for (int r = 0; r < opt.repeat; ++r) {
        lode::kernels::DeformStats st;
        const double t = seconds([&] { st = lode::kernels::deform_roi(mv, ct, dc.roi, target, dc.ux, dc.uy, dc.uz, u, dp); });
        if (t < lode_1) lode_1 = t, st1 = st;
      }
    }
    lode_n = best_of(opt.repeat, [&] { stn = lode::kernels::deform_roi(mv, ct, dc.roi, target, dc.ux, dc.uy, dc.uz, u, dp); });

    // CGAL: a fresh copy of the mesh per run (the deformation writes its positions).
    using Deform = CGAL::Surface_mesh_deformation<SM>;
    double cgal_setup = std::numeric_limits<double>::infinity(), cgal_pre = cgal_setup, cgal_it1 = cgal_setup;
    double cgal_arap = cgal_setup;
    SM lap, arap;
    auto set_up = [&](SM& work, Deform& d) {
      std::vector<VD> roi(dc.roi.size());
      for (std::size_t i = 0; i < dc.roi.size(); ++i) roi[i] = VD(dc.roi[i]);
      d.insert_roi_vertices(roi.begin(), roi.end());
      for (std::size_t k = 0; k < dc.seeds.size(); ++k) {
        const VD v(dc.seeds[k]);
        d.insert_control_vertex(v);
        const K::Point_3& p = work.point(v);
        d.set_target_position(v, K::Point_3(p.x() + dc.ux[k], p.y() + dc.uy[k], p.z() + dc.uz[k]));
      }
    };
    for (int r = 0; r < opt.repeat; ++r) {
      SM work = sm;
      std::unique_ptr<Deform> d;
      cgal_setup = std::min(cgal_setup, seconds([&] { d = std::make_unique<Deform>(work); }));
      double pre = 0, it1 = 0;
      pre = seconds([&] {
        set_up(work, *d);
        if (!d->preprocess()) throw std::runtime_error("CGAL preprocess failed");
      });
      it1 = seconds([&] { d->deform(1, 0.0); });
      if (pre + it1 < cgal_pre + cgal_it1) cgal_pre = pre, cgal_it1 = it1;
      if (r == 0) lap = work;
    }
    for (int r = 0; r < opt.repeat; ++r) {
      SM work = sm;
      Deform d(work);
      cgal_arap = std::min(cgal_arap, seconds([&] {
                             set_up(work, d);
                             d.deform();  // CGAL's defaults: 5 iterations, tolerance 1e-4
                           }));
      if (r == 0) arap = work;
    }
    // Distances over the ROI between Lode's result (x + u) and CGAL's.
    auto distances = [&](const SM& other, double& mx, double& rms) {
      mx = 0, rms = 0;
      for (std::size_t s = 0; s < dc.roi.size(); ++s) {
        const uint32_t v = dc.roi[s];
        const K::Point_3& p = other.point(VD(v));
        const double dx = mesh.x[v] + u[3 * s] - p.x(), dy = mesh.y[v] + u[3 * s + 1] - p.y(),
                     dz = mesh.z[v] + u[3 * s + 2] - p.z();
        const double d2 = dx * dx + dy * dy + dz * dz;
        mx = std::max(mx, std::sqrt(d2));
        rms += d2;
      }
      rms = std::sqrt(rms / static_cast<double>(dc.roi.size()));
    };
    double lap_max = 0, lap_rms = 0, arap_max = 0, arap_rms = 0;
    distances(lap, lap_max, lap_rms);
    distances(arap, arap_max, arap_rms);
    double max_u = 0;
    for (std::size_t s = 0; s < dc.roi.size(); ++s)
      max_u = std::max(max_u, std::sqrt(u[3 * s] * u[3 * s] + u[3 * s + 1] * u[3 * s + 1] + u[3 * s + 2] * u[3 * s + 2]));
    rep.add("deform.lode_corner_table_s (resident, once per model)", ct_s);
    rep.add("deform.lode_s_1thread (assemble+factor+solve)", lode_1);
    rep.add("deform.lode_assemble_s_1thread", st1.assemble_s);
    rep.add("deform.lode_factor_s_1thread", st1.factor_s);
    rep.add("deform.lode_solve_s_1thread", st1.solve_s);
    rep.add("deform.lode_s_all_threads", lode_n);
    rep.add("deform.cgal_constructor_s (weights of the whole mesh)", cgal_setup);
    rep.add("deform.cgal_roi_and_preprocess_s (assemble+factor)", cgal_pre);
    rep.add("deform.cgal_iteration1_s (solve+rotations)", cgal_it1);
    rep.add("deform.cgal_laplacian_s (ROI + preprocess + 1 iteration)", cgal_pre + cgal_it1);
    rep.add("deform.cgal_arap_s (ROI + preprocess + ARAP)", cgal_arap);
    rep.add("deform.lode_max_displacement_m", max_u);
    rep.add("deform.lode_vs_cgal_laplacian_max_m", lap_max);
    rep.add("deform.lode_vs_cgal_laplacian_rms_m", lap_rms);
    rep.add("deform.lode_vs_cgal_arap_max_m", arap_max);
    rep.add("deform.lode_vs_cgal_arap_rms_m", arap_rms);
    rep.ratio("deform.ratio_cgal_laplacian_over_lode_1thread", cgal_pre + cgal_it1, lode_1, 2.0);
    rep.ratio("deform.ratio_cgal_laplacian_over_lode_all_threads", cgal_pre + cgal_it1, lode_n, 0);
    rep.ratio("deform.ratio_cgal_laplacian_incl_setup_1thread", cgal_setup + cgal_pre + cgal_it1, ct_s + lode_1, 0);
    rep.ratio("deform.ratio_cgal_arap_over_lode_1thread", cgal_arap, lode_1, 0);
  }

  // ---- clipping ----
  if (opt.clip) {
    const double d = g.centre_x + 100.0123;
    const lode::Polylines section = lode::bench::plane_section(mesh, 1, 0, 0, d);
    std::printf("\nclipping at the plane x = %.4f (section: %zu points on the mesh)\n", d, section.num_points());
    lode::SnapInput in;
    in.boundaries = section;
    lode::SnapResult res;
    lode::Mesh snapped;
    lode::ClipReport crep;
    double lode_snapclip = 0, lode_clip = 0, lode_snapclip_n = 0;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      lode_snapclip = best_of(opt.repeat, [&] { res = lode::snap(mesh, in); });
      lode::SnapParams sp;
      sp.clip = false;
      snapped = lode::snap(mesh, in, sp).mesh;
      lode_clip = best_of(opt.repeat, [&] { (void)lode::clip(snapped, section, {}, crep); });
    }
    lode_snapclip_n = best_of(opt.repeat, [&] { res = lode::snap(mesh, in); });
    // Which side Lode kept decides the plane's sign for CGAL (PMP::clip keeps the negative side).
    double mean_x = 0;
    for (double x : res.mesh.x) mean_x += x;
    mean_x /= static_cast<double>(res.mesh.num_vertices());
    const K::Plane_3 plane = mean_x < d ? K::Plane_3(1, 0, 0, -d) : K::Plane_3(-1, 0, 0, d);
    SM kept;
    const double cgal_clip = best_of(
        opt.repeat, [&] { PMP::clip(kept, plane); }, [&] { kept = sm; });
    const double a_lode = area(res.mesh), a_cgal = PMP::area(kept);
    rep.add("clip.lode_snap_and_clip_s_1thread", lode_snapclip);
    rep.add("clip.lode_clip_only_s_1thread", lode_clip);
    rep.add("clip.lode_snap_and_clip_s_all_threads", lode_snapclip_n);
    rep.add("clip.cgal_clip_s", cgal_clip);
    rep.add("clip.lode_faces_kept", static_cast<double>(res.mesh.num_faces()));
    rep.add("clip.cgal_faces_kept", static_cast<double>(kept.number_of_faces()));
    rep.add("clip.area_relative_difference", std::fabs(a_lode - a_cgal) / a_cgal);
    rep.add("clip.lode_boundaries_snapped", static_cast<double>(res.report.boundaries_snapped));
    rep.ratio("clip.ratio_cgal_over_lode_snap_and_clip_1thread", cgal_clip, lode_snapclip, 0);
    rep.ratio("clip.ratio_cgal_over_lode_snap_and_clip_all_threads", cgal_clip, lode_snapclip_n, 0);
  }

  // ---- self-intersections ----
  if (opt.self_intersections) {
    std::printf("\nself-intersection check (the lens has none: every method visits the whole mesh)\n");
    std::size_t lode_pairs = 0;
    double lode_1 = 0, lode_n = 0;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      lode_1 = best_of(opt.repeat, [&] { lode_pairs = lode::kernels::self_intersections(mv).size(); });
    }
    lode_n = best_of(opt.repeat, [&] { lode_pairs = lode::kernels::self_intersections(mv).size(); });
    bool any = false;
    const double cgal_does = best_of(opt.repeat, [&] { any = PMP::does_self_intersect<CGAL::Sequential_tag>(sm); });
    std::vector<std::pair<SM::Face_index, SM::Face_index>> pairs;
    const double cgal_all = best_of(
        opt.repeat, [&] { PMP::self_intersections<CGAL::Sequential_tag>(faces(sm), sm, std::back_inserter(pairs)); },
        [&] { pairs.clear(); });
    rep.add("self.lode_s_1thread", lode_1);
    rep.add("self.lode_s_all_threads", lode_n);
    rep.add("self.cgal_does_self_intersect_s", cgal_does);
    rep.add("self.cgal_self_intersections_s", cgal_all);
    rep.add("self.lode_pairs", static_cast<double>(lode_pairs));
    rep.add("self.cgal_pairs", static_cast<double>(pairs.size()));
    rep.add("self.cgal_does_self_intersect", any ? 1 : 0);
    rep.ratio("self.ratio_cgal_does_self_intersect_over_lode_1thread", cgal_does, lode_1, 0);
    rep.ratio("self.ratio_cgal_self_intersections_over_lode_1thread", cgal_all, lode_1, 0);
    rep.ratio("self.ratio_cgal_self_intersections_over_lode_all_threads", cgal_all, lode_n, 0);
  }

  reconstruct_cases(opt, rep);

  write_json(opt, rep);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_cgal_compare: %s\n", e.what());
  return 1;
}
