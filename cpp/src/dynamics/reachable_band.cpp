#include "freeswing/dynamics/reachable_band.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "freeswing/core/error.hpp"
#include "freeswing/core/parallel.hpp"
#include "freeswing/dynamics/several_cruise.hpp"

namespace freeswing {

AngleIntervals merge_intervals(AngleIntervals v, double gap) {
  std::sort(v.begin(), v.end());
  AngleIntervals out;
  for (const auto& iv : v) {
    if (!out.empty() && iv.first <= out.back().second + gap)
      out.back().second = std::max(out.back().second, iv.second);
    else
      out.push_back(iv);
  }
  return out;
}

AngleIntervals reachable_band(const ReducedModel& m, const PassiveOptions& o, int samples) {
  require(samples >= 2, "samples: must be >= 2");
  const double mu = friction_for(m, o);
  if (!(mu > 0)) return {};
  const double plo = m.passive_lower(), phi = m.passive_upper();
  auto clip = [&](AngleIntervals v) {
    AngleIntervals out;
    for (auto [a, b] : v) {
      a = std::max(a, plo), b = std::min(b, phi);
      if (a <= b) out.emplace_back(a, b);
    }
    return merge_intervals(out, 0.01 * M_PI / 180);  // angles within 0.01 deg are one
  };
  // Braked in motion: the passive joint's rest angles over the active joint's cruise speeds.
  AngleIntervals moving;
  if (o.brake != "settled") {
    const double vmax = o.limit_margin * active_limits(m, o).velocity;
    const int nv = std::max(2, samples / 2) | 1;  // odd: v_c = 0 is one of them
    bool open = false;
    for (int i = 0; i < nv; ++i) {
      const double vc = -vmax + 2 * vmax * i / (nv - 1);
      const double th = cruise_settling_angle(m, vc, o, mu);
      if (!std::isfinite(th)) {
        open = false;
        continue;
      }
      if (!open) moving.emplace_back(th, th), open = true;
      moving.back().first = std::min(moving.back().first, th);
      moving.back().second = std::max(moving.back().second, th);
    }
  }
  if (passive_is_cyclic(m)) {
    const double r = natural_rest_angle(m, mu);
    if (o.brake == "in-motion") return clip(moving);
    moving.emplace_back(r, r);
    return clip(moving);
  }
  const double lo = std::max(m.active_lower(), m.qa0() - M_PI), hi = std::min(m.active_upper(), m.qa0() + M_PI);
  std::vector<double> set_points;
  for (int i = 0; i < samples; ++i) set_points.push_back(lo + (hi - lo) * i / (samples - 1));
  set_points.push_back(m.qa0());  // holding still: always a candidate
  std::sort(set_points.begin(), set_points.end());
  AngleIntervals runs = o.brake == "in-motion" ? AngleIntervals{} : moving;
  if (o.brake == "in-motion") return clip(moving);
  bool open = false;
  for (double qa : set_points) {
    bool left = false;
    const double th = settling_angle(m, qa, o, mu, &left);
    if (!std::isfinite(th) || left) {
      open = false;
      continue;
    }
    if (!open) runs.emplace_back(th, th), open = true;
    runs.back().first = std::min(runs.back().first, th);
    runs.back().second = std::max(runs.back().second, th);
  }
  return clip(runs);
}

std::vector<ActiveJointBand> reachable_bands(const Robot& robot, int failed, const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& dq, const Eigen::Vector3d& gravity,
                                             const PassiveOptions& o, const MotionLimits& limits, int samples) {
  // One band per healthy joint, each from its own simulations: in parallel (each slot is written
  // by one thread only, so the result does not depend on the thread count). The band is a map of
  // where the joint can be brought, not the motion itself (every motion that is flown is
  // simulated again at the scenario's dt and checked), so its simulations step at no less than
  // kBandDt: the PD loop's ~1 rad/s dynamics are resolved by RK4 at 10 ms to well under the
  // brake's 0.05 deg tolerance, at a quarter of the cost of the default 4 ms step or less.
  constexpr double kBandDt = 0.01;  // s
  const int n = robot.n();
  std::vector<ActiveJointBand> all(n);
  std::vector<std::exception_ptr> errors(n);
#pragma omp parallel for schedule(dynamic) num_threads(num_threads())
  for (int j = 0; j < n; ++j) {
    if (j == failed) continue;
    ActiveJointBand& b = all[j];
    b.joint = j;
    try {
      const ReducedModel m(robot, failed, q, j, gravity, dq);
      PassiveOptions po = o;
      po.active_max_velocity = limits.velocity(j);
      po.active_max_acceleration = limits.acceleration(j);
      po.dt = std::max(o.dt, kBandDt);
      const double mu = friction_for(m, po);
      if (!(mu > 0))
        b.note = "no friction on the passive joint: a rest-to-rest motion never brings it to rest";
      else if (passive_is_cyclic(m))
        b.note = "cyclic: nothing depends on the passive angle; rest to rest it comes to rest at one angle, "
                 "braked in motion over the band";
      b.intervals = reachable_band(m, po, samples);
      if (b.intervals.empty() && b.note.empty())
        b.note = "no set-point within the limits brings the passive joint to rest within t_max and its limits";
    } catch (...) {  // bad input (an InputError) too: passed on, not made a band's note
      errors[j] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  std::vector<ActiveJointBand> out;
  for (int j = 0; j < n; ++j)
    if (j != failed) out.push_back(std::move(all[j]));
  // Every healthy joint at once, braked in motion: the sum of their couplings, not the largest.
  std::vector<int> healthy;
  for (const auto& b : out) healthy.push_back(b.joint);
  if (o.brake != "settled" && out.size() >= 2 && passive_cyclic_with(robot, failed, healthy, q, gravity, dq)) {
    SeveralJointsProblem p;
    p.robot = &robot, p.failed = failed, p.q = q, p.dq = dq, p.gravity = gravity, p.o = o;
    for (const auto& b : out) p.active.push_back(b.joint);
    const ReducedModel m(robot, failed, q, p.active.front(), gravity, dq);
    p.friction = friction_for(m, o);
    p.max_velocity = limits.velocity, p.max_acceleration = limits.acceleration, p.max_torque = limits.torque;
    ActiveJointBand b;
    b.joint = p.active.front();
    b.joints = p.active;
    const Joint& P = robot.joints()[failed];
    for (auto [lo, hi] : several_cruise_band(p, std::max(3, samples / 2) | 1, std::max(o.dt, kBandDt))) {
      lo = std::max(lo, P.lower), hi = std::min(hi, P.upper);
      if (lo <= hi) b.intervals.emplace_back(lo, hi);
    }
    if (!(p.friction > 0))
      b.note = "no friction on the passive joint: it never comes to rest";
    else
      b.note = "every healthy joint at once at a common fraction of its speed limit, in the sign of its coupling, "
               "braked in motion (controller cruise)";
    out.push_back(std::move(b));
  }
  return out;
}

std::string band_label(const ActiveJointBand& b) {
  if (b.joints.empty()) return "J" + std::to_string(b.joint + 1);
  std::string s;
  for (int j : b.joints) s += (s.empty() ? "J" : "+J") + std::to_string(j + 1);
  return s;
}

AngleIntervals band_union(const std::vector<ActiveJointBand>& bands) {
  AngleIntervals all;
  for (const auto& b : bands) all.insert(all.end(), b.intervals.begin(), b.intervals.end());
  return merge_intervals(all);
}

}  // namespace freeswing
