// The cruise controller and the several-joint band (several_cruise.hpp): every active joint at a
// common fraction of its speed limit in the sign of its coupling, the passive joint braked at rest
// while they still move. No solver: a 1-D root search on a simulation of the whole arm.
#include "freeswing/dynamics/several_cruise.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>

#include "dynamics/passive_loop.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/parallel.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dynamics/chain_rnea.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

Eigen::VectorXd free_joint_rates(const SeveralJointsProblem& p) {
  const int n = p.robot->n();
  Eigen::VectorXd dq0 = Eigen::VectorXd::Zero(n);
  if (p.dq.size() != n || p.dq.cwiseAbs().maxCoeff() == 0) return dq0;
  std::vector<int> F = p.active;
  F.push_back(p.failed);
  const Eigen::MatrixXd M = mass_matrix(*p.robot, p.q);
  const Eigen::VectorXd mom = M * p.dq;
  Eigen::MatrixXd A(F.size(), F.size());
  Eigen::VectorXd b(F.size());
  for (size_t r = 0; r < F.size(); ++r) {
    b(r) = mom(F[r]);
    for (size_t c = 0; c < F.size(); ++c) A(r, c) = M(F[r], F[c]);
  }
  const Eigen::VectorXd v = A.ldlt().solve(b);
  for (size_t r = 0; r < F.size(); ++r) dq0(F[r]) = v(r);
  return dq0;
}

namespace {

using passive::fmt;
using passive::jname;

// The motion of one fraction c: every active joint j commanded to the speed c·s_j·v_j by a
// saturated velocity loop (acceleration ±a_j, 0.1 s time constant below saturation), the speed
// capped by its stopping curve sqrt(2·0.8·a_j·room) so that it stops a hair inside its limits
// and stays there while the others cruise; the passive joint free on the whole arm's dynamics.
// s_j: the sign of M_pj at failure (fixed; 0 where negligible), or tracked: tanh(M_pj(q)/ε) at
// the current configuration, so that every joint keeps adding to p_p as the arm moves.
class Cruise {
 public:
  Cruise(const SeveralJointsProblem& p, double c, bool tracked)
      : p_(p), n_(p.robot->n()), k_(p.failed), m_(static_cast<int>(p.active.size())), c_(c), tracked_(tracked),
        dg_(chain_rnea_data(*p.robot, p.gravity)), d0_(chain_rnea_data(*p.robot)) {
    const Eigen::VectorXd dq0 = free_joint_rates(p);
    const Eigen::MatrixXd M = mass_matrix(*p.robot, p.q);
    double cmax = 0;
    for (int i : p.active) cmax = std::max(cmax, std::abs(M(k_, i)));
    eps_ = 0.02 * cmax;
    x_.assign(2 * n_, 0);
    for (int i = 0; i < n_; ++i) x_[i] = p.q(i), x_[n_ + i] = dq0(i);
    for (int i : p.active) {
      const Joint& J = p.robot->joints()[i];
      s0_.push_back(std::abs(M(k_, i)) > 1e-3 * cmax ? (M(k_, i) > 0 ? 1.0 : -1.0) : 0.0);
      a_.push_back(p.o.limit_margin * p.max_acceleration(i));
      vmax_.push_back(p.o.limit_margin * p.max_velocity(i));
      const double inset = std::min(0.1 * kRadPerDeg, 0.01 * (J.upper - J.lower));
      lo_.push_back(J.lower + inset), hi_.push_back(J.upper - inset);
      ramp_ = std::max(ramp_, std::abs(c * vmax_.back() - dq0(i)) / a_.back() + 0.5);
    }
    q_.assign(n_, 0), dq_.assign(n_, 0), ddq_.assign(n_, 0), e_.assign(n_, 0), z_.assign(n_, 0);
    e_[k_] = 1;
    eval(x_, dx_);
    // The cruise lasts at most 50 coast time constants M_pp/μ after the ramp (250 s by default,
    // within t_max): a bound on the simulations' cost that keeps the slow cruises of small c.
    horizon_ = std::min(p.o.t_max, ramp_ + 50 * M(k_, k_) / p.friction);
  }
  double horizon() const { return horizon_; }
  double ramp() const { return ramp_; }
  double qp() const { return x_[k_]; }
  double vp() const { return x_[n_ + k_]; }

