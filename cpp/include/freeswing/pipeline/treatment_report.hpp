#pragma once
// The treatment's machine-readable outputs, written identically by the app and by Python:
// summary.json and the time series (tables: CSV files, and arrays in Python).
#include <string>
#include <vector>

#include "freeswing/core/json_writer.hpp"
#include "freeswing/pipeline/treatment.hpp"

namespace freeswing {

// summary.json's text. after_total: stage times measured outside the pipeline (`freeswing
// treat`'s figures and its Python call), written after the total, which does not count them.
std::string treatment_summary_json(const Scenario& s, const TreatmentResult& r,
                                   const std::vector<std::pair<std::string, double>>& after_total = {});

// One time series: named columns (units in the names), values row-major.
struct SeriesTable {
  std::string name;                  // its CSV file's name inside the output folder
  std::vector<std::string> columns;
  std::vector<double> values;        // rows × columns
};
std::vector<SeriesTable> treatment_series(const Robot& robot, const TreatmentResult& r);
std::string to_csv(const SeriesTable& t);  // a header row, then %.10g values

struct CsvFile {
  std::string name;  // file name inside the output folder
  std::string text;
};
std::vector<CsvFile> treatment_series_csv(const Robot& robot, const TreatmentResult& r);

// The adjustment alone, as `treat` writes it: the object of summary.json's "adjustment" key, and
// adjust_passive.csv / adjust_healthy.csv (used by `freeswing adjust` and Python's
// AdjustmentResult.to_json() / tables() too, so every face writes the same keys and layouts).
std::string adjustment_json(const AdjustmentResult& a);
void write_json(JsonWriter& j, const AdjustmentResult& a);  // the same object, into a writer
std::vector<SeriesTable> adjustment_series(const AdjustmentResult& a);
std::vector<CsvFile> adjustment_series_csv(const AdjustmentResult& a);

}  // namespace freeswing
