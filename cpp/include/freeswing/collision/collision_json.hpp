#pragma once
// The JSON form of a collision shape and of a motion check: one serialiser each, behind
// summary.json's `collision` sections.
#include <string>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/json_writer.hpp"

namespace freeswing {

// The shape's fields without the enclosing braces (callers add its name beside them).
void write_json_fields(JsonWriter& j, const Shape& s);
// `pair`: the pair it met ("link L3 and obstacle 'truss'"), empty when ok.
void write_json(JsonWriter& j, const MotionCheck& m, const std::string& pair);

}  // namespace freeswing