  // ẋ at x: the active joints' commanded accelerations, the passive joint's from its row of
  // M q̈ + h = −μ q̇p (0 once braked); leaves q_, dq_, ddq_ at x.
  void eval(const std::vector<double>& x, std::vector<double>& dx) {
    for (int i = 0; i < n_; ++i) q_[i] = x[i], dq_[i] = x[n_ + i], ddq_[i] = 0;
    if (braked()) dq_[k_] = 0;
    const std::vector<double> col = chain_rnea<double>(d0_, q_, z_, e_);  // M e_p: column p of M
    for (int j = 0; j < m_; ++j) {
      const int i = p_.active[j];
      double vt = 0;
      if (!braked()) vt = c_ * vmax_[j] * (tracked_ ? std::tanh(col[i] / eps_) : s0_[j]);
      const double vhi = std::sqrt(1.6 * a_[j] * std::max(0.0, hi_[j] - q_[i]));
      const double vlo = -std::sqrt(1.6 * a_[j] * std::max(0.0, q_[i] - lo_[j]));
      vt = std::clamp(vt, vlo, vhi);
      ddq_[i] = a_[j] * std::clamp((vt - dq_[i]) / (0.1 * a_[j]), -1.0, 1.0);
    }
    if (!braked()) {
      const double r0 = chain_rnea<double>(dg_, q_, dq_, ddq_)[k_];
      ddq_[k_] = (-p_.friction * dq_[k_] - r0) / col[k_];
    }
    dx.assign(2 * n_, 0);
    for (int i = 0; i < n_; ++i) dx[i] = dq_[i], dx[n_ + i] = ddq_[i];
  }
  // One RK4 step of the whole state.
  void step(double t, double dt) {
    std::vector<double> k1, k2, k3, k4, y(2 * n_);
    eval(x_, k1);
    for (int i = 0; i < 2 * n_; ++i) y[i] = x_[i] + dt / 2 * k1[i];
    eval(y, k2);
    for (int i = 0; i < 2 * n_; ++i) y[i] = x_[i] + dt / 2 * k2[i];
    eval(y, k3);
    for (int i = 0; i < 2 * n_; ++i) y[i] = x_[i] + dt * k3[i];
    eval(y, k4);
    for (int i = 0; i < 2 * n_; ++i) x_[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    if (braked()) x_[n_ + k_] = 0;
    bool moving = false;
    for (int i : p_.active) moving = moving || std::abs(x_[n_ + i]) > 1e-6;
    if (braked() && !moving && !std::isfinite(stop_end_)) stop_end_ = t + dt;
    eval(x_, dx_);
  }
  // Every active joint within its limits and able to stop within them at its acceleration limit.
  bool stoppable() const {
    for (int j = 0; j < m_; ++j) {
      const int i = p_.active[j];
      const double q = x_[i], v = x_[n_ + i], stop = q + v * std::abs(v) / (2 * a_[j]);
      const Joint& J = p_.robot->joints()[i];
      if (q < J.lower || q > J.upper || stop < J.lower || stop > J.upper) return false;
    }
    return true;
  }
  bool at_rest(double t) const { return t >= ramp_ - 1e-12 && std::abs(vp()) < p_.o.tol_v; }
  // Every active joint has come to a stop (at its limits) after the ramp: the cruise is over,
  // and what the passive joint coasts to is no longer braked in motion.
  bool cruise_over(double t) const {
    if (t < ramp_ || c_ == 0) return false;
    for (int i : p_.active)
      if (std::abs(x_[n_ + i]) > 1e-6) return false;
    return true;
  }
  bool passive_within() const {
    const Joint& P = p_.robot->joints()[k_];
    return !p_.o.passive_stops || (qp() >= P.lower && qp() <= P.upper);
  }
  // Brakes the passive joint: the active joints then stop where they are.
  void brake() {
    braked_ = true;
    x_[n_ + k_] = 0;
    eval(x_, dx_);
  }
  bool braked() const { return braked_; }
  double stop_end() const { return stop_end_; }
  double speed(int j) const { return x_[n_ + p_.active[j]]; }
  // Every joint's torque at the current state: the full arm's Newton-Euler; the passive joint's
  // is its friction before the brake, the brake's holding torque after.
  std::vector<double> torques() { return chain_rnea<double>(dg_, q_, dq_, ddq_); }
  const std::vector<double>& q() const { return q_; }
  const std::vector<double>& dq() const { return dq_; }
  const std::vector<double>& ddq() const { return ddq_; }

 private:
  const SeveralJointsProblem& p_;
  int n_, k_, m_;
  double c_;
  bool tracked_;
  ChainRneaData dg_, d0_;
  std::vector<double> s0_, a_, vmax_, lo_, hi_;
  std::vector<double> x_, dx_, q_, dq_, ddq_, e_, z_;
  double ramp_ = 0, eps_ = 1, stop_end_ = INFINITY, horizon_ = INFINITY;
  bool braked_ = false;
};

}  // namespace

double several_cruise_settling_angle(const SeveralJointsProblem& p, double c, double dt, bool tracked, bool* left) {
  if (left) *left = false;
  if (!(p.friction > 0)) return NAN;
  Cruise cr(p, c, tracked);
  const long steps = static_cast<long>(std::ceil(cr.horizon() / dt));
  for (long st = 0; st <= steps; ++st) {
    const double t = st * dt;
    if (!cr.stoppable()) {
      if (left) *left = true;
      return NAN;
    }
    if (!cr.passive_within() || !std::isfinite(cr.qp())) return NAN;
    if (cr.at_rest(t)) return cr.qp();
    if (cr.cruise_over(t)) return NAN;
    cr.step(t, dt);
  }
  return NAN;
}

AngleIntervals several_cruise_band(const SeveralJointsProblem& p, int samples, double dt) {
  require(samples >= 3, "samples: must be >= 3");
  if (!(p.friction > 0) || p.active.empty()) return {};
  const int nv = samples | 1;  // odd: c = 0 is one of them
  std::vector<double> th(2 * nv, NAN);
  std::vector<std::exception_ptr> errors(2 * nv);
#pragma omp parallel for schedule(dynamic) num_threads(num_threads())
  for (int i = 0; i < 2 * nv; ++i) {
    try {
      th[i] = several_cruise_settling_angle(p, -1.0 + 2.0 * (i % nv) / (nv - 1), dt, i >= nv);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  AngleIntervals runs;
  for (int f = 0; f < 2; ++f) {  // each family: a run of consecutive finite angles over c
    bool open = false;
    for (int i = 0; i < nv; ++i) {
      const double x = th[f * nv + i];
      if (!std::isfinite(x)) {
        open = false;
        continue;
      }
      if (!open) runs.emplace_back(x, x), open = true;
      runs.back().first = std::min(runs.back().first, x);
      runs.back().second = std::max(runs.back().second, x);
    }
  }
  return merge_intervals(runs, 0.01 * kRadPerDeg);
}

PassiveResult cruise_adjust(const SeveralJointsProblem& p) {
  require(p.robot != nullptr, "cruise: no robot");
  const Robot& robot = *p.robot;
  const int n = robot.n(), k = p.failed, m = static_cast<int>(p.active.size());
  require(m >= 1, "active: cruise needs at least one active joint");
  const std::string who = "cruise (" + std::to_string(m) + " joints braked in motion)";
  if (!(p.friction > 0))
    passive::refuse(who + ": no friction on " + jname(k) + ": it never comes to rest");
  // At no less than 10 ms: the motion's fastest dynamics are the 0.1 s velocity loop and the
  // passive joint's coast (M_pp/μ, seconds), resolved by RK4 there; search and flight alike, so
  // the flight brakes where the search found.
  const double dt = std::max(p.o.dt, 0.01);
  int shots = 0;
  double seen_min = INFINITY, seen_max = -INFINITY;
  // c for one family (signs fixed at failure, or tracked): bracket the target over c, the
  // smallest |c| first on either side, then Illinois; NaN when no bracket.
  auto root = [&](bool tracked) -> double {
    auto f = [&](double c) {
      ++shots;
      const double th = several_cruise_settling_angle(p, c, dt, tracked);
      if (std::isfinite(th)) seen_min = std::min(seen_min, th), seen_max = std::max(seen_max, th);
      return th - p.target;
    };
    // Every fraction c = -1, -0.9, ..., 1; the bracket of the target with the largest |c| (the
    // fastest motion, braked soonest).
    const int N = 10;
    std::vector<double> cs, fs;
    for (int i = -N; i <= N; ++i) {
      cs.push_back(static_cast<double>(i) / N);
      fs.push_back(f(cs.back()));
      if (std::isfinite(fs.back()) && std::abs(fs.back()) < 0.2 * p.o.tol_q && i == 0) return 0.0;
    }
    double lo = NAN, hi = NAN, flo = NAN, fhi = NAN, best = -1;
    bool found = false;
    for (int i = 0; i + 1 < static_cast<int>(cs.size()); ++i) {
      const double f0 = fs[i], f1 = fs[i + 1], mid = std::abs(cs[i] + cs[i + 1]);
      if (!std::isfinite(f0) || !std::isfinite(f1) || (f0 > 0) == (f1 > 0) || mid <= best) continue;
      found = true, best = mid, lo = cs[i], flo = f0, hi = cs[i + 1], fhi = f1;
    }
    if (!found) return NAN;
    double c = lo;
    int side = 0;
    for (int it = 0; it < 24; ++it) {
      c = (lo * fhi - hi * flo) / (fhi - flo);
      const double fc = f(c);
      if (!std::isfinite(fc) || std::abs(fc) < 0.2 * p.o.tol_q || std::abs(hi - lo) < 1e-12) break;
      if ((fc > 0) == (fhi > 0)) {
        hi = c, fhi = fc;
        if (side == -1) flo *= 0.5;
        side = -1;
      } else {
        lo = c, flo = fc;
        if (side == 1) fhi *= 0.5;
        side = 1;
      }
    }
    return c;
  };
  bool tracked = false;
  double c = root(false);
  if (std::isnan(c)) tracked = true, c = root(true);
  if (std::isnan(c)) {
    std::ostringstream s;
    s << who << ": no common fraction of the speed limits of ";
    for (int j = 0; j < m; ++j) s << (j ? "+" : "") << jname(p.active[j]);
    s << " (each in the sign of its coupling at failure, or tracking it) brings " << jname(k) << " to rest at "
      << fmt(p.target * kDegPerRad) << " deg";
    if (std::isfinite(seen_min))
      s << "; it comes to rest only within [" << fmt(seen_min * kDegPerRad) << ", " << fmt(seen_max * kDegPerRad)
        << "] deg";
    passive::refuse(s.str());
  }

  // The motion at c, written at record_dt.
  Cruise cr(p, c, tracked);
  PassiveResult R;
  R.controller = "cruise";
  R.friction = p.friction;
  R.active_joints = p.active;
  R.brake_in_motion = true;
  R.shots = shots;
  R.cruise_speed = c * p.o.limit_margin * p.max_velocity(p.active[0]);  // the first joint's commanded speed (c of its limit)
  R.reference_duration = cr.ramp();
  const int a0 = p.active[0];
  R.limits.velocity = p.max_velocity(a0), R.limits.acceleration = p.max_acceleration(a0);
  R.limits.torque = p.max_torque.size() && p.max_torque(a0) > 0 ? p.max_torque(a0) : 0;
  Series& S = R.series;
  S.n_all = n;
  const int stride = std::max(1, static_cast<int>(std::floor(p.o.record_dt / dt + 1e-9)));
  const double t_hold = 2.0;  // s after the last active joint stops, to show it at rest
  double peak_v = 0, peak_a = 0, peak_pv = 0;
  std::string over;
  const long steps = static_cast<long>(std::ceil(cr.horizon() / dt));
  double t = 0;
  for (long st = 0;; ++st) {
    t = st * dt;
    if (!cr.braked()) {
      if (st > steps || !cr.stoppable() || !cr.passive_within() || !std::isfinite(cr.qp()))
        passive::refuse(who + ": the motion at the fraction " + fmt(c) + " found does not come to rest (at t = " +
                        fmt(t) + " s)");
      if (cr.cruise_over(t))
        passive::refuse(who + ": every active joint reached its limit before " + jname(k) + " came to rest");
      if (cr.at_rest(t)) {
        if (std::abs(cr.qp() - p.target) > p.o.tol_q)
          passive::refuse(who + ": the nearest rest angle found is " + fmt(cr.qp() * kDegPerRad) + " deg, " +
                          fmt(std::abs(cr.qp() - p.target) * kDegPerRad) + " deg from the target");
        double vb = 0;
        for (int j = 0; j < m; ++j) vb = std::max(vb, std::abs(cr.speed(j)));
        cr.brake();
        R.passive_settle_time = t;
        R.active_speed_at_brake = vb;
      }
    } else if (st > 2 * steps + 100) {
      passive::refuse(who + ": the active joints do not come to rest after the brake");
    }
    const std::vector<double> tau = cr.torques();
    const bool last = cr.braked() && t >= cr.stop_end() + t_hold - 1e-12;
    if (st % stride == 0 || last) {
      S.t.push_back(t);
      for (int i = 0; i < n; ++i) S.Q.push_back(cr.q()[i]), S.dQ.push_back(cr.dq()[i]);
      for (int i = 0; i < n; ++i) S.Tau.push_back(i == k && !cr.braked() ? -p.friction * cr.dq()[k] : tau[i]);
      S.qa.push_back(cr.q()[a0]), S.qp.push_back(cr.q()[k]), S.dqa.push_back(cr.dq()[a0]), S.dqp.push_back(cr.dq()[k]);
      S.tau.push_back(tau[a0]);
    }
    for (int i : p.active) {
      peak_v = std::max(peak_v, std::abs(cr.dq()[i]) / p.max_velocity(i));
      peak_a = std::max(peak_a, std::abs(cr.ddq()[i]) / p.max_acceleration(i));
      if (p.max_torque.size() && p.max_torque(i) > 0 && over.empty() && std::abs(tau[i]) > p.max_torque(i))
        over = jname(i) + " needs " + fmt(std::abs(tau[i])) + " N m at t = " + fmt(t) + " s, above its limit " +
               fmt(p.max_torque(i)) + " N m";
      R.peak_torque = std::max(R.peak_torque, std::abs(tau[i]));
    }
    peak_pv = std::max(peak_pv, std::abs(cr.dq()[k]));
    if (last) break;
    cr.step(t, dt);
  }
  if (!over.empty()) passive::refuse(who + ": " + over);
  R.settled = true;
  R.active_settle_time = cr.stop_end();
  R.passive_final = S.qp.back();
  R.active_final = S.qa.back();
  R.passive_error = R.passive_final - p.target;
  R.t_end = t;
  R.q_final = Eigen::Map<const Eigen::VectorXd>(cr.q().data(), n);
  R.peak_active_speed = peak_v * p.max_velocity(a0);
  R.peak_active_acceleration = peak_a * p.max_acceleration(a0);
  R.peak_passive_speed = peak_pv;
  return R;
}

bool passive_cyclic_with(const Robot& robot, int failed, const std::vector<int>& moving, const Eigen::VectorXd& q,
                         const Eigen::Vector3d& gravity, const Eigen::VectorXd& dq) {
  if (moving.empty()) return false;
  bool cyclic = failed < *std::min_element(moving.begin(), moving.end()) || failed == robot.n() - 1;
  for (int a : moving) cyclic = cyclic && passive_is_cyclic(ReducedModel(robot, failed, q, a, gravity, dq));
  return cyclic;
}

double cyclic_reach_bound(const Robot& robot, int failed, const std::vector<int>& active, const Eigen::VectorXd& v,
                          double mu) {
  if (!(mu > 0)) return INFINITY;
  const ChainRneaData d = chain_rnea_data(robot);
  const int n = d.n();
  // d_il: joint i's axis to link l's COM along the chain, at any q.
  auto reach = [&](int i, int l) {
    double r = d.com[l].norm();
    for (int q = i + 1; q <= l; ++q) r += d.p[q].norm();
    return r;
  };
  double b = 0;
  for (int j : active) {
    double Mpj = 0;  // M̄_pj ≥ |M_pj(q)| for every q
    for (int l = std::max(failed, j); l < n; ++l)
      Mpj += d.mass[l] * reach(failed, l) * reach(j, l) +
             std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(d.inertia[l]).eigenvalues().maxCoeff());
    b += v(j) * Mpj;
  }
  return b / mu;
}

std::unique_ptr<PassiveController> make_cruise_controller() {
  return std::make_unique<SeveralJointsController>("cruise", cruise_adjust);
}

}  // namespace freeswing
