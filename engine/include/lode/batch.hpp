// `lode batch`: many jobs (check, update, snap, clip, repair, convert, loft, splice, simplify) from one
// manifest, run concurrently on one oneTBB arena, each isolated (an exception in one job is
// recorded in its result and the others go on). Usable from a server as well as from the CLI:
// the library runs the pipelines, writes each job's outputs atomically and returns one result
// per job; it never prints.
//
// Manifest (JSON):
//
//   {"jobs": [
//     {"command": "update",
//      "params": {"mesh": "a.ply", "lines": "a.csv", "out": "a_new.ply", "rings": 8},
//      "report": "a_update.json"},
//     {"command": "check", "params": {"mesh": "a_new.ply"}}   <- refused: a_new.ply is job 0's output
//   ]}
//
// `params` uses the names of the CLI long options without the dashes (`lode COMMAND --help`
// lists them with defaults and units); flags are booleans, `splice`'s "mesh" is an array of
// paths, `convert` takes "input" and "output" (its positionals). "threads" and "quiet" are
// accepted and ignored (concurrency is the batch's). A job's "report" may also be given as
// params.report. Relative paths are relative to the manifest's directory (`base_dir`).
//
// Validation happens before anything runs (validate_manifest; run_batch calls it): an unknown
// command or option, a missing required option, a value of the wrong type or out of range, an
// output format the extension does not name, an output equal to an input or to another output
// (of any job: jobs run concurrently, so no job may read or overwrite what another writes) is an
// InvalidInput naming the job index and the field.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "lode/check.hpp"
#include "lode/control.hpp"
#include "lode/loft.hpp"
#include "lode/repair.hpp"
#include "lode/simplify.hpp"
#include "lode/snap.hpp"
#include "lode/splice.hpp"
#include "lode/update.hpp"

