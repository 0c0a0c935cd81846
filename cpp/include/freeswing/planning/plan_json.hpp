#pragma once
// The JSON form of planning requests and results: the one serialiser behind summary.json, the
// CLI's --json files and PlanResult.to_json() in Python.
#include "freeswing/core/json_writer.hpp"
#include "freeswing/planning/planner.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const PlanRequest& q);
void write_json(JsonWriter& j, const PlanResult& r);
void write_json(JsonWriter& j, const PlannerSpec& s);

}  // namespace freeswing
