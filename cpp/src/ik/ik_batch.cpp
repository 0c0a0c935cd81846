// Batched all-solutions IK over (angle, pose) pairs: OpenMP over inputs, one plan per thread
// (rebuilt only when the locked angle changes), results gathered in input order.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <omp.h>

#include "freeswing/core/error.hpp"
#include "freeswing/ik/ik.hpp"

namespace freeswing {

void ik_locked_batch(const Robot& robot, int locked, const double* angles, const Frame* poses,
                     std::int64_t N, IkBatch& out, const IkOptions& opt) {
  require(N >= 0, "poses: negative batch size");
  require(locked >= 0 && locked < robot.n(),
          "failed_joint: joint index out of range 1.." + std::to_string(robot.n()));
  const Joint& jl = robot.joints()[locked];
  for (std::int64_t k = 0; k < N; ++k) {
    require(std::isfinite(angles[k]) && within_limits(jl, angles[k]),
            "locked_angles[" + std::to_string(k) + "]: not finite or outside the limits of " +
                jl.name);
    check_pose(poses[k], "poses[" + std::to_string(k) + "]");
  }
  { LockedIk probe(robot, locked, N ? angles[0] : 0.5 * (jl.lower + jl.upper), opt); }  // options

  const int n = robot.n();
  out.n = n;
  std::vector<std::int64_t> counts(N, 0);
  out.method.assign(N, 0);
  out.complete.assign(N, 0);
  out.continuum.assign(N, 0);
  const int T = std::max(1, std::min<int>(omp_get_max_threads(), static_cast<int>(std::max<std::int64_t>(1, N / 4))));
  struct Part {
    std::vector<double> q;
    std::vector<std::int64_t> first;  // per item handled: start row in q
    std::vector<std::int64_t> item;
  };
  std::vector<Part> parts(T);
  // A plan depends on its angle (e.g. closed_form needs parallel axes, which one locked angle may
  // give and another not): an exception must not leave the parallel region (that aborts), so the
  // one of the lowest input index is kept and rethrown after it.
  std::int64_t err_k = N;
  std::string err_msg;
  bool err_input = true;
#pragma omp parallel num_threads(T)
  {
    Part& part = parts[omp_get_thread_num()];
    std::unique_ptr<LockedIk> plan;
    double plan_angle = 0;
#pragma omp for schedule(dynamic, 16)
    for (std::int64_t k = 0; k < N; ++k) {
      try {
        if (!plan || std::memcmp(&plan_angle, &angles[k], sizeof(double)) != 0) {
          plan.reset();
          plan.reset(new LockedIk(robot, locked, angles[k], opt));
          plan_angle = angles[k];
        }
        part.item.push_back(k);
        part.first.push_back(static_cast<std::int64_t>(part.q.size() / n));
        counts[k] = plan->solve_append(poses[k], part.q);
        const IkStatus st = plan->status();
        out.method[k] = static_cast<std::uint8_t>(st.method);
        out.complete[k] = st.complete;
        out.continuum[k] = st.continuum;
      } catch (const std::exception& e) {
        const bool input = dynamic_cast<const InputError*>(&e) != nullptr;
#pragma omp critical(ik_batch_error)
        if (k < err_k) err_k = k, err_msg = e.what(), err_input = input;
      }
    }
  }
  if (err_k < N) {
    const std::string m = "locked_angles[" + std::to_string(err_k) + "]: " + err_msg;
    if (err_input) throw InputError(m);
    throw std::runtime_error(m);
  }
  std::vector<std::int64_t> offset(N + 1, 0);
  for (std::int64_t k = 0; k < N; ++k) offset[k + 1] = offset[k] + counts[k];
  out.q.resize(static_cast<size_t>(offset[N]) * n);
  out.index.resize(offset[N]);
  for (const Part& part : parts)
    for (size_t i = 0; i < part.item.size(); ++i) {
      const std::int64_t k = part.item[i], c = counts[k];
      std::memcpy(out.q.data() + offset[k] * n, part.q.data() + part.first[i] * n,
                  sizeof(double) * c * n);
      for (std::int64_t s = 0; s < c; ++s) out.index[offset[k] + s] = k;
    }
}

}  // namespace freeswing
