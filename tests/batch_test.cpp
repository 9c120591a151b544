// `lode batch` and lode::run_batch: a batch of generated orebodies with broken jobs among them
// (the others succeed, the summary records the failures), shards that together run every job
// exactly once, outputs byte-identical with 1 and 2 concurrent jobs, and manifest validation that
// names the job and field and runs nothing.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <fstream>
#include <set>

#include "lode/batch.hpp"
#include "lode/error.hpp"
#include "lode/generate.hpp"
#include "lode/io.hpp"
#include "support/test_support.hpp"

using namespace lode;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Three small orebodies with control lines in `dir`, plus a garbage mesh.
void write_models(const fs::path& dir) {
  for (int k = 0; k < 3; ++k) {
    GenerateParams body;
    body.seed = static_cast<uint64_t>(10 + k);
    body.triangles = 3000;
    GenerateLinesParams lines;
    lines.sections = 2;
    lines.open_lines = 1;
    lines.crossing_pairs = 0;
    lines.points_per_line = 60;
    const std::string name = "body" + std::to_string(k);
    io::write_mesh(generate_orebody(body), dir / (name + ".ply"));
    io::write_polylines(generate_control_lines(body, lines), dir / (name + ".csv"));
  }
  write_text(dir / "garbage.ply", "this is not a mesh\n");
}

// A manifest of 11 jobs over the models in `in` (absolute paths), outputs relative to the
// manifest. Job 4 reads a garbage file and job 7 a missing one.
json manifest_json(const fs::path& in) {
  auto p = [&](const std::string& name) { return (in / name).string(); };
  json jobs = json::array();
  for (int k = 0; k < 3; ++k) {
    const std::string b = "body" + std::to_string(k);
    jobs.push_back({{"command", "update"},
                    {"params", {{"mesh", p(b + ".ply")}, {"lines", p(b + ".csv")}, {"out", b + "_updated.ply"}, {"rings", 6}}},
                    {"report", b + "_update.json"}});
  }
  jobs.push_back({{"command", "check"}, {"params", {{"mesh", p("body0.ply")}}}, {"report", "body0_check.json"}});
  jobs.push_back({{"command", "check"}, {"params", {{"mesh", p("garbage.ply")}}}, {"report", "garbage_check.json"}});
  jobs.push_back({{"command", "convert"}, {"params", {{"input", p("body1.ply")}, {"output", "body1.obj"}}}});
  jobs.push_back({{"command", "repair"}, {"params", {{"mesh", p("body2.ply")}, {"out", "body2_repaired.ply"}, {"report", "body2_repair.json"}}}});
  jobs.push_back({{"command", "update"},
                  {"params", {{"mesh", p("no_such_mesh.ply")}, {"lines", p("body0.csv")}, {"out", "never.ply"}}}});
  jobs.push_back({{"command", "update"},
                  {"params",
                   {{"mesh", p("body1.ply")},
                    {"lines", p("body1.csv")},
                    {"out", "body1_bilaplacian.ply"},
                    {"energy", "bilaplacian"},
                    {"no-self-intersections", false}}}});
  jobs.push_back({{"command", "check"}, {"params", {{"mesh", p("body2.ply")}, {"no-self-intersections", true}}}});
  jobs.push_back({{"command", "simplify"},
                  {"params", {{"mesh", p("body0.ply")}, {"out", "body0_simplified.ply"}, {"ratio", 0.5},
                              {"lock-lines", p("body0.csv")}, {"lock-distance", 20.0}}},
                  {"report", "body0_simplify.json"}});
  return {{"jobs", jobs}};
}

json read_json(const fs::path& p) { return json::parse(test::read_text(p)); }

}  // namespace

