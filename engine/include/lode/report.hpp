// The report of each operation as JSON text: the fields `lode COMMAND --report` writes after its
// own (the command name and the file paths, which only the command knows), for callers without
// the command (the Python module, a server answering over HTTP). Compact, keys in a fixed order.
// `units` is the model's length unit, "m" or "ft": every length, area and volume carries it in its
// key (max_gap_m, area_m2, volume_m3; _ft, _ft2, _ft3), as README's "Reports" section describes.
#pragma once

#include <string>
#include <string_view>

namespace lode {

struct CheckReport;
struct UpdateReport;
struct SnapReport;
struct RepairReport;
struct SimplifyReport;
struct ReconstructReport;
struct ImplicitModelReport;
struct SectionReport;
struct SectionParams;

std::string report_json(const CheckReport& r, std::string_view units = "m");
std::string report_json(const UpdateReport& r, std::string_view units = "m");
/// snap and clip.
std::string report_json(const SnapReport& r, std::string_view units = "m");
std::string report_json(const RepairReport& r, std::string_view units = "m");
/// `output_check`: lode::check of the simplified mesh (its verdict is part of the report).
std::string report_json(const SimplifyReport& r, const CheckReport& output_check, std::string_view units = "m");
std::string report_json(const ReconstructReport& r, std::string_view units = "m");
std::string report_json(const ImplicitModelReport& r, std::string_view units = "m");
/// The section's offset and step are taken from `params`.
std::string report_json(const SectionReport& r, const SectionParams& params, std::string_view units = "m");

}  // namespace lode
