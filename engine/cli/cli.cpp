// Shared helpers of the `lode` command; see cli.hpp.
#include "engine/cli/cli.hpp"

#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <algorithm>
#include <iostream>

#include <unistd.h>

#include "lode/error.hpp"
#include "lode/io.hpp"

namespace lode::cli {

void check_memory(const Common& common, std::size_t vertices, std::size_t faces, const std::string& command) {
  if (!(common.max_memory_mb > 0)) return;
  // Peak bytes per face measured with /usr/bin/time on 1M-face lenses (README, Resources): the
  // mesh, its corner table, the Embree tree, scratch and the output buffer. Vertices are about
  // half the faces on a closed mesh; their cost is folded in, and counted apart for meshes that
  // are mostly vertices.
  const double per_face = command == "update" || command == "snap" || command == "clip" ? 200.0 : 170.0;
  const double bytes = per_face * static_cast<double>(faces) + 48.0 * static_cast<double>(vertices);
  const double mb = bytes / (1024.0 * 1024.0);
  if (mb > common.max_memory_mb)
    throw InvalidInput(command + ": the input (" + std::to_string(vertices) + " vertices, " + std::to_string(faces) +
                       " faces) needs about " + std::to_string(static_cast<long>(mb)) + " MB, more than --max-memory " +
                       std::to_string(static_cast<long>(common.max_memory_mb)) + " MB");
}

namespace {

// A number whose range is `ok`; the message says the range (`must`) and the value given, in the
// form CLI11 prefixes with the option's name: "--faces: must be at least 4 (given: 0)".
CLI::Validator number_check(std::function<bool(double)> ok, std::string must, std::string name) {
  return CLI::Validator(
      [ok = std::move(ok), must](std::string& text) -> std::string {
        double v = 0;
        try {
          std::size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "'" + text + "' is not a number";
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
        if (!ok(v)) return "must be " + must + " (given: " + text + ")";
        return {};
      },
      std::move(name));
}

// 4, 0.5, 1e-06: the shortest text of a bound.
std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const CLI::Validator& positive() {
  static const CLI::Validator v = number_check([](double x) { return x > 0; }, "greater than 0", "POSITIVE");
  return v;
}

const CLI::Validator& non_negative() {
  static const CLI::Validator v = number_check([](double x) { return x >= 0; }, "0 or more", "NONNEGATIVE");
  return v;
}

CLI::Validator at_least(double min) {
  return number_check([min](double x) { return x >= min; }, "at least " + number_text(min), ">=" + number_text(min));
}

CLI::Validator between(double lo, double hi) {
  return number_check([lo, hi](double x) { return x >= lo && x <= hi; },
                      "between " + number_text(lo) + " and " + number_text(hi),
                      "[" + number_text(lo) + ", " + number_text(hi) + "]");
}

void add_common_options(CLI::App& app, Common& common) {
  app.add_option("--threads", common.threads, "Worker threads for this run (0: all cores)")
      ->default_val(0)
      ->check(non_negative());
  app.add_flag("--quiet,-q", common.quiet, "No summary on stderr");
  app.add_option("--units", common.units,
                 "Length unit of the model, for reports and views (default: what the input says, GOCAD AXIS_UNIT "
                 "or OMF units, else m)")
      ->check(CLI::IsMember({"m", "ft"}));
  app.add_option("--max-memory", common.max_memory_mb,
                 "Refuse inputs whose estimated peak memory exceeds this many MB (0: no limit)")
      ->default_val(0.0)
      ->check(non_negative());
}

void add_element_option(CLI::App& app, Common& common) {
  app.add_option("--element", common.elements,
                 "OMF inputs: the element to read, by name or #N (the N-th of its kind); repeat for several. Each "
                 "input reads the named elements of its kind (default: the only surface, every line set, every "
                 "point set)");
}

std::string units(const Common& common) {
  if (!common.units.empty()) return common.units;
  return common.file_units.empty() ? "m" : common.file_units;
}

namespace {

// Runs one read through the command's element picker, then prints its warnings and takes the
// file's unit when none was taken yet.
template <class Read>
auto read_input(const std::string& path, Common& common, Read read) {
  if (!common.picker) common.picker.emplace(common.elements);
  common.picker->set_cancel(common.control.cancel);
  if (common.control.progress) common.control.progress("read " + std::filesystem::path(path).filename().string(), 0.0);
  std::vector<std::string> warnings;
  auto value = read(*common.picker, &warnings);
  // The readers poll the flag while they parse; a signal in the read's last lines is honoured
  // here (so a command without a pipeline, convert, stops too).
  if (common.control.cancel && common.control.cancel->load()) throw Cancelled("interrupted while reading " + path);
  for (const std::string& w : warnings) say(common, "warning: " + w);
  if (common.file_units.empty()) common.file_units = io::length_unit_of(path);
  return value;
}

}  // namespace

Mesh read_mesh_input(const std::string& path, Common& common) {
  return read_input(path, common, [&](io::ElementPicker& p, std::vector<std::string>* w) { return p.read_mesh(path, w); });
}

Polylines read_lines_input(const std::string& path, Common& common) {
  return read_input(path, common,
                    [&](io::ElementPicker& p, std::vector<std::string>* w) { return p.read_polylines(path, w); });
}

PointSet read_points_input(const std::string& path, Common& common) {
  return read_input(path, common,
                    [&](io::ElementPicker& p, std::vector<std::string>* w) { return p.read_points(path, w); });
}

void check_elements(Common& common) {
  if (common.elements.empty()) return;
  if (!common.picker) common.picker.emplace(common.elements);
  common.picker->check();
}

void write_report(const std::filesystem::path& path, const Json& report) {
  io::write_file_atomically(path, report.dump(2) + "\n");
}

void check_outputs(const std::vector<std::filesystem::path>& outputs, const std::vector<std::filesystem::path>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].empty()) continue;
    for (const auto& in : inputs)
      if (!in.empty()) io::ensure_not_same_file(outputs[i], in);
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].empty() && std::filesystem::weakly_canonical(outputs[i]) == std::filesystem::weakly_canonical(outputs[j]))
        throw InvalidInput("output " + outputs[i].string() + " is given twice");
  }
}

