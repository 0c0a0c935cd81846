#pragma once
// The Python CollisionWorld: the world plus the robot it refers to, kept alive together; and the
// two arguments every long-running stage takes from Python (a world, a progress callback).
#include <pybind11/pybind11.h>

#include <functional>
#include <memory>
#include <string>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing::py {

struct PyWorld {
  std::shared_ptr<Robot> robot;
  std::unique_ptr<CollisionWorld> world;
};

// The world of a `collision=` argument (None: nullptr), checked to be a CollisionWorld of robot r.
// The caller keeps the Python object alive for the call, so the pointer outlives the stage.
inline const CollisionWorld* world_arg(const pybind11::object& obj, const Robot& r) {
  if (obj.is_none()) return nullptr;
  require(pybind11::isinstance<PyWorld>(obj), "collision: expected a CollisionWorld (freeswing.collision) or None");
  const PyWorld& w = obj.cast<const PyWorld&>();
  require(w.robot->n() == r.n() && w.robot->name() == r.name(),
          "collision: the world of another robot ('" + w.robot->name() + "', not '" + r.name() + "')");
  return w.world.get();
}

// A `progress=` callable (None: no callback) as the stages' callback, called with the GIL held
// (the stages run with it released).
inline std::function<void(const char*, double)> progress_arg(const pybind11::object& progress) {
  if (progress.is_none() || progress.ptr() == Py_False) return {};  // False: silent, as fs.atlas
  if (!PyCallable_Check(progress.ptr()))
    throw InputError("progress: expected a callable progress(stage, fraction), None or False, got " +
                     pybind11::str(pybind11::type::of(progress).attr("__name__")).cast<std::string>());
  return [progress](const char* stage, double fraction) {
    pybind11::gil_scoped_acquire gil;
    progress(stage, fraction);
  };
}

}  // namespace freeswing::py
