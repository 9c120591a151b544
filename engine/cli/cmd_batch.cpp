// `lode batch MANIFEST [--jobs N] [--shard I/N] [--summary S.json]`: runs the jobs of a manifest
// (see lode/batch.hpp for its format) concurrently on one TBB arena, each job isolated, and
// writes a summary. Job reports have the same JSON as `lode COMMAND --report`. Exit 0 when every
// job of the shard is ok, 1 when any has defects or failed (the summary says which and why),
// 2 for an invalid manifest or usage (nothing run).
#include <sstream>

#include "engine/cli/cli.hpp"
#include "lode/batch.hpp"
#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::cli {

namespace {

std::string param_text(const BatchJob& job, std::string_view name) {
  for (const auto& [k, v] : job.params)
    if (k == name)
      if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return {};
}

std::vector<std::string> param_list(const BatchJob& job, std::string_view name) {
  for (const auto& [k, v] : job.params)
    if (k == name)
      if (const auto* s = std::get_if<std::vector<std::string>>(&v)) return *s;
  return {};
}

// The JSON `lode COMMAND --report` writes, for a job that ran (paths resolved).
std::string job_report(const BatchJob& job, const BatchJobResult& r) {
  Json j;
  j["command"] = job.command;
  j["units"] = r.units;
  const reports::Units u{r.units};
  Json timings = timings_json(r.timings_s);
  if (const auto* c = std::get_if<CheckReport>(&r.details)) {
    j["mesh"] = param_text(job, "mesh");
    j.update(check_report_json(*c, u));
  } else if (const auto* up = std::get_if<UpdateReport>(&r.details)) {
    j["mesh"] = param_text(job, "mesh");
    j["lines"] = param_text(job, "lines");
    j["out"] = param_text(job, "out");
    j.update(update_report_json(*up, u));
  } else if (const auto* s = std::get_if<SnapReport>(&r.details)) {
    j["mesh"] = param_text(job, "mesh");
    j["out"] = param_text(job, "out");
    j.update(snap_report_json(*s, u));
  } else if (const auto* p = std::get_if<RepairReport>(&r.details)) {
    j["mesh"] = param_text(job, "mesh");
    j["out"] = param_text(job, "out");
    j.update(repair_report_json(*p, u));
  } else if (const auto* l = std::get_if<LoftReport>(&r.details)) {  // as cmd_loft.cpp writes it
    j["lines"] = param_text(job, "lines");
    j["out"] = param_text(job, "out");
    j["strings"] = l->strings;
    j["strings_reversed"] = l->strings_reversed;
    j["output"] = {{"vertices", l->points}, {"faces", l->triangles}};
    j["points_inserted"] = l->points_inserted;
    j["min_angle_deg"] = l->min_angle_deg;
    j["self_intersecting_pairs"] = l->self_intersecting_pairs;
    j["timings_s"] = timings_json(l->timings_s);
  } else if (const auto* sp = std::get_if<SpliceReport>(&r.details)) {  // as cmd_loft.cpp writes it
    j["meshes"] = param_list(job, "mesh");
    j["out"] = param_text(job, "out");
    j["input"] = {{"faces", sp->input_faces}};
    j["output"] = {{"vertices", sp->output_vertices}, {"faces", sp->output_faces}};
    j["border_edges_split"] = sp->border_edges_split;
    j["seam_vertices_merged"] = sp->seam_vertices_merged;
    j["border_edges_left"] = sp->border_edges_left;
    j["timings_s"] = timings_json(sp->timings_s);
  } else if (const auto* si = std::get_if<SimplifyOutcome>(&r.details)) {  // as cmd_simplify.cpp writes it
    j["mesh"] = param_text(job, "mesh");
    j["out"] = param_text(job, "out");
    auto number = [&](std::string_view name) -> Json {
      for (const auto& [k, v] : job.params)
        if (k == name)
          if (const auto* d = std::get_if<double>(&v)) return *d;
      return nullptr;
    };
    if (!param_text(job, "lock-lines").empty()) {
      j["lock_lines"] = param_text(job, "lock-lines");
      j[u.len("lock_distance")] = number("lock-distance");
    }
    j["ratio"] = number("ratio");
    const Json faces = number("faces");
    j["faces"] = faces.is_null() ? faces : Json(static_cast<uint64_t>(faces.get<double>()));
    j[u.len("max_error_limit")] = number("max-error");
    const Json angle = number("feature-angle");
    j["feature_angle_deg"] = angle.is_null() ? Json(SimplifyParams{}.feature_angle_deg) : angle;
    j.update(simplify_report_json(si->report, si->output_check, u));
  } else if (const auto* cv = std::get_if<ConvertReport>(&r.details)) {
    j["input"] = param_text(job, "input");
    j["out"] = param_text(job, "output");
    if (cv->polylines)
      j["output"] = {{"polylines", cv->lines}, {"points", cv->points}};
    else
      j["output"] = {{"vertices", cv->vertices}, {"faces", cv->faces}};
  }
  // The batch's timings (read, the pipeline's stages, write, job) replace the pipeline's own.
  j["timings_s"] = std::move(timings);
  return j.dump(2) + "\n";
}

}  // namespace

