#pragma once
// The Python CollisionWorld: the world plus the robot it refers to, kept alive together.
#include <memory>

#include "freeswing/collision/collision_world.hpp"

namespace freeswing::py {

struct PyWorld {
  std::shared_ptr<Robot> robot;
  std::unique_ptr<CollisionWorld> world;
};

}  // namespace freeswing::py
