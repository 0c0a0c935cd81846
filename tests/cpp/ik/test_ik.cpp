// All-solutions IK with a locked joint, against FK (round trips), an independent dense
// multi-start Newton search written here on the robot's own fk/jacobian, and input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "freeswing/core/error.hpp"
#include "freeswing/ik/ik.hpp"
#include "freeswing/core/parallel.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

namespace {

double pose_err(const Frame& a, const Frame& b) {
  const Eigen::AngleAxisd aa(a.R.transpose() * b.R);
  return std::max((a.p - b.p).norm(), std::abs(aa.angle()));
}

double max_abs_diff(const double* a, const double* b, int n) {
  double d = 0;
  for (int i = 0; i < n; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

// Checks every returned solution: pose ≤ 1e-9, inside limits, locked joint at its angle, and no
// two solutions equal. Returns whether q is among them.
bool check_solutions(const Robot& r, int locked, double angle, const Frame& T,
                     const IkSolutions& S, const double* q) {
  const int n = r.n();
  bool found = false;
  for (int s = 0; s < S.size(); ++s) {
    const double* x = S[s];
    EXPECT_LE(pose_err(fk(r, x), T), 1e-9);
    EXPECT_EQ(x[locked], angle);
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(x[i], r.joints()[i].lower);
      EXPECT_LE(x[i], r.joints()[i].upper);
    }
    for (int t = 0; t < s; ++t) EXPECT_GT(max_abs_diff(S[t], x, n), 1e-7);
    if (q && max_abs_diff(x, q, n) < 1e-6) found = true;
  }
  return found;
}

struct Case {
  std::string arm;
  int joint;  // 0-based
};

class EveryLock : public ::testing::TestWithParam<Case> {};

TEST_P(EveryLock, ContainsTheConfigurationThatMadeThePose) {
  const Case c = GetParam();
  Robot r = Robot::from_file(data(c.arm));
  std::mt19937_64 g(100 + c.joint);
  const bool closed = c.joint <= 1 || c.joint >= 5;
  const int trials = 1000;
  int found = 0, certified = 0;
  IkSolutions S;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    const Frame T = fk(r, q.data());
    LockedIk plan(r, c.joint, q(c.joint));
    EXPECT_EQ(plan.method(), closed ? IkMethod::ClosedForm : IkMethod::General6R);
    plan.solve(T, S);
    if (check_solutions(r, c.joint, q(c.joint), T, S, q.data())) ++found;
    certified += S.complete;
  }
  EXPECT_EQ(found, trials);
  // The elimination certifies all but the poses near a singularity (a near-double root).
  EXPECT_GE(certified, closed ? trials : static_cast<int>(0.97 * trials));
  RecordProperty("found", found);
  RecordProperty("certified", certified);
}

std::vector<Case> cases() {
  std::vector<Case> v;
  for (const char* a : {"robots/ssrms_bupt.yaml", "robots/canadarm2.yaml"})
    for (int j = 0; j < 7; ++j) v.push_back({a, j});
  return v;
}

INSTANTIATE_TEST_SUITE_P(Arms, EveryLock, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string a = i.param.arm.find("bupt") != std::string::npos
                                               ? "bupt" : "canadarm2";
                           return a + "_J" + std::to_string(i.param.joint + 1);
                         });

// Independent dense search: Newton from many seeds on the 7-joint robot's own fk/jacobian with
// the locked column removed; distinct solutions modulo 2π.
// Adds q to sols unless one of them equals it modulo 2π (to 1e-6 rad).
void add_distinct(std::vector<std::vector<double>>& sols, const std::vector<double>& q) {
  for (const auto& o : sols) {
    double d = 0;
    for (size_t i = 0; i < q.size(); ++i) d = std::max(d, std::abs(wrap(o[i] - q[i])));
    if (d < 1e-6) return;
  }
  sols.push_back(q);
}

std::vector<std::vector<double>> dense_search(const Robot& r, int locked, double angle,
                                              const Frame& T, int seeds) {
  const int n = r.n();
  std::vector<std::vector<double>> sols;
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int s = 0; s < seeds; ++s) {
    std::vector<double> q(n);
    for (int i = 0; i < n; ++i) q[i] = i == locked ? angle : U(g);
    bool ok = false;
    for (int it = 0; it < 60; ++it) {
      JacobianMat J;
      Frame F;
      jacobian(r, q.data(), J, &F);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = T.p - F.p;
      const Eigen::AngleAxisd aa(T.R * F.R.transpose());
      e.tail<3>() = aa.angle() * aa.axis();
      if (e.norm() < 1e-12) { ok = true; break; }
      Eigen::Matrix<double, 6, 6> Jr;
      for (int i = 0, k = 0; i < n; ++i)
        if (i != locked) Jr.col(k++) = J.col(i);
      Eigen::Matrix<double, 6, 1> d =
          (Jr.transpose() * Jr + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity())
              .ldlt().solve(Jr.transpose() * e);
      const double m = d.cwiseAbs().maxCoeff();
      if (m > 0.5) d *= 0.5 / m;
      for (int i = 0, k = 0; i < n; ++i)
        if (i != locked) q[i] += d(k++);
    }
    if (!ok) continue;
    for (double& x : q) x = wrap(x);
    q[locked] = angle;
    add_distinct(sols, q);
  }
  return sols;
}

