// Certified collision checking of a joint-space motion by conservative advancement: along the
// straight segment qa → qb no point of body i moves farther than B_i = motion_bound(i, qb − qa),
// so if its distances d(qa), d(qb) to what it is checked against satisfy
//   (d(qa) + d(qb) − B) / 2 > clearance
// (B_i for obstacles; for a self pair a < b, the bound of b's motion relative to a, which only
// the joints between them cause)
// the distance stays above the clearance on the whole segment; otherwise the segment is halved.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "freeswing/collision/collision_world.hpp"

namespace freeswing {

namespace {

struct Eval {
  Eigen::VectorXd q;
  double t = 0;
  std::vector<double> env, pair;
  bool free = true;
};

}  // namespace

MotionCheck check_motion(const CollisionWorld& w, const std::vector<double>& t,
                         const std::vector<Eigen::VectorXd>& Q) {
  if (!w.active() || Q.empty()) return MotionCheck{};
  CollisionQuery cq(w);
  return check_motion(cq, w, t, Q, false);
}

MotionCheck check_motion(CollisionQuery& cq, const CollisionWorld& w, const std::vector<double>& t,
                         const std::vector<Eigen::VectorXd>& Q, bool certify_only,
                         std::chrono::steady_clock::time_point deadline) {
  MotionCheck out;
  if (!w.active() || Q.empty()) return out;
  const int n = w.robot().n(), B = n + 1;
  const size_t P = w.self_pairs().size();
  const double cl = w.clearance();
  // certify_only: a distance at least the clearance plus the motion bound of the joint span an
  // evaluation serves (the whole motion for the samples, half the segment for a midpoint, whose
  // halves it bounds) certifies every segment it ends (d_a + d_b − bound > 2 clearance), so a
  // bounding-sphere lower bound that reaches it needs no narrowphase.
  Eigen::VectorXd total = Eigen::VectorXd::Zero(n);
  for (size_t k = 1; k < Q.size(); ++k) total += (Q[k] - Q[k - 1]).cwiseAbs();
  std::vector<double> enough_body(B, cl), enough_pair(P, cl);
  auto set_enough = [&](const Eigen::VectorXd& span) {
    for (int i = 1; i < B; ++i) enough_body[i] = cl + 1e-9 + w.motion_bound(i, span.data());
    for (size_t p = 0; p < P; ++p)
      enough_pair[p] = cl + 1e-9 + w.relative_motion_bound(w.self_pairs()[p].first, w.self_pairs()[p].second, span.data());
  };
  constexpr std::int64_t kMaxChecks = 20'000'000;  // bounded work on pathological inputs
  constexpr double kMinStep = 1e-6;                // rad: below this a near-touch is a contact
  // Distances as lower bounds within 5 % (conservative for the certificate, and FCL prunes far
  // more of the mesh–mesh work); the closest approach is re-measured exactly at the end.
  constexpr double kRelErr = 0.05;
  // The closest approach is measured to 5 % (+ 1 mm) over the samples (see `covered`).
  constexpr double kApproachTol = 0.05;

  // Distances at q; false when q is in contact (closer than the clearance).
  Eigen::VectorXd q_closest;
  // Past the deadline no configuration is checked: `late` ends the check undecided.
  const bool timed = deadline != std::chrono::steady_clock::time_point::max();
  bool late = false;
  auto timed_out = [&] {
    out.ok = false, out.timed_out = true;
    out.pair = out.closest_pair = "not certified before the deadline";
    return out;
  };
  auto evaluate = [&](const Eigen::VectorXd& q, double time, Eval& e, const Eigen::VectorXd& span) -> bool {
    e.q = q, e.t = time;
    e.env.assign(B, 0.0), e.pair.assign(P, 0.0);
    if (timed) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) {
        late = true, e.free = false;
        return false;
      }
      out.last_evaluation = now;
    }
    ++out.checked;
    if (certify_only) {
      // A configuration in contact needs no distances (the boolean check is far cheaper).
      if (cq.collides(q.data())) {
        e.free = false;
        if (out.min_distance > 0) out.min_distance = 0, out.closest_time = time, q_closest = q;
        return false;
      }
      set_enough(span);
      cq.clearances_at_least(q.data(), e.env.data(), e.pair.data(), kRelErr, enough_body.data(), enough_pair.data());
    } else if (std::isfinite(out.min_distance)) {
      // A pair whose lower bound (bounding volumes, hulls) is at least the closest approach met
      // so far plus what the certificate needs of it cannot be the closest approach nor stop a
      // certificate: the bound serves. Only the others are measured (to kRelErr).
      set_enough(span);
      for (double& x : enough_body) x += out.min_distance;
      for (double& x : enough_pair) x += out.min_distance;
      cq.clearances_at_least(q.data(), e.env.data(), e.pair.data(), kRelErr, enough_body.data(), enough_pair.data());
    } else {
      cq.clearances(q.data(), e.env.data(), e.pair.data(), kRelErr);
    }
    auto smallest = [&] {
      double d = INFINITY;
      for (double x : e.env) d = std::min(d, x);
      for (double x : e.pair) d = std::min(d, x);
      return d;
    };
    double d = smallest();
    // A lower bound below the clearance: measured exactly before it counts as a contact.
    if (d < cl || d <= 0) cq.clearances(q.data(), e.env.data(), e.pair.data()), d = smallest();
    if (d < out.min_distance) out.min_distance = d, out.closest_time = time, q_closest = q;
    e.free = !(d < cl || d <= 0);
    return e.free;
  };
  auto safe = [&](const Eval& a, const Eval& b) {
    if (!a.free || !b.free) return false;
    const Eigen::VectorXd dq = b.q - a.q;
    std::vector<double> bound(B, 0.0);
    for (int i = 1; i < B; ++i) bound[i] = w.motion_bound(i, dq.data());
    for (int i = 0; i < B; ++i)
      if (std::isfinite(a.env[i]) && 0.5 * (a.env[i] + b.env[i] - bound[i]) <= cl) return false;
    for (size_t p = 0; p < P; ++p) {
      const auto [x, y] = w.self_pairs()[p];
      // Only the joints between the two bodies change their distance.
      const double rel = w.relative_motion_bound(x, y, dq.data());
      if (std::isfinite(a.pair[p]) && 0.5 * (a.pair[p] + b.pair[p] - rel) <= cl) return false;
    }
    return true;
  };
  auto report = [&](const Eval& e) {
    out.ok = false, out.time = e.t, out.q = e.q;
    cq.distance(e.q.data(), &out.contact);  // names the pair
    out.closest = out.contact, out.closest_time = e.t;  // a colliding motion: its first contact
    out.pair = out.closest_pair = w.describe(out.contact);
    return out;
  };

  // One-sided advancement over the samples: from an evaluated configuration a, the path on to
  // later samples (per joint, the summed |Δq| of its segments) moves body i by at most B_i, so
  // its distance stays above d_i(a) − B_i. While that stays above the clearance, and above the
  // closest approach met so far less kApproachTol (so the closest approach is still measured to
  // that tolerance), the samples need no evaluation.
  auto time_of = [&](size_t k) { return k < t.size() ? t[k] : double(k); };
  Eigen::VectorXd path(n), step(n);
  auto covered = [&](const Eval& a, const Eigen::VectorXd& L) {
    const double m = out.min_distance;
    const double floor = std::isfinite(m) && !certify_only ? std::max(cl, m - kApproachTol * m - 1e-3) : cl;
    for (int i = 1; i < B; ++i)
      if (std::isfinite(a.env[i]) && !(a.env[i] - w.motion_bound(i, L.data()) > floor)) return false;
    for (size_t p = 0; p < P; ++p) {
      const auto [x, y] = w.self_pairs()[p];
      if (std::isfinite(a.pair[p]) && !(a.pair[p] - w.relative_motion_bound(x, y, L.data()) > floor)) return false;
    }
    return true;
  };

  Eval prev;
  if (!evaluate(Q[0], time_of(0), prev, total)) return late ? timed_out() : report(prev);
  for (size_t k = 1; k < Q.size(); ++k) {
    path.setZero();
    size_t reach = k - 1;
    for (size_t s = k; s < Q.size(); ++s) {
      step = (Q[s] - Q[s - 1]).cwiseAbs();
      path += step;
      if (!covered(prev, path)) break;
      reach = s;
    }
    if (reach >= k) {  // samples k..reach are certified free: continue from the last of them
      Eval next;
      evaluate(Q[reach], time_of(reach), next, total);
      if (late) return timed_out();
      prev = std::move(next);
      k = reach;
      continue;
    }
    Eval next;
    evaluate(Q[k], time_of(k), next, total);
    if (late) return timed_out();
    // The earliest contact on the segment (a colliding sample or midpoint ends the segment
    // there: only what lies before it is searched further). Depth-first, earlier half first:
    // everything before the popped segment is certified.
    std::optional<Eval> hit;
    if (!next.free) hit = next;
    std::vector<std::pair<Eval, Eval>> stack;
    stack.push_back({prev, next});
    while (!stack.empty()) {
      auto [a, b] = std::move(stack.back());
      stack.pop_back();
      if (hit && a.t >= hit->t) continue;
      if (safe(a, b)) continue;
      if ((b.q - a.q).cwiseAbs().maxCoeff() < kMinStep || out.checked > kMaxChecks) {
        // b in contact: the contact begins here; both free: a grazing contact (distance at the
        // clearance) or too much work — not certified, reported at a.
        hit = b.free ? a : b;
        break;
      }
      Eval m;
      if (!evaluate(0.5 * (a.q + b.q), 0.5 * (a.t + b.t), m, 0.5 * (b.q - a.q).cwiseAbs())) {
        if (late) return timed_out();
        hit = m;
        stack.push_back({a, std::move(m)});
      } else {
        stack.push_back({m, b});
        stack.push_back({a, std::move(m)});
      }
    }
    if (hit) return report(*hit);
    prev = std::move(next);
  }
  if (q_closest.size() && !certify_only) {
    out.min_distance = cq.distance(q_closest.data(), &out.closest);
    if (out.closest.valid()) out.closest_pair = w.describe(out.closest);
  }
  return out;
}

}  // namespace freeswing
