#include "freeswing/collision/collision_json.hpp"

#include <cmath>
#include <vector>

namespace freeswing {

void write_json_fields(JsonWriter& j, const Shape& sh) {
  j.field("kind", sh.kind_name());
  const Eigen::Vector3d c = sh.pose.translation();
  j.field("center", c);
  j.key("rotation").begin_array();
  for (int i = 0; i < 3; ++i) j.array(std::vector<double>{sh.pose(i, 0), sh.pose(i, 1), sh.pose(i, 2)});
  j.end_array();
  if (sh.kind == Shape::Kind::Box) j.field("size", Eigen::Vector3d(sh.size));
  if (sh.kind != Shape::Kind::Box && sh.kind != Shape::Kind::Mesh) j.field("radius", sh.radius);
  if (sh.kind == Shape::Kind::Cylinder || sh.kind == Shape::Kind::Capsule) j.field("length", sh.length);
  if (sh.kind == Shape::Kind::Mesh)
    j.field("file", sh.source)
        .field("triangles", sh.triangles.empty() && sh.triangles_as_read >= 0 ? sh.triangles_as_read
                                                                              : static_cast<long long>(sh.triangles.size()));
  Eigen::Vector3d lo, hi;
  sh.bounds(lo, hi);
  j.key("bounds").array(std::vector<double>{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()});
}

void write_json(JsonWriter& j, const MotionCheck& m, const std::string& pair) {
  j.begin_object().field("ok", m.ok).field("pair", pair);
  j.key("time_s");
  if (m.ok) j.null(); else j.value(m.time);
  // The closest approach at the checked configurations (the first contact when it collides).
  j.key("min_distance_m");
  if (std::isfinite(m.min_distance)) j.value(m.min_distance); else j.null();
  j.field("closest_pair", m.closest_pair);
  j.key("closest_time_s");
  if (std::isfinite(m.closest_time)) j.value(m.closest_time); else j.null();
  j.field("configurations_checked", static_cast<long long>(m.checked));
  j.end_object();
}

}  // namespace freeswing
