// The JSON reports of the operations, built once for every caller: the `lode` command (which
// puts its own fields, the command and the paths, in front), `lode batch` and, as text through
// lode/report.hpp, the Python module. Keys keep the order written.
//
// Units: every length, area and volume says its unit in its key, as durations say seconds
// (timings_s) and angles degrees (min_angle_deg): max_gap_m, area_m2, volume_m3, or _ft, _ft2,
// _ft3 for a model in feet. An object whose members share one unit carries it once (hausdorff_m,
// edge_length_m, bbox_m), as timings_s does. Counts, ratios and flags have no suffix. The unit is
// the model's (the command's --units, else what the input declares, else metres); the report
// also names it once at the top ("units": "m").
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "lode/check.hpp"
#include "lode/control.hpp"
#include "lode/model.hpp"
#include "lode/reconstruct.hpp"
#include "lode/repair.hpp"
#include "lode/section.hpp"
#include "lode/simplify.hpp"
#include "lode/snap.hpp"
#include "lode/update.hpp"

namespace lode::reports {

using Json = nlohmann::ordered_json;

/// The key suffixes of one length unit ("m" or "ft"): len("max_gap") is "max_gap_m",
/// area("area") "area_m2", volume("volume") "volume_m3".
struct Units {
  std::string length = "m";
  [[nodiscard]] std::string len(std::string_view key) const { return std::string(key) + "_" + length; }
  [[nodiscard]] std::string area(std::string_view key) const { return len(key) + "2"; }
  [[nodiscard]] std::string volume(std::string_view key) const { return len(key) + "3"; }
};

/// Timings as a JSON object in stage order.
Json timings_json(const Timings& t);

Json check_report_json(const CheckReport& r, const Units& u);
Json update_report_json(const UpdateReport& r, const Units& u);
/// Also what `lode clip` writes.
Json snap_report_json(const SnapReport& r, const Units& u);
Json repair_report_json(const RepairReport& r, const Units& u);
/// `out` is lode::check of the simplified mesh.
Json simplify_report_json(const SimplifyReport& r, const CheckReport& out, const Units& u);
Json reconstruct_report_json(const ReconstructReport& r, const Units& u);
Json model_report_json(const ImplicitModelReport& r, const Units& u);
/// The counts, then the offset and step of `p` (what the lines were pushed and resampled by).
Json section_report_json(const SectionReport& r, const SectionParams& p, const Units& u);

/// Defects a simplification must not have: everything lode check counts except being open (an
/// open input stays open) and the face order (unified before simplifying).
bool simplify_has_defects(const CheckReport& c);

}  // namespace lode::reports
