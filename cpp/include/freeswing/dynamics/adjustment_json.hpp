#pragma once
// The JSON form of the adjustment stages' options and results (angles in degrees, keys labelled):
// one serialiser each, behind summary.json, the CLI and to_json() in Python. The time series are
// not in it (they go to CSV files and come to Python as arrays).
#include "freeswing/core/json_writer.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const PassiveOptions& o);
void write_json(JsonWriter& j, const PassiveResult& r);
void write_json(JsonWriter& j, const HealthyOptions& o);
void write_json(JsonWriter& j, const HealthyResult& r);

}  // namespace freeswing
