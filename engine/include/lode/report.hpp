// The report of each operation as JSON text: the fields `lode COMMAND --report` writes after its
// own (the command name and the file paths, which only the command knows), for callers without
// the command (the Python module, a server answering over HTTP). Compact, keys in a fixed order.
#pragma once

#include <string>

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

std::string report_json(const CheckReport& r);
std::string report_json(const UpdateReport& r);
/// snap and clip.
std::string report_json(const SnapReport& r);
std::string report_json(const RepairReport& r);
/// `output_check`: lode::check of the simplified mesh (its verdict is part of the report).
std::string report_json(const SimplifyReport& r, const CheckReport& output_check);
std::string report_json(const ReconstructReport& r);
std::string report_json(const ImplicitModelReport& r);
/// The section's offset and step are taken from `params`.
std::string report_json(const SectionReport& r, const SectionParams& params);

}  // namespace lode