void say(const Common& common, const std::string& line) {
  if (common.quiet) return;
  if (common.bar) common.bar->finish();  // the line replaces the bar; the next progress redraws it
  std::cerr << line << '\n';
}

ProgressBar::ProgressBar(const Common& common, std::string label)
    : enabled_(!common.quiet && ::isatty(STDERR_FILENO) == 1), label_(std::move(label)) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(std::string_view stage, double fraction) {
  if (!enabled_) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (fraction >= 1.0) {  // done: erase the bar, so what the command prints next starts a clean line
    if (drawn_) std::cerr << "\r\033[K" << std::flush;
    drawn_ = false;
    return;
  }
  // Kernels report from several threads: a fraction that arrives after a larger one of the same
  // stage is dropped, so the line never goes back.
  if (drawn_ && stage == stage_ && fraction < fraction_) return;
  stage_ = stage, fraction_ = fraction;
  constexpr int kWidth = 30;
  const double f = std::clamp(fraction, 0.0, 1.0);
  const int filled = static_cast<int>(f * kWidth + 0.5);
  std::string line = "\r" + label_ + " [" + std::string(static_cast<std::size_t>(filled), '#') +
                     std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
  const int percent = static_cast<int>(f * 100 + 0.5);
  line += (percent < 10 ? "  " : percent < 100 ? " " : "") + std::to_string(percent) + "% ";
  line += std::string(stage.substr(0, 40));
  line += "\033[K";  // erase the rest of a longer previous line
  // Kernels report every hundredth of their work: most calls change nothing on the line.
  if (drawn_ && line == last_) return;
  std::cerr << line << std::flush;
  last_ = std::move(line);
  drawn_ = true;
}

std::function<void(std::string_view, double)> ProgressBar::callback() {
  return [this](std::string_view stage, double fraction) { update(stage, fraction); };
}

void ProgressBar::finish() {
  if (!enabled_) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (drawn_) std::cerr << "\r\033[K" << std::flush;
  drawn_ = false;
}

}  // namespace lode::cli