TEST(Batch, BrokenJobsAreRecordedAndTheOthersSucceed) {
  test::TempDir in, out;
  write_models(in.path());
  write_text(out / "manifest.json", manifest_json(in.path()).dump(1));
  auto r = test::run_lode({"batch", (out / "manifest.json").string(), "--jobs", "2", "--summary", (out / "summary.json").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;  // some jobs failed
  EXPECT_NE(r.err.find("job 4 (check) failed"), std::string::npos) << r.err;
  const json s = read_json(out / "summary.json");
  EXPECT_EQ(s["command"], "batch");
  EXPECT_EQ(s["jobs_total"], 11);
  EXPECT_EQ(s["jobs_in_shard"], 11);
  EXPECT_EQ(s["failed"], 2);
  EXPECT_EQ(s["ok"], 9);
  ASSERT_EQ(s["jobs"].size(), 11u);
  for (std::size_t k = 0; k < 11; ++k) {
    const json& j = s["jobs"][k];
    EXPECT_EQ(j["index"], k);
    EXPECT_TRUE(j["timings_s"].contains("job"));
    if (k == 4 || k == 7) {
      EXPECT_EQ(j["status"], "failed") << j.dump();
      EXPECT_EQ(j["exit_code"], 2);
      EXPECT_TRUE(j["figures"].empty());
    } else {
      EXPECT_EQ(j["status"], "ok") << j.dump();
      EXPECT_EQ(j["exit_code"], 0);
      EXPECT_FALSE(j["figures"].empty());
    }
  }
  EXPECT_NE(s["jobs"][4]["error"].get<std::string>().find("garbage.ply"), std::string::npos);
  EXPECT_NE(s["jobs"][7]["error"].get<std::string>().find("no_such_mesh.ply"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "garbage_check.json"));  // a failed job writes nothing
  EXPECT_FALSE(fs::exists(out / "never.ply"));

  // The outputs are there and what the pipelines promise; the reports are the commands' own.
  for (int k = 0; k < 3; ++k) {
    const std::string b = "body" + std::to_string(k);
    const Mesh m = io::read_mesh(out / (b + "_updated.ply"));
    EXPECT_TRUE(check(m).valid) << b;
    const json rep = read_json(out / (b + "_update.json"));
    EXPECT_EQ(rep["command"], "update");
    EXPECT_EQ(rep["snap_ratio"], 1.0);
    EXPECT_EQ(rep["output"]["faces"], m.num_faces());
    EXPECT_EQ(s["jobs"][k]["figures"]["output_faces"], m.num_faces());
    EXPECT_TRUE(rep["timings_s"].contains("deform"));
  }
  EXPECT_EQ(read_json(out / "body0_check.json")["valid"], true);
  EXPECT_EQ(read_json(out / "body2_repair.json")["command"], "repair");
  EXPECT_EQ(io::read_mesh(out / "body1.obj"), io::read_mesh(in / "body1.ply"));
  EXPECT_EQ(s["jobs"][5]["figures"]["faces"], io::read_mesh(in / "body1.ply").num_faces());
  const json simp = read_json(out / "body0_simplify.json");
  EXPECT_EQ(simp["command"], "simplify");
  EXPECT_EQ(simp["ratio"], 0.5);
  EXPECT_EQ(simp["target_reached"], true);
  EXPECT_LT(simp["output"]["faces"].get<std::size_t>(), io::read_mesh(in / "body0.ply").num_faces());
  EXPECT_EQ(s["jobs"][10]["figures"]["output_faces"], simp["output"]["faces"]);
}

TEST(Batch, ShardsTogetherRunEveryJobOnce) {
  test::TempDir in, out;
  write_models(in.path());
  write_text(out / "manifest.json", manifest_json(in.path()).dump(1));
  std::multiset<std::size_t> ran;
  for (const char* shard : {"0/2", "1/2"}) {
    const std::string name = std::string("summary_") + shard[0] + ".json";
    auto r = test::run_lode({"batch", (out / "manifest.json").string(), "--shard", shard, "--summary", (out / name).string(), "-q"});
    EXPECT_EQ(r.exit_code, 1) << r.err;  // each shard has one broken job (4 and 7)
    EXPECT_TRUE(r.err.empty()) << r.err;
    const json s = read_json(out / name);
    EXPECT_EQ(s["shard"]["count"], 2);
    EXPECT_EQ(s["jobs_in_shard"], shard[0] == '0' ? 6 : 5);
    for (const auto& j : s["jobs"]) {
      const std::size_t k = j["index"];
      EXPECT_EQ(k % 2, static_cast<std::size_t>(shard[0] - '0'));
      ran.insert(k);
    }
  }
  ASSERT_EQ(ran.size(), 11u);
  for (std::size_t k = 0; k < 11; ++k) EXPECT_EQ(ran.count(k), 1u) << k;
  // More shards than jobs: the extra shards run nothing and succeed.
  auto empty = test::run_lode({"batch", (out / "manifest.json").string(), "--shard", "11/12", "--summary",
                               (out / "summary_11.json").string(), "-q"});
  EXPECT_EQ(empty.exit_code, 0) << empty.err;
  EXPECT_EQ(read_json(out / "summary_11.json")["jobs_in_shard"], 0);
}

TEST(Batch, OutputsAreByteIdenticalWithOneOrTwoJobsAtOnce) {
  test::TempDir in, one, two;
  write_models(in.path());
  for (const auto* dir : {&one, &two}) write_text(*dir / "manifest.json", manifest_json(in.path()).dump(1));
  auto a = test::run_lode({"batch", (one / "manifest.json").string(), "--jobs", "1", "-q"});
  auto b = test::run_lode({"batch", (two / "manifest.json").string(), "--jobs", "2", "--threads", "2", "-q"});
  EXPECT_EQ(a.exit_code, 1) << a.err;
  EXPECT_EQ(b.exit_code, 1) << b.err;
  std::size_t compared = 0;
  for (const auto& e : fs::directory_iterator(one.path())) {
    const auto name = e.path().filename().string();
    if (e.path().extension() != ".ply" && e.path().extension() != ".obj") continue;
    ASSERT_TRUE(fs::exists(two / name)) << name;
    EXPECT_EQ(test::read_text(e.path()), test::read_text(two / name)) << name;
    ++compared;
  }
  EXPECT_EQ(compared, 7u);  // three updates, the bi-Laplacian update, the conversion, the repair, the simplification
}

TEST(Batch, InvalidManifestsNameTheJobAndFieldAndRunNothing) {
  test::TempDir in, out;
  write_models(in.path());
  const json good = manifest_json(in.path());
  auto expect_refused = [&](json m, const std::string& words) {
    write_text(out / "bad.json", m.dump());
    auto r = test::run_lode({"batch", (out / "bad.json").string(), "--summary", (out / "s.json").string()});
    EXPECT_EQ(r.exit_code, 2) << words;
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "s.json"));
    EXPECT_FALSE(fs::exists(out / "body0_updated.ply"));  // nothing ran
  };
  json m = good;
  m["jobs"][3]["command"] = "chekc";
  expect_refused(m, "job 3: unknown command 'chekc'");
  m = good;
  m["jobs"][2]["params"].erase("lines");
  expect_refused(m, "job 2 (update): missing required field 'lines'");
  m = good;
  m["jobs"][1]["params"]["out"] = (in / "body1.ply").string();
  expect_refused(m, "job 1 (update): field 'out': output");
  m = good;
  m["jobs"][6]["params"]["out"] = "body0_updated.ply";  // job 0's output
  expect_refused(m, "is also the output 'out' of job 0");
  m = good;
  m["jobs"][9]["params"]["mesh"] = "body1_updated.ply";  // reads what job 1 writes
  expect_refused(m, "job 1 (update): field 'out': output");
  m = good;
  m["jobs"][0]["params"]["rings"] = -2;
  expect_refused(m, "job 0 (update): field 'rings' must be a non-negative integer");
  m = good;
  m["jobs"][0]["params"]["rigns"] = 2;
  expect_refused(m, "job 0 (update): unknown option 'rigns'");
  m = good;
  m["jobs"][0]["params"]["out"] = "x.xyz";
  expect_refused(m, "job 0 (update): field 'out'");
  m = good;
  m["jobs"][8]["params"]["energy"] = "thin";
  expect_refused(m, "job 8 (update): field 'energy' must be one of laplacian, bilaplacian");
  m = good;
  m["jobs"][5]["colour"] = "red";
  expect_refused(m, "job 5: unknown field 'colour'");
  m = good;
  m["jobs"][10]["params"].erase("ratio");
  expect_refused(m, "job 10 (simplify): give field 'ratio' or 'faces', and/or 'max-error'");
  m = good;
  m["jobs"][10]["params"].erase("lock-distance");
  expect_refused(m, "job 10 (simplify): fields 'lock-lines' and 'lock-distance' go together");
  write_text(out / "bad.json", "{\"jobs\": [");
  auto r = test::run_lode({"batch", (out / "bad.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  EXPECT_EQ(test::run_lode({"batch", (out / "bad.json").string(), "--shard", "2/2"}).exit_code, 2);
  EXPECT_EQ(test::run_lode({"batch", (out / "none.json").string()}).exit_code, 2);
}

TEST(Batch, LibraryApiIsolatesJobsAndHonoursCancel) {
  test::TempDir in;
  write_models(in.path());
  const std::string text = manifest_json(in.path()).dump();
  // A report writer that throws for one job fails that job only.
  BatchParams p;
  p.jobs = 2;
  p.report_writer = [](const BatchJob& job, const BatchJobResult& r) -> std::string {
    if (r.index == 1) throw std::runtime_error("writer broke on purpose");
    return job.command + "\n";
  };
  const BatchResult r = run_batch(text, p, in.path());
  ASSERT_EQ(r.results.size(), 11u);
  EXPECT_EQ(r.failed, 3u);
  EXPECT_EQ(r.results[1].status, JobStatus::failed);
  EXPECT_EQ(r.results[1].exit_code, 3);
  EXPECT_NE(r.results[1].error.find("writer broke on purpose"), std::string::npos);
  EXPECT_EQ(r.results[0].status, JobStatus::ok);
  EXPECT_TRUE(std::holds_alternative<UpdateReport>(r.results[0].details));
  EXPECT_EQ(test::read_text(in / "body0_update.json"), "update\n");
  EXPECT_EQ(r.exit_code(), 1);
  const json summary = json::parse(batch_summary_json(r));
  EXPECT_EQ(summary["jobs"][1]["status"], "failed");

  // A raised cancel flag: nothing starts.
  std::atomic<bool> cancel{true};
  BatchParams c;
  c.control.cancel = &cancel;
  std::size_t progress_calls = 0;
  c.control.progress = [&](std::string_view, double f) {
    ++progress_calls;
    EXPECT_GT(f, 0.0);
    EXPECT_LE(f, 1.0);
  };
  BatchManifest m = parse_manifest(text, "m", in.path());
  m.jobs.resize(3);
  for (auto& j : m.jobs)
    for (auto& [k, v] : j.params)
      if (k == "out") v = std::get<std::string>(v) + ".cancelled.ply";
  for (auto& j : m.jobs) j.report.clear();
  const BatchResult rc = run_batch(m, c);
  EXPECT_EQ(rc.failed, 3u);
  EXPECT_EQ(progress_calls, 3u);
  for (const auto& job : rc.results) {
    EXPECT_EQ(job.exit_code, 130);
    EXPECT_NE(job.error.find("cancelled"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(in / "body0_updated.ply.cancelled.ply"));

  // Validation errors from the library name the manifest, the job and the field.
  m.jobs[2].params.emplace_back("sample", BatchValue(std::string("eight")));
  try {
    validate_manifest(m);
    ADD_FAILURE() << "accepted a string for sample";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("m: job 2 (update): field 'sample'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_shard("1/1"), InvalidInput);
  EXPECT_THROW(parse_shard("a/2"), InvalidInput);
  EXPECT_EQ(parse_shard("3/4").index, 3u);
}

TEST(Batch, HelpListsTheOptions) {
  auto r = test::run_lode({"batch", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* o : {"--jobs", "--shard", "--summary", "--threads", "--quiet"})
    EXPECT_NE(r.out.find(o), std::string::npos) << o;
}
