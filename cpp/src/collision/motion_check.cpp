// Certified collision checking of a joint-space motion by conservative advancement: along the
// straight segment qa → qb no point of body i moves farther than B_i = motion_bound(i, qb − qa),
// so if its distances d(qa), d(qb) to what it is checked against satisfy
//   (d(qa) + d(qb) − B) / 2 > clearance      (B_i for obstacles, B_a + B_b for a self pair)
// the distance stays above the clearance on the whole segment; otherwise the segment is halved.
#include <algorithm>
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
  MotionCheck out;
  if (!w.active() || Q.empty()) return out;
  const int n = w.robot().n(), B = n + 1;
  const size_t P = w.self_pairs().size();
  const double cl = w.clearance();
  CollisionQuery cq(w);
  constexpr std::int64_t kMaxChecks = 20'000'000;  // bounded work on pathological inputs
  constexpr double kMinStep = 1e-6;                // rad: below this a near-touch is a contact
  (void)n;

  // Distances at q; false when q is in contact (closer than the clearance).
  auto evaluate = [&](const Eigen::VectorXd& q, double time, Eval& e) -> bool {
    e.q = q, e.t = time;
    e.env.resize(B), e.pair.resize(P);
    cq.clearances(q.data(), e.env.data(), e.pair.data());
    ++out.checked;
    double d = INFINITY;
    for (double x : e.env) d = std::min(d, x);
    for (double x : e.pair) d = std::min(d, x);
    out.min_distance = std::min(out.min_distance, d);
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
      if (std::isfinite(a.pair[p]) && 0.5 * (a.pair[p] + b.pair[p] - bound[x] - bound[y]) <= cl) return false;
    }
    return true;
  };
  auto report = [&](const Eval& e) {
    out.ok = false, out.time = e.t, out.q = e.q;
    cq.distance(e.q.data(), &out.contact);  // names the pair
    return out;
  };

  Eval prev;
  if (!evaluate(Q[0], t.empty() ? 0.0 : t[0], prev)) return report(prev);
  for (size_t k = 1; k < Q.size(); ++k) {
    Eval next;
    evaluate(Q[k], k < t.size() ? t[k] : double(k), next);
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
      if (!evaluate(0.5 * (a.q + b.q), 0.5 * (a.t + b.t), m)) {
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
  return out;
}

}  // namespace freeswing
