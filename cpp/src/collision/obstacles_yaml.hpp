#pragma once
// The scenario's `obstacles:` list and `collision:` settings from YAML (docs/collision.md):
//
//   obstacles:
//     - {name: truss, box: {center: [x, y, z], size: [sx, sy, sz], rpy_deg: [0, 0, 0]}}
//     - {name: tank, sphere: {center: [x, y, z], radius: r}}
//     - {name: post, cylinder: {center: [x, y, z], radius: r, length: l, axis: [0, 0, 1]}}
//     - {name: strut, capsule: {from: [x, y, z], to: [x, y, z], radius: r}}
//     - {name: module, mesh: {file: module.stl, scale: 1, xyz: [x, y, z], rpy_deg: [0, 0, 0]}}
//   collision: {self: true, allowed_pairs: [[L1, L3]], clearance: 0.0}
//
// Base frame, metres; a mesh file is relative to the scenario file. Errors name the file and the
// field ("obstacles[2].box.size").
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"

namespace freeswing {

std::vector<Obstacle> parse_obstacles(const YAML::Node& list, const std::string& file,
                                      const std::string& field = "obstacles");
CollisionSettings parse_collision_settings(const YAML::Node& map, const std::string& file,
                                           const std::string& field = "collision");

}  // namespace freeswing