Command add_batch(CLI::App& root, Common& common) {
  auto* app = root.add_subcommand("batch", "Run the jobs of a manifest (check, update, snap, clip, repair, convert, "
                                           "loft, splice, simplify) concurrently, each isolated, and write a summary");
  struct Opts {
    std::string manifest, shard = "0/1", summary;
    unsigned jobs = 0;
  };
  auto o = std::make_shared<Opts>();
  app->add_option("manifest", o->manifest,
                  "Manifest JSON: {\"jobs\": [{\"command\", \"params\" (CLI long option names), \"report\"}]}; "
                  "relative paths are taken from its directory")
      ->required();
  app->add_option("--jobs", o->jobs, "Jobs run at once (0: one per thread of the arena)")->default_val(0);
  app->add_option("--shard", o->shard,
                  "Run only shard I of N: the jobs k with k mod N = I (for Slurm job arrays, Kubernetes Indexed Jobs)")
      ->default_val("0/1");
  app->add_option("--summary", o->summary, "Write the summary JSON here (every job's status, exit code, figures, timings)");
  add_common_options(*app, common);
  return {app, [o, &common]() {
            const BatchManifest manifest = read_manifest(o->manifest);
            BatchParams p;
            p.shard = parse_shard(o->shard);
            p.jobs = o->jobs;
            p.threads = static_cast<unsigned>(common.threads);
            p.report_writer = job_report;
            validate_manifest(manifest);
            if (!o->summary.empty()) {
              BatchFiles files = batch_files(manifest);
              files.inputs.emplace_back(o->manifest);
              files.inputs.insert(files.inputs.end(), files.outputs.begin(), files.outputs.end());
              check_outputs({o->summary}, files.inputs);
            }
            ProgressBar bar(common, "batch");
            p.control.progress = bar.callback();
            p.control.cancel = common.control.cancel;  // SIGINT/SIGTERM: jobs not started are cancelled
            const BatchResult r = run_batch(manifest, p);
            bar.finish();
            if (!o->summary.empty()) io::write_file_atomically(o->summary, batch_summary_json(r));
            for (const auto& job : r.results)
              if (job.status == JobStatus::failed)
                say(common, "job " + std::to_string(job.index) + " (" + job.command + ") failed, exit " +
                                std::to_string(job.exit_code) + ": " + job.error);
            std::ostringstream s;
            s.precision(4);
            s << o->manifest << ": shard " << r.shard.index << "/" << r.shard.count << ", " << r.results.size() << " of "
              << r.total_jobs << " jobs: " << r.ok << " ok, " << r.defects << " with defects, " << r.failed
              << " failed; " << r.jobs << " at once on " << r.threads << " threads, " << r.wall_s << " s";
            say(common, s.str());
            if (!o->summary.empty()) say(common, "summary: " + o->summary);
            return r.exit_code();
          }};
}

}  // namespace lode::cli