TEST_P(EveryLock, SolutionCountEqualsDenseSearch) {
  const Case c = GetParam();
  Robot r = Robot::from_file(data(c.arm));
  std::mt19937_64 g(300 + c.joint);
  const int n = r.n();
  for (int t = 0; t < 3; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    const Frame T = fk(r, q.data());
    auto ref = dense_search(r, c.joint, q(c.joint), T, 3000);
    IkSolutions S;
    IkOptions one;
    ik_locked(r, c.joint, q(c.joint), T, S, one);
    // Distinct solutions modulo 2π, and each reference solution among them.
    std::vector<std::vector<double>> mine;
    for (int s = 0; s < S.size(); ++s) {
      std::vector<double> x(S[s], S[s] + n);
      for (double& v : x) v = wrap(v);
      add_distinct(mine, x);
    }
    // Every dense-search solution is found. The closed form's count equals the dense search's;
    // for the numerical method the dense search can miss near-double pairs (two genuine
    // solutions ~1e-3 rad apart with tiny Newton basins) that the sweep brackets, so there the
    // count is at least the dense search's (each extra one is checked genuine and distinct).
    for (auto& x : ref) {
      double best = 1e9;
      for (auto& y : mine) {
        double d = 0;
        for (int i = 0; i < n; ++i) d = std::max(d, std::abs(wrap(x[i] - y[i])));
        best = std::min(best, d);
      }
      EXPECT_LT(best, 1e-6) << "pose " << t << ": a dense-search solution is missing";
    }
    const bool closed = c.joint <= 1 || c.joint >= 5;
    if (closed)
      EXPECT_EQ(mine.size(), ref.size()) << "pose " << t;
    else
      EXPECT_GE(mine.size(), ref.size()) << "pose " << t;
    check_solutions(r, c.joint, q(c.joint), T, S, nullptr);
    // Copies within limits: each distinct solution appears Π_i #{k : u_i + 2πk in limits} times.
    size_t expected_rows = 0;
    for (auto& x : mine) {
      size_t copies = 1;
      for (int i = 0; i < n; ++i) {
        if (i == c.joint) continue;
        int m = 0;
        for (int k = -3; k <= 3; ++k) {
          const double v = x[i] + 2 * M_PI * k;
          if (v >= r.joints()[i].lower - 1e-9 && v <= r.joints()[i].upper + 1e-9) ++m;
        }
        copies *= m;
      }
      expected_rows += copies;
    }
    EXPECT_EQ(static_cast<size_t>(S.size()), expected_rows);
  }
}

TEST(Ik, UnreachablePoseGivesNoSolution) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  Frame T;
  T.p = Eigen::Vector3d(40, 0, 0);
  IkSolutions S;
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(ik_locked(r, j, 0.3, T, S), 0);
    EXPECT_EQ(S.size(), 0);
  }
}

TEST(Ik, BadInputsThrow) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  IkSolutions S;
  Frame T;
  T.p(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ik_locked(r, 1, 0.0, T, S), InputError);
  Frame Tr;
  Tr.R(0, 1) = 0.3;
  EXPECT_THROW(ik_locked(r, 1, 0.0, Tr, S), InputError);
  EXPECT_THROW(ik_locked(r, 1, 4.0, Frame(), S), InputError);   // outside ±180°
  EXPECT_THROW(ik_locked(r, 7, 0.0, Frame(), S), InputError);
  IkOptions o;
  o.method = IkMethod::ClosedForm;
  EXPECT_THROW(ik_locked(r, 3, 0.0, Frame(), S, o), InputError);  // J4: no parallel triple
}

