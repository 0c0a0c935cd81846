#pragma once
// The JSON form of a joint trajectory's checks (the samples go to CSV and come to Python as
// arrays): one serialiser, behind summary.json and Trajectory.to_json() in Python.
#include "freeswing/core/json_writer.hpp"
#include "freeswing/trajectory/trajectory.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const TrajectoryOptions& o);
void write_json(JsonWriter& j, const Trajectory& t);
// The trajectory's fields without the enclosing braces, for callers that add their own beside them.
void write_json_fields(JsonWriter& j, const Trajectory& t);

}  // namespace freeswing