namespace lode {

/// One option value of a job: a flag, a number (integers too), a string, or a list of strings
/// (splice's meshes) or of numbers (update's direction as [dx, dy, dz]).
using BatchValue = std::variant<bool, double, std::string, std::vector<std::string>, std::vector<double>>;

struct BatchJob {
  std::string command;
  std::vector<std::pair<std::string, BatchValue>> params;  ///< option name (no dashes) -> value
  std::string report;  ///< optional report path (JSON); empty: none
};

struct BatchManifest {
  std::vector<BatchJob> jobs;
  std::filesystem::path base_dir;  ///< relative paths of the jobs are taken from here
  std::string name = "manifest";   ///< used in error messages (the file name)
};

/// Parses manifest JSON text. Throws InvalidInput naming `name` and, for a malformed job, its
/// index and field. Does not validate the jobs' options (validate_manifest does).
BatchManifest parse_manifest(std::string_view json_text, const std::string& name = "manifest",
                             const std::filesystem::path& base_dir = {});
/// Reads and parses a manifest file; base_dir is the file's directory.
BatchManifest read_manifest(const std::filesystem::path& path);

/// Throws InvalidInput naming the job index and field at fault (see the top of this file).
void validate_manifest(const BatchManifest& manifest);

/// Every file the manifest's jobs read and write (paths resolved; outputs include reports and a
/// DTM's string file), for a caller checking its own outputs (a summary) against them.
struct BatchFiles {
  std::vector<std::filesystem::path> inputs, outputs;
};
BatchFiles batch_files(const BatchManifest& manifest);

/// The commands a manifest may name, in the order listed in errors.
const std::vector<std::string>& batch_commands();

/// A deterministic share of the jobs: job k belongs to shard k mod count.
struct BatchShard {
  uint32_t index = 0, count = 1;
  [[nodiscard]] bool contains(std::size_t job) const noexcept { return job % count == index; }
};

enum class JobStatus : uint8_t {
  ok,       ///< ran, exit code 0
  defects,  ///< ran and wrote its outputs, but the result has defects (exit code 1)
  failed,   ///< threw: nothing of this job was written (error says why)
};
const char* to_string(JobStatus s) noexcept;

/// Counts a `convert` job reports.
struct ConvertReport {
  bool polylines = false;  ///< converted as polylines (else as a mesh)
  std::size_t vertices = 0, faces = 0, lines = 0, points = 0;
};

/// What a `simplify` job reports: the simplification and lode::check of its output.
struct SimplifyOutcome {
  SimplifyReport report;
  CheckReport output_check;
};

/// A key figure of a job's report: a flag, a count or a measure.
using BatchFigure = std::variant<bool, uint64_t, double>;

struct BatchJobResult {
  std::size_t index = 0;  ///< position in the manifest (not in the shard)
  std::string command;
  JobStatus status = JobStatus::failed;
  /// What `lode COMMAND` would have exited with: 0 done, 1 defects (or a ConstraintError),
  /// 2 bad input or unreadable / unwritable files, 3 internal error.
  int exit_code = 3;
  std::string error;  ///< the exception's message when failed
  std::vector<std::string> inputs, outputs;  ///< resolved paths; outputs include the report
  std::string report;                        ///< resolved report path, or empty
  /// The job's length unit, "m" or "ft" (its "units" option, else what its first input that
  /// declares one says, else "m"; empty when it failed before that): the figures and the report
  /// carry it in their keys (max_gap_m, area_m2, volume_m3).
  std::string units;
  std::vector<std::pair<std::string, BatchFigure>> figures;  ///< key figures of the report
  Timings timings_s;   ///< the pipeline's stages, plus "read", "write" and "job" (wall time of the job)
  /// The whole report of the pipeline that ran (monostate when the job failed).
  std::variant<std::monostate, CheckReport, UpdateReport, SnapReport, RepairReport, ConvertReport, LoftReport,
               SpliceReport, SimplifyOutcome>
      details;
};

/// Builds the text of a job's report from its parameters and result (the CLI passes one that
/// writes the same JSON as `lode COMMAND --report`). Called on the job's worker thread, only
/// for jobs that ran; a throw fails the job.
using BatchReportWriter = std::function<std::string(const BatchJob& job, const BatchJobResult& result)>;

struct BatchParams {
  /// Jobs running at once; 0: as many as the arena has threads.
  unsigned jobs = 0;
  /// Threads of the batch's arena (shared by the jobs' own parallel stages); 0: all cores, but
  /// at least `jobs`.
  unsigned threads = 0;
  BatchShard shard;
  /// Report writer; empty: a generic report {command, inputs, outputs, figures, timings_s}.
  BatchReportWriter report_writer;
  /// progress("job K COMMAND status", fraction of this shard's jobs done) is called after each
  /// job, from worker threads but never concurrently. A raised cancel flag is passed to the
  /// running jobs' pipelines; jobs not started yet fail with "cancelled".
  RunControl control;
};

struct BatchResult {
  std::string manifest;           ///< the manifest's name
  std::size_t total_jobs = 0;     ///< in the manifest
  BatchShard shard;
  unsigned jobs = 0, threads = 0; ///< concurrency used
  std::vector<BatchJobResult> results;  ///< this shard's jobs, in manifest order
  std::size_t ok = 0, defects = 0, failed = 0;
  double wall_s = 0;
  /// 0 when every job of the shard is ok, 1 otherwise (the results say which and why).
  [[nodiscard]] int exit_code() const noexcept { return ok == results.size() ? 0 : 1; }
};

/// Validates the whole manifest (every shard sees the same errors), then runs this shard's jobs.
/// Throws InvalidInput (nothing run) for an invalid manifest or parameters; never throws for a
/// job's failure.
BatchResult run_batch(const BatchManifest& manifest, const BatchParams& params = {});
BatchResult run_batch(std::string_view manifest_json, const BatchParams& params = {},
                      const std::filesystem::path& base_dir = {});

/// The summary as JSON text: manifest, shard, counts, then per job its index, command, status,
/// exit code, error, inputs, outputs, report, key figures and timings.
std::string batch_summary_json(const BatchResult& result);

/// Parses "I/N" (0 <= I < N); throws InvalidInput otherwise.
BatchShard parse_shard(std::string_view text);

}  // namespace lode
