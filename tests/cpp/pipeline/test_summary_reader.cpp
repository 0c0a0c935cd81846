// summary.json read back (summary_reader.hpp): a hand-made result written, read and written again
// gives the same text (random radians, so that every degree value is inverted to its exact double;
// NaN, ±inf, escapes in strings); a malformed file is an InputError naming the file and the field.
#include <gtest/gtest.h>

#include <random>

#include "freeswing/core/error.hpp"
#include "freeswing/pipeline/summary_reader.hpp"
#include "freeswing/pipeline/treatment_report.hpp"

using namespace freeswing;

namespace {

TreatmentResult hand_made() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-7.0, 7.0);
  TreatmentResult r;
  r.scenario.name = "hand \"made\"\n";
  r.scenario.q_at_failure.resize(400);  // 400 random radians: each written in degrees, read back exactly
  for (auto& q : r.scenario.q_at_failure) q = angle(rng);
  r.scenario.gravity = Eigen::Vector3d(0, 0, -9.81);
  r.robot_name = "arm";
  r.reach = 1.0 / 3.0;
  r.failed = 2;
  r.status = 3;
  r.outcome = Outcome::Infeasible;
  r.message = "set B is empty";
  r.pose_at_failure.p = {0.1, -2.5, 1e-20};
  r.pose_at_failure.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  r.lock.locked = 2;
  r.lock.message = "no angle passes";
  r.lock.threshold_rule = ThresholdRule::Absolute;
  r.lock.w_min = 100, r.lock.kappa_max = 9, r.lock.s_min = 0.85;
  for (int k = 0; k < 3; ++k) {
    LockCandidate c;
    c.angle_deg = 86 + 2 * k;
    c.angle = c.angle_deg * (3.14159265358979323846 / 180);
    c.volume = angle(rng) + 10, c.volume_std = k == 1 ? NAN : 0.0;
    r.lock.angles.push_back(c.angle), r.lock.angles_deg.push_back(c.angle_deg);
    r.lock.candidates.push_back(c);
  }
  r.unrestricted_best_angle = angle(rng);
  r.reach_lo = -1.0, r.reach_hi = angle(rng);
  Obstacle box{"truss", Shape::box({1, 2, 0.5}, Eigen::Isometry3d(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())))};
  box.shape.pose.translation() = Eigen::Vector3d(3, 3.3, 1);
  // A mesh (a tetrahedron, turned and moved): summary.json keeps its bounds and triangle count.
  Obstacle mesh{"module", Shape{}};
  mesh.shape.kind = Shape::Kind::Mesh;
  mesh.shape.source = "/somewhere/module.stl";
  mesh.shape.vertices = {{0, 0, 0}, {1.5, 0, 0}, {0, 0.5, 0}, {0, 0, 2}};
  mesh.shape.triangles = {{{0, 1, 2}}, {{0, 1, 3}}, {{0, 2, 3}}, {{1, 2, 3}}};
  mesh.shape.pose = Eigen::Isometry3d(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()));
  mesh.shape.pose.translation() = Eigen::Vector3d(4, 3, -1);
  r.collision.obstacles = {box, {"tank", Shape::sphere(0.8, {-2, 1, 0})}, mesh};
  r.collision.warnings = {"a warning"};
  TaskResult t;
  t.name = "near";
  t.start = {0.5, 0.25, -1.125}, t.goal = {4.5, 2.4, 0.3};
  t.main.planner = "astar-ikpi";
  t.main.found = true;
  t.main.waypoints = {t.start, {1.0 / 7, 2, 3}, t.goal};
  t.main.length_m = 5.75;
  t.main.request.params["weight"] = "1.5";
  t.main_raw = t.main;
  t.trajectory.message = "not flown";
  t.trajectory.max_torque_ratio = NAN;
  r.tasks.push_back(t);
  r.stage_times = {{"lock_angle", 0.125}, {"adjustment", 1.0 / 3.0}};
  return r;
}

std::string rewritten(const std::string& text) {
  const SummaryFile f = parse_summary(text, "summary.json");
  return treatment_summary_json(f.result.scenario, f.result, f.after_total);
}

}  // namespace

TEST(SummaryReader, WritesBackTheSameText) {
  const TreatmentResult r = hand_made();
  const std::string text = treatment_summary_json(r.scenario, r, {{"figures", 0.5}});
  EXPECT_EQ(rewritten(text), text);
  const SummaryFile f = parse_summary(text, "summary.json");
  EXPECT_EQ(f.result.scenario.name, r.scenario.name);
  EXPECT_EQ(f.result.outcome, Outcome::Infeasible);
  EXPECT_EQ(f.after_total.size(), 1u);
  EXPECT_NE(std::find(f.absent.begin(), f.absent.end(), "adjustment"), f.absent.end());
  EXPECT_EQ(f.result.tasks.at(0).main.request.params.at("weight"), "1.5");
  // The mesh's bounds as its vertices give them (what the report draws), without its triangles.
  const Shape& m0 = r.collision.obstacles.at(2).shape;
  const Shape& m1 = f.result.collision.obstacles.at(2).shape;
  Eigen::Vector3d lo0, hi0, lo1, hi1;
  m0.bounds(lo0, hi0), m1.bounds(lo1, hi1);
  EXPECT_TRUE(m1.triangles.empty());
  EXPECT_EQ(m1.triangles_as_read, 4);
  EXPECT_LT((lo1 - lo0).norm() + (hi1 - hi0).norm(), 1e-12);
  EXPECT_GT((hi0 - lo0).minCoeff(), 0.3);  // a real box, not a point
  for (Eigen::Index i = 0; i < r.scenario.q_at_failure.size(); ++i)  // within one rounding of the radians
    EXPECT_NEAR(f.result.scenario.q_at_failure(i), r.scenario.q_at_failure(i), 4e-16 * std::abs(r.scenario.q_at_failure(i)));
}

TEST(SummaryReader, ErrorsNameTheFileAndTheField) {
  const TreatmentResult r = hand_made();
  const std::string text = treatment_summary_json(r.scenario, r);
  const auto message = [](const std::string& t) {
    try {
      parse_summary(t, "dir/summary.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  EXPECT_EQ(message(replaced("\"summary_version\":1", "\"summary_version\":7")),
            "dir/summary.json: field 'summary_version': this freeswing reads version 1, the file is version 7");
  EXPECT_EQ(message(replaced("\"reach_m\":", "\"reach\":")), "dir/summary.json: field 'reach_m': missing");
  EXPECT_EQ(message(replaced("\"length_m\":5.75", "\"length_m\":\"5.75\"")),
            "dir/summary.json: field 'tasks[0].path.length_m': expected a number, got '5.75'");
  EXPECT_EQ(message(replaced("\"found\":true", "\"found\":1")),
            "dir/summary.json: field 'tasks[0].path.found': expected true or false, got '1'");
  EXPECT_EQ(message("[1, 2]"), "dir/summary.json: not a summary.json (expected a JSON object)");
  EXPECT_EQ(message(text.substr(0, text.size() / 2)).rfind("dir/summary.json: not valid JSON", 0), 0u);
}
