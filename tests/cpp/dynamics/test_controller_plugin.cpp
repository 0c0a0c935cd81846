// A controller registered at run time, with one declared parameter, needs no change anywhere
// else: the registry finds it by name, the scenario reader accepts it and its parameter (and
// refuses an unknown parameter or one out of its declared range, naming the field), and
// adjust_passive hands the parameter to it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

// A toy: no control at all; it reports the passive joint where the model has it at failure,
// after `hold_s` seconds (its one parameter).
class ToyHold : public PassiveController {
 public:
  PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const override {
    const auto p = controller_params(find_controller("toy-hold").spec, o.params, "params");
    PassiveResult r;
    r.controller = "toy-hold";
    r.t_end = p.at("hold_s");
    r.passive_final = m.qp0();
    r.settled = std::abs(m.qp0() - target) < o.tol_q;
    return r;
  }
};

void register_toy() {
  ControllerInfo c;
  c.spec.name = "toy-hold";
  c.spec.description = "test only: holds still";
  c.spec.params = {{"hold_s", 1.0, 0.0, 100.0, "s before it reports"}};
  c.make = [] { return std::make_unique<ToyHold>(); };
  register_controller(c);
}

const auto message = test::input_error_message;

}  // namespace

TEST(ControllerPlugin, RegisteredAtRunTimeIsFoundReadAndRun) {
  register_toy();
  const auto names = controller_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "toy-hold"), names.end());

  // The scenario reader (here an atlas layer, the same reader) knows it through the registry.
  const std::string path = test::data("scenarios/toy.yaml");
  auto atlas = [&](const std::string& adjustment) {
    return load_atlas({{path, "robot: ../robots/ssrms_bupt.yaml\nadjustment: " + adjustment + "\n"}});
  };
  EXPECT_EQ(atlas("{controller: toy-hold, params: {hold_s: 7}}").scenario.adjustment.params.at("hold_s"), 7.0);
  EXPECT_NE(message([&] { atlas("{controller: toy-hold, params: {gain: 2}}"); })
                .find(path + ": field 'adjustment.params.gain': controller 'toy-hold' has no parameter 'gain' (it has: hold_s)"),
            std::string::npos);
  EXPECT_NE(message([&] { atlas("{controller: toy-hold, params: {hold_s: -1}}"); })
                .find(path + ": field 'adjustment.params.hold_s': must be in"),
            std::string::npos);
  // A built-in controller declares no such parameter.
  EXPECT_NE(message([&] { atlas("{controller: pd-shooting, params: {hold_s: 1}}"); }).find("has no parameter 'hold_s'"),
            std::string::npos);
  EXPECT_NE(message([&] { atlas("{controller: nope}"); }).find(path + ": field 'adjustment.controller': unknown 'nope'"),
            std::string::npos);

  // adjust_passive runs it by name with its parameter, or its declared default.
  const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  Eigen::VectorXd q(7);
  q << 2.0, 1.3, 0.8, 1.8, -1.3, -1.4, -3.0;
  const ReducedModel m(r, 1, q, ActiveSide::Front, Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(7));
  PassiveOptions o;
  o.controller = "toy-hold";
  o.friction = 10;
  o.params = {{"hold_s", 2.5}};
  const PassiveResult a = adjust_passive(m, m.qp0(), o);
  EXPECT_EQ(a.controller, "toy-hold");
  EXPECT_EQ(a.t_end, 2.5);
  EXPECT_TRUE(a.settled);
  o.params.clear();
  EXPECT_EQ(adjust_passive(m, m.qp0(), o).t_end, 1.0);
}
