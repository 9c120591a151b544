// Shared pieces of the `lode` command: the options every command takes, the registry of
// commands, and helpers for reports and output paths. Exit codes: 0 done, 1 ran but the result
// has defects, 2 bad input or usage (nothing written), 3 internal error.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "engine/src/report_json.hpp"
#include "lode/control.hpp"
#include "lode/io.hpp"
#include "lode/mesh.hpp"
#include "lode/view.hpp"

#include <mutex>
#include <optional>
#include <string_view>

namespace lode::cli {

/// Reports keep their keys in the order written.
using Json = nlohmann::ordered_json;

inline constexpr int kExitOk = 0, kExitDefects = 1, kExitBadInput = 2, kExitInternal = 3;

class ProgressBar;

struct Common {
  int threads = 0;     ///< 0: all cores
  bool quiet = false;  ///< no human summary on stderr
  double max_memory_mb = 0;  ///< refuse inputs whose estimated peak exceeds this (0: no limit)
  /// Given to every pipeline: the cancel flag is raised by SIGINT/SIGTERM, so an interrupted run
  /// stops at its next stage boundary and writes nothing (exit 130).
  RunControl control;
  /// --element NAME (repeatable) of the commands that read a mesh, lines or points: the OMF
  /// elements to read, each input taking those of its kind (io::ElementPicker, made at the first
  /// read).
  std::vector<std::string> elements;
  std::optional<io::ElementPicker> picker;
  /// --units m|ft ("" unless given), and the unit the first mesh read declares (GOCAD AXIS_UNIT,
  /// OMF units; "" when none): units() picks the option, else the file's, else metres.
  std::string units, file_units;
  /// The command's progress line (main.cpp), erased by say() before a line is printed.
  ProgressBar* bar = nullptr;
};

/// The model's length unit for reports and views: --units, else what the input mesh says, else "m".
std::string units(const Common& common);
/// The key suffixes of that unit for the reports (report_json.hpp: max_gap_m, area_m2, volume_m3).
inline reports::Units report_units(const Common& common) { return {units(common)}; }

/// Adds --element NAME (repeatable: the OMF elements to read) to a command that reads a mesh,
/// lines or points.
void add_element_option(CLI::App& app, Common& common);
/// Read a mesh, polylines or points, --element applying as io::ElementPicker says (an OMF input
/// without a name of its kind: its only surface, every line set, every point set), printing what
/// the read skipped (OMF elements, attributes) unless --quiet. The first input that declares a
/// length unit gives units() its default.
Mesh read_mesh_input(const std::string& path, Common& common);
Polylines read_lines_input(const std::string& path, Common& common);
PointSet read_points_input(const std::string& path, Common& common);
/// After a command's reads: InvalidInput for an --element name that no input read.
void check_elements(Common& common);

inline constexpr int kExitInterrupted = 130;

/// Throws InvalidInput when a run on `mesh` would need more memory than --max-memory allows
/// (estimated from its vertex and face counts with the per-element cost measured for `command`).
void check_memory(const Common& common, std::size_t vertices, std::size_t faces, const std::string& command);

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Checks for numeric options with a plain message ("must be greater than 0"), where CLI11's
/// own PositiveNumber prints the whole range of a double, 300 digits long.
const CLI::Validator& positive();
const CLI::Validator& non_negative();
/// Range checks in the same words: "--faces: must be at least 4 (given: 0)", "--min-quality:
/// must be between 0 and 1 (given: 2)".
CLI::Validator at_least(double min);
CLI::Validator between(double lo, double hi);

/// Adds --threads and --quiet to a subcommand.
void add_common_options(CLI::App& app, Common& common);

/// Writes a JSON report atomically (pretty-printed, trailing newline).
void write_report(const std::filesystem::path& path, const Json& report);

/// Throws InvalidInput unless every output differs from every input (and from each other).
void check_outputs(const std::vector<std::filesystem::path>& outputs, const std::vector<std::filesystem::path>& inputs);

/// Prints a line to stderr unless quiet.
void say(const Common& common, const std::string& line);

// One adder per command (engine/cli/cmd_*.cpp).
Command add_check(CLI::App& root, Common& common);
Command add_convert(CLI::App& root, Common& common);
Command add_generate(CLI::App& root, Common& common);
Command add_update(CLI::App& root, Common& common);
Command add_simplify(CLI::App& root, Common& common);
Command add_repair(CLI::App& root, Common& common);
Command add_snap(CLI::App& root, Common& common);
Command add_clip(CLI::App& root, Common& common);
Command add_loft(CLI::App& root, Common& common);
Command add_section(CLI::App& root, Common& common);
Command add_splice(CLI::App& root, Common& common);
Command add_batch(CLI::App& root, Common& common);
Command add_reconstruct(CLI::App& root, Common& common);
Command add_model(CLI::App& root, Common& common);
Command add_view(CLI::App& root, Common& common);

/// --view FILE of update, snap, clip and reconstruct (engine/cli/cmd_view.cpp). check_view_output
/// runs first (InvalidInput, so exit 2 with nothing written, when the name is not .html or the
/// build has no viewer); view_page builds the page before any output is written; the command
/// then writes it with io::write_file_atomically after its other outputs.
void add_view_option(CLI::App& app, std::string& view);
void check_view_output(const std::string& view);
std::string view_page(const ViewInput& input, const Common& common);

/// A one-line progress bar on stderr for long stages, drawn only when stderr is a terminal
/// (isatty) and the run is not --quiet. Give callback() to a pipeline as RunControl::progress;
/// it is safe to call from several threads. The bar erases itself when the fraction reaches 1
/// and in finish() / the destructor, so the summary line follows on a clean line.
class ProgressBar {
 public:
  ProgressBar(const Common& common, std::string label);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  /// Draws `fraction` (0..1) done, with the stage name; a no-op when not enabled.
  void update(std::string_view stage, double fraction);
  /// For RunControl::progress (captures this bar: keep it alive while the pipeline runs).
  [[nodiscard]] std::function<void(std::string_view, double)> callback();
  void finish();

 private:
  std::mutex mutex_;
  bool enabled_ = false, drawn_ = false;
  std::string label_, last_;  // last_: the line drawn last (an unchanged line is not redrawn)
  std::string stage_;         // the stage and fraction drawn last
  double fraction_ = 0;
};

// The report builders (engine/src/report_json.cpp, shared with the library's callers), under
// the names the commands and `lode batch` use.
using reports::check_report_json;
using reports::model_report_json;
using reports::reconstruct_report_json;
using reports::repair_report_json;
using reports::section_report_json;
using reports::simplify_has_defects;
using reports::simplify_report_json;
using reports::snap_report_json;
using reports::timings_json;
using reports::update_report_json;

}  // namespace lode::cli
