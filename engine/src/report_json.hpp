// The JSON reports of the operations, built once for every caller: the `lode` command (which
// puts its own fields, the command and the paths, in front), `lode batch` and, as text through
// lode/report.hpp, the Python module. Keys keep the order written.
#pragma once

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

/// Timings as a JSON object in stage order.
Json timings_json(const Timings& t);

Json check_report_json(const CheckReport& r);
Json update_report_json(const UpdateReport& r);
/// Also what `lode clip` writes.
Json snap_report_json(const SnapReport& r);
Json repair_report_json(const RepairReport& r);
/// `out` is lode::check of the simplified mesh.
Json simplify_report_json(const SimplifyReport& r, const CheckReport& out);
Json reconstruct_report_json(const ReconstructReport& r);
Json model_report_json(const ImplicitModelReport& r);
/// The counts, then the offset and step of `p` (what the lines were pushed and resampled by).
Json section_report_json(const SectionReport& r, const SectionParams& p);

/// Defects a simplification must not have: everything lode check counts except being open (an
/// open input stays open) and the face order (unified before simplifying).
bool simplify_has_defects(const CheckReport& c);

}  // namespace lode::reports
