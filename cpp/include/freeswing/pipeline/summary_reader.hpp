#pragma once
// summary.json read back into a TreatmentResult: the inverse of treatment_summary_json, so that
// the report of a folder (`freeswing report DIR`) is drawn from the same typed fields as the
// report of a run just made. Every field the serialiser writes is read back (writing the read
// result again gives the same text); what summary.json does not hold stays default and is named
// in SummaryFile::absent.
#include <string>
#include <utility>
#include <vector>

#include "freeswing/pipeline/treatment.hpp"

namespace freeswing {

// The version treatment_summary_json writes as "summary_version" (raise it when a field changes
// meaning; adding a field does not).
inline constexpr int kSummaryVersion = 1;

struct SummaryFile {
  TreatmentResult result;
  // stage times written after stage_times_s.total (figures, pipeline_python_call)
  std::vector<std::pair<std::string, double>> after_total;
  // What the result does not hold because summary.json does not: "adjustment" and "map" when the
  // run stopped before them, and always the series (CSV files), the map's layers (map.npz), the
  // robot file, set A beyond the members written and mesh obstacles' triangles.
  std::vector<std::string> absent;
};

// Throws InputError naming the file and the field for a file that is not JSON, lacks a field,
// holds a field of the wrong type or another summary_version.
SummaryFile read_summary(const std::string& path);
// The same from the text (`where` names it in errors).
SummaryFile parse_summary(const std::string& text, const std::string& where);

}  // namespace freeswing
