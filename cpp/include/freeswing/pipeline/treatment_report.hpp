#pragma once
// The treatment's machine-readable outputs, written identically by the app and by Python:
// summary.json and the CSV time series.
#include <string>
#include <vector>

#include "freeswing/pipeline/treatment.hpp"

namespace freeswing {

std::string treatment_summary_json(const Scenario& s, const TreatmentResult& r);

struct CsvFile {
  std::string name;  // file name inside the output folder
  std::string text;
};
std::vector<CsvFile> treatment_series_csv(const Robot& robot, const TreatmentResult& r);

}  // namespace freeswing