TEST(Ik, ReducedChainMatchesRobot) {
  Robot r = Robot::from_file(data("robots/canadarm2.yaml"));
  std::mt19937_64 g(5);
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd q = test::random_q(r, g);
    const ReducedChain c = reduce_chain(r, j, q(j));
    double u[6];
    for (int i = 0; i < 6; ++i) u[i] = q(c.joint[i]);
    EXPECT_LT(pose_err(chain_fk(c, u), fk(r, q.data())), 1e-12);
    Eigen::Matrix<double, 6, 6> J;
    Frame F;
    chain_jacobian(c, u, J, F);
    JacobianMat Jf;
    jacobian(r, q.data(), Jf);
    for (int i = 0; i < 6; ++i) EXPECT_LT((J.col(i) - Jf.col(c.joint[i])).norm(), 1e-12);
  }
  // Parallel axes found from the chain: J3, J4, J5 of the intact arm.
  const ReducedChain full = reduce_chain(r, 6, 0.0);  // J7 fused: free J1..J6
  EXPECT_FALSE(axes_parallel(full, 1));
  EXPECT_TRUE(axes_parallel(full, 2));
  EXPECT_TRUE(axes_parallel(full, 3));
  EXPECT_FALSE(axes_parallel(full, 4));
}

TEST(Ik, MethodsAgreeOnClosedFormPoses) {
  // The generic multi-start fallback recovers the closed form's set (sanity of both).
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  std::mt19937_64 g(9);
  IkOptions ms;
  ms.method = IkMethod::MultiStart;
  ms.multistart_seeds = 1500;
  for (int j : {0, 1, 5, 6}) {
    Eigen::VectorXd q = test::random_q(r, g);
    const Frame T = fk(r, q.data());
    IkSolutions a, b;
    ik_locked(r, j, q(j), T, a);
    ik_locked(r, j, q(j), T, b, ms);
    ASSERT_EQ(a.size(), b.size()) << "J" << j + 1;
    for (int s = 0; s < a.size(); ++s) {
      double best = 1e9;
      for (int t = 0; t < b.size(); ++t) best = std::min(best, max_abs_diff(a[s], b[t], 7));
      EXPECT_LT(best, 1e-7) << "J" << j + 1;
    }
  }
}

TEST(Ik, BatchEqualsSingleSolvesForAnyThreadCount) {
  Robot r = Robot::from_file(data("robots/canadarm2.yaml"));
  std::mt19937_64 g(11);
  const int N = 60;
  std::vector<double> angles(N);
  std::vector<Frame> poses(N);
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd q = test::random_q(r, g);
    angles[k] = k < N / 2 ? 0.25 : q(1);  // a one-angle run, then varying angles
    q(1) = angles[k];
    poses[k] = fk(r, q.data());
  }
  const int t0 = num_threads();
  IkBatch b1, b2;
  set_num_threads(1);
  ik_locked_batch(r, 1, angles.data(), poses.data(), N, b1);
  set_num_threads(2);
  ik_locked_batch(r, 1, angles.data(), poses.data(), N, b2);
  set_num_threads(t0);
  ASSERT_EQ(b1.q, b2.q);
  ASSERT_EQ(b1.index, b2.index);
  size_t row = 0;
  for (int k = 0; k < N; ++k) {
    IkSolutions S;
    ik_locked(r, 1, angles[k], poses[k], S);
    for (int s = 0; s < S.size(); ++s, ++row) {
      ASSERT_LT(row, b1.index.size());
      EXPECT_EQ(b1.index[row], k);
      EXPECT_EQ(max_abs_diff(S[s], b1.q.data() + row * 7, 7), 0.0);
    }
  }
  EXPECT_EQ(row, b1.index.size());
}

}  // namespace

// The KUKA iiwa 14 (spherical shoulder and wrist): every lock but J4 is the spherical-wrist
// closed form, complete, with the generating configuration among the solutions; J4 locked
// leaves a self-motion continuum, flagged, every sample reaching the pose.
TEST(Ik, SphericalWristArmEveryLock) {
  const Robot r = Robot::from_file(data("robots/kuka_iiwa14.yaml"));
  std::mt19937_64 g(5);
  for (int j = 0; j < 7; ++j) {
    for (int t = 0; t < 40; ++t) {
      double q[7];
      for (int i = 0; i < 7; ++i)
        q[i] = std::uniform_real_distribution<double>(r.joints()[i].lower, r.joints()[i].upper)(g);
      const Frame T = fk(r, q);
      IkSolutions S;
      ik_locked(r, j, q[j], T, S);
      EXPECT_EQ(S.method, IkMethod::SphericalWrist);
      EXPECT_TRUE(S.complete);
      EXPECT_EQ(S.continuum, j == 3);
      const bool found = check_solutions(r, j, q[j], T, S, q);
      if (j != 3) {
        EXPECT_TRUE(found) << "J" << j + 1 << " pose " << t;
        EXPECT_LE(S.size(), 8);
      } else {
        EXPECT_GE(S.size(), 10);  // a sample of 36 per free parameter, within the limits
      }
    }
  }
}
