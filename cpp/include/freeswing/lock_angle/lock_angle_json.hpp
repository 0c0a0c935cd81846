#pragma once
// The JSON form of the lock-angle study (angles in degrees, keys labelled): one serialiser, behind
// summary.json, `freeswing lock-angle --json` and LockAngleResult.to_json() in Python.
#include "freeswing/core/json_writer.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const LockAngleOptions& o);
void write_json(JsonWriter& j, const LockAngleResult& r);
// The result's fields without the enclosing braces, for callers that add their own beside them.
void write_json_fields(JsonWriter& j, const LockAngleResult& r);

}  // namespace freeswing
