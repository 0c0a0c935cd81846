// The ocp controller (ocp.hpp): several active joints by direct multiple shooting on the whole
// arm's dynamics, solved by IPOPT through CasADi (derivatives by CasADi's AD of chain_rnea), then
// simulated on the full KDL model, the active joints tracking the solution by computed torque.
#include <casadi/casadi.hpp>
#include <kdl/chaindynparam.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sstream>

#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dynamics/chain_rnea.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "freeswing/dynamics/ocp.hpp"
#include "freeswing/dynamics/several_cruise.hpp"
#include "dynamics/passive_loop.hpp"

namespace freeswing {

namespace {

using casadi::DM;
using casadi::MX;
using casadi::Slice;
using casadi::SX;

std::string deg(double rad) {
  std::ostringstream s;
  s.precision(5);
  s << rad * kDegPerRad;
  return s.str();
}

// The free joints' layout in the OCP state x = [q_A (m), q_p, dq_A (m), dq_p, a_A (m)].
struct Layout {
  int m = 0;
  int q(int j) const { return j; }       // j < m: active, j == m: passive
  int dq(int j) const { return m + 1 + j; }
  int a(int j) const { return 2 * (m + 1) + j; }
  int nx() const { return 3 * m + 2; }
};

// ẋ of the OCP model for jerk u (SX): the passive acceleration from the passive row of the
// Newton-Euler, M_pp q̈p = −μ q̇p − (Σ_j M_pj q̈j + h_p + g_p).
SX ocp_rhs(const ChainRneaData& dg, const ChainRneaData& d0, const SeveralJointsProblem& p, const Layout& L,
           const SX& x, const SX& u) {
  const int n = dg.n(), m = L.m;
  std::vector<SX> q(n), dq(n, SX(0)), a(n, SX(0)), zero(n, SX(0)), e(n, SX(0));
  for (int i = 0; i < n; ++i) q[i] = SX(p.q(i));
  for (int j = 0; j < m; ++j) {
    const int i = p.active[j];
    q[i] = x(L.q(j)), dq[i] = x(L.dq(j)), a[i] = x(L.a(j));
  }
  q[p.failed] = x(L.q(m)), dq[p.failed] = x(L.dq(m));
  e[p.failed] = SX(1);
  const SX r0 = chain_rnea<SX>(dg, q, dq, a)[p.failed];
  const SX Mpp = chain_rnea<SX>(d0, q, zero, e)[p.failed];
  const SX ap = (-p.friction * x(L.dq(m)) - r0) / Mpp;
  std::vector<SX> out(L.nx());
  for (int j = 0; j <= m; ++j) out[L.q(j)] = x(L.dq(j));
  for (int j = 0; j < m; ++j) out[L.dq(j)] = x(L.a(j)), out[L.a(j)] = u(j);
  out[L.dq(m)] = ap;
  return SX::vertcat(out);
}

// The active joints' torques at a state (SX), with the passive acceleration of the free swing.
SX ocp_torques(const ChainRneaData& dg, const ChainRneaData& d0, const SeveralJointsProblem& p, const Layout& L,
               const SX& x) {
  const int n = dg.n(), m = L.m;
  const SX xd = ocp_rhs(dg, d0, p, L, x, SX::zeros(m));
  std::vector<SX> q(n), dq(n, SX(0)), a(n, SX(0));
  for (int i = 0; i < n; ++i) q[i] = SX(p.q(i));
  for (int j = 0; j < m; ++j) {
    const int i = p.active[j];
    q[i] = x(L.q(j)), dq[i] = x(L.dq(j)), a[i] = x(L.a(j));
  }
  q[p.failed] = x(L.q(m)), dq[p.failed] = x(L.dq(m)), a[p.failed] = xd(L.dq(m));
  const std::vector<SX> tau = chain_rnea<SX>(dg, q, dq, a);
  std::vector<SX> out;
  for (int j = 0; j < m; ++j) out.push_back(tau[p.active[j]]);
  return SX::vertcat(out);
}

// The true-dynamics simulation: the full KDL model, the active joints by computed torque
// (held over each step), the passive one free (friction only) until braked.
class OcpSim {
 public:
  OcpSim(const SeveralJointsProblem& p)
      : p_(p), n_(p.robot->n()), dyn_(p.robot->chain(), KDL::Vector(p.gravity.x(), p.gravity.y(), p.gravity.z())),
        kq_(n_), kdq_(n_), c_(n_), g_(n_), H_(n_) {}
  // M, C q̇ + g of the whole arm at (q, dq).
  void eval(const Eigen::VectorXd& q, const Eigen::VectorXd& dq) {
    kq_.data = q, kdq_.data = dq;
    dyn_.JntToMass(kq_, H_);
    dyn_.JntToCoriolis(kq_, kdq_, c_);
    dyn_.JntToGravity(kq_, g_);
    M_ = H_.data;
    hg_ = c_.data + g_.data;
  }
  // Accelerations of the free joints for the active torques tau (n-vector, entries of active
  // joints used); braked: the passive joint held.
  Eigen::VectorXd accel(const Eigen::VectorXd& q, const Eigen::VectorXd& dq, const Eigen::VectorXd& tau, bool braked) {
    eval(q, dq);
    std::vector<int> F = p_.active;
    if (!braked) F.push_back(p_.failed);
    const int f = static_cast<int>(F.size());
    Eigen::MatrixXd A(f, f);
    Eigen::VectorXd b(f);
    for (int r = 0; r < f; ++r) {
      for (int c = 0; c < f; ++c) A(r, c) = M_(F[r], F[c]);
      b(r) = (F[r] == p_.failed ? -p_.friction * dq(p_.failed) : tau(F[r])) - hg_(F[r]);
    }
    const Eigen::VectorXd x = A.ldlt().solve(b);
    Eigen::VectorXd ddq = Eigen::VectorXd::Zero(n_);
    for (int r = 0; r < f; ++r) ddq(F[r]) = x(r);
    return ddq;
  }
  // Computed torque giving the active joints accelerations aA (n-vector, active entries).
  Eigen::VectorXd torque(const Eigen::VectorXd& q, const Eigen::VectorXd& dq, const Eigen::VectorXd& aA, bool braked,
                         double* ap_out = nullptr) {
    eval(q, dq);
    const int k = p_.failed;
    double ap = 0;
    if (!braked) {
      double s = hg_(k) + p_.friction * dq(k);
      for (int i : p_.active) s += M_(k, i) * aA(i);
      ap = -s / M_(k, k);
    }
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(n_);
    for (int i : p_.active) {
      double s = hg_(i) + M_(i, k) * ap;
      for (int j : p_.active) s += M_(i, j) * aA(j);
      tau(i) = s;
    }
    if (ap_out) *ap_out = ap;
    return tau;
  }

 private:
  const SeveralJointsProblem& p_;
  int n_;
  KDL::ChainDynParam dyn_;
  KDL::JntArray kq_, kdq_, c_, g_;
  KDL::JntSpaceInertiaMatrix H_;
  Eigen::MatrixXd M_;
  Eigen::VectorXd hg_;
};

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

PassiveResult ocp_adjust(const SeveralJointsProblem& p, OcpReport* report) {
  require(p.robot != nullptr, "ocp: no robot");
  const Robot& robot = *p.robot;
  const int n = robot.n(), k = p.failed;
  const int m = static_cast<int>(p.active.size());
  require(m >= 1, "active: ocp needs at least one active joint");
  const std::map<std::string, double> prm = controller_params(find_controller("ocp").spec, p.o.params, "params");
  const int N = static_cast<int>(prm.at("intervals")), ns = static_cast<int>(prm.at("substeps"));
  const double w = prm.at("effort_weight");
  const double t0 = cpu_seconds();
  const Joint& P = robot.joints()[k];
  const double margin = p.o.limit_margin;
  Layout L;
  L.m = m;
  const ChainRneaData dg = chain_rnea_data(robot, p.gravity), d0 = chain_rnea_data(robot);

  // The free joints' velocities once the others are braked: their generalized momenta kept.
  const Eigen::VectorXd dq0 = free_joint_rates(p);

  // One shooting interval: ns RK4 steps of h/ns (SX, differentiated by CasADi).
  SX x = SX::sym("x", L.nx()), u = SX::sym("u", m), h = SX::sym("h");
  casadi::Function f("f", {x, u}, {ocp_rhs(dg, d0, p, L, x, u)});
  SX xi = x;
  const SX dt = h / ns;
  for (int s = 0; s < ns; ++s) {
    const SX k1 = f(std::vector<SX>{xi, u})[0];
    const SX k2 = f(std::vector<SX>{xi + dt / 2 * k1, u})[0];
    const SX k3 = f(std::vector<SX>{xi + dt / 2 * k2, u})[0];
    const SX k4 = f(std::vector<SX>{xi + dt * k3, u})[0];
    xi = xi + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  casadi::Function F("F", {x, u, h}, {xi});
  casadi::Function Tq("Tq", {x}, {ocp_torques(dg, d0, p, L, x)});

  std::vector<double> lo(m), hi(m), vmax(m), amax(m), tmax(m);
  for (int j = 0; j < m; ++j) {
    const int i = p.active[j];
    lo[j] = robot.joints()[i].lower, hi[j] = robot.joints()[i].upper;
    vmax[j] = margin * p.max_velocity(i), amax[j] = margin * p.max_acceleration(i);
    tmax[j] = p.max_torque.size() && p.max_torque(i) > 0 ? margin * p.max_torque(i) : 0;
  }

  // The passive joint's aim at T: the target at rest, corrected below by the simulated miss.
  double aim_q = p.target, aim_v = 0;
  auto solve = [&](const DM& X0, const DM& U0, double T0, casadi::Dict& stats, DM& Xs, DM& Us, double& Ts) {
    casadi::Opti opti;
    MX X = opti.variable(L.nx(), N + 1), U = opti.variable(m, N), T = opti.variable();
    MX hN = T / N;
    std::vector<MX> nxt = F.map(N)(std::vector<MX>{X(Slice(), Slice(0, N)), U, MX::repmat(hN, 1, N)});
    opti.subject_to(X(Slice(), Slice(1, N + 1)) == nxt[0]);
    for (int j = 0; j < m; ++j) {
      const int i = p.active[j];
      opti.subject_to(X(L.q(j), 0) == p.q(i));
      opti.subject_to(X(L.dq(j), 0) == dq0(i));
      // Positions kept a hair inside the limits (tracking and the cubic between checks).
      const double inset = std::min(0.1 * kRadPerDeg, 0.01 * (hi[j] - lo[j]));
      opti.subject_to(opti.bounded(lo[j] + inset, X(L.q(j), Slice()), hi[j] - inset));
      opti.subject_to(opti.bounded(-vmax[j], X(L.dq(j), Slice()), vmax[j]));
      opti.subject_to(opti.bounded(-amax[j], X(L.a(j), Slice()), amax[j]));
      // Between nodes (constant jerk: q cubic, q̇ quadratic) at quarter points too.
      {
        const MX q0 = X(L.q(j), Slice(0, N)), v0 = X(L.dq(j), Slice(0, N)), a0 = X(L.a(j), Slice(0, N));
        const MX jr = U(j, Slice());
        for (double fr : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875}) {
          const MX sI = fr * hN;
          const MX qs = q0 + v0 * sI + a0 * sI * sI / 2 + jr * sI * sI * sI / 6;
          const MX vs = v0 + a0 * sI + jr * sI * sI / 2;
          opti.subject_to(opti.bounded(lo[j] + inset, qs, hi[j] - inset));
          opti.subject_to(opti.bounded(-vmax[j], vs, vmax[j]));
        }
      }
      // Able to stop within the position limits after the brake, at the acceleration limit.
      const MX vT = X(L.dq(j), N), qT = X(L.q(j), N);
      opti.subject_to(vT * fabs(vT) <= 2 * amax[j] * (hi[j] - inset - qT));
      opti.subject_to(-vT * fabs(vT) <= 2 * amax[j] * (qT - lo[j] - inset));
    }
    opti.subject_to(X(L.q(m), 0) == p.q(k));
    opti.subject_to(X(L.dq(m), 0) == dq0(k));
    if (p.o.passive_stops) opti.subject_to(opti.bounded(P.lower, X(L.q(m), Slice()), P.upper));
    opti.subject_to(X(L.q(m), N) == aim_q);
    opti.subject_to(X(L.dq(m), N) == aim_v);
    bool any_torque = false;
    for (double t : tmax) any_torque = any_torque || t > 0;
    if (any_torque) {
      const MX tau = Tq.map(N + 1)(std::vector<MX>{X})[0];
      for (int j = 0; j < m; ++j)
        if (tmax[j] > 0) opti.subject_to(opti.bounded(-tmax[j], tau(j, Slice()), tmax[j]));
    }
    opti.subject_to(opti.bounded(0.5, T, p.o.t_max));
    MX effort = 0, jerk = 0;
    for (int j = 0; j < m; ++j) {
      effort += sumsqr(X(L.a(j), Slice(0, N)) / amax[j]);
      jerk += sumsqr(U(j, Slice()) / amax[j]);
    }
    opti.minimize(T + w * effort * hN + 1e-3 * jerk * hN);
    opti.set_initial(X, X0);
    opti.set_initial(U, U0);
    opti.set_initial(T, T0);
    casadi::Dict popts{{"print_time", false}, {"expand", true}};
    casadi::Dict sopts{{"print_level", 0},          {"max_iter", static_cast<int>(prm.at("max_iter"))},
                       {"tol", 1e-9},               {"constr_viol_tol", 1e-10},
                       {"acceptable_tol", 1e-7},    {"sb", "yes"},
                       {"mu_strategy", "adaptive"}};
    // A CPU-time cap makes the answer depend on the machine: only when asked for (max_iter bounds
    // the work deterministically).
    if (prm.at("max_cpu_s") > 0) sopts["max_cpu_time"] = prm.at("max_cpu_s");
    if (prm.at("exact_hessian") == 0) sopts["hessian_approximation"] = "limited-memory";
    opti.solver("ipopt", popts, sopts);
    try {
      casadi::OptiSol sol = opti.solve_limited();
      stats = opti.stats();
      Xs = sol.value(X), Us = sol.value(U), Ts = static_cast<double>(sol.value(T));
    } catch (const std::exception& e) {  // a failed solve (restoration failure, …): not this guess
      stats = opti.stats();
      if (!stats.count("return_status")) stats["return_status"] = std::string("error");
    }
  };

  // Initial guesses: the warm start (a single-joint motion resampled at the nodes), else a loop
  // of the active joints (quarter-phase sines) in one and then the other sense.
  std::vector<std::pair<DM, double>> guesses;
  std::string guess_note;
  if (p.warm && p.warm->settled && !p.warm->series.t.empty()) {
    const Series& S = p.warm->series;
    const double T0 = p.warm->passive_settle_time;
    DM X0 = DM::zeros(L.nx(), N + 1);
    for (int c = 0; c <= N; ++c) {
      const double t = T0 * c / N;
      size_t s = std::upper_bound(S.t.begin(), S.t.end(), t) - S.t.begin();
      s = std::clamp<size_t>(s, 1, S.t.size() - 1);
      const double f = std::clamp((t - S.t[s - 1]) / std::max(1e-12, S.t[s] - S.t[s - 1]), 0.0, 1.0);
      auto lerp = [&](const std::vector<double>& v) { return v[s - 1] + f * (v[s] - v[s - 1]); };
      for (int j = 0; j < m; ++j) {
        if (p.active[j] == p.warm_active) {
          X0(L.q(j), c) = lerp(S.qa), X0(L.dq(j), c) = lerp(S.dqa);
          const double dtw = S.t[s] - S.t[s - 1];
          X0(L.a(j), c) = dtw > 0 ? (S.dqa[s] - S.dqa[s - 1]) / dtw : 0.0;
        } else {
          X0(L.q(j), c) = p.q(p.active[j]);
        }
      }
      X0(L.q(m), c) = lerp(S.qp), X0(L.dq(m), c) = lerp(S.dqp);
    }
    guesses.push_back({X0, T0});
  }
  {
    double T0 = prm.at("guess_duration");
    std::vector<double> A(m);
    for (int j = 0; j < m; ++j) {
      const int i = p.active[j];
      const double room = std::min(hi[j] - p.q(i), p.q(i) - lo[j]);
      A[j] = std::max(0.0, std::min({15 * kRadPerDeg, 0.45 * room, 0.2 * (hi[j] - lo[j])}));
      if (prm.at("guess_duration") <= 0 && A[j] > 0)
        T0 = std::max({T0, 2 * M_PI * A[j] / (0.5 * vmax[j]), 2 * M_PI * std::sqrt(A[j] / (0.5 * amax[j]))});
    }
    T0 = std::clamp(T0 > 0 ? T0 : 10.0, 1.0, p.o.t_max);
    for (double sense : {1.0, -1.0}) {
      DM X0 = DM::zeros(L.nx(), N + 1);
      const double om = 2 * M_PI / T0;
      for (int c = 0; c <= N; ++c) {
        const double t = T0 * c / N;
        for (int j = 0; j < m; ++j) {
          const double ph = sense * (j % 2) * M_PI / 2;
          // A closed loop from q0: A (cos(ωt + φ) − cos φ) for even joints, A (sin…) for odd ones.
          X0(L.q(j), c) = p.q(p.active[j]) + A[j] * (std::cos(om * t + ph) - std::cos(ph)) * (j % 2 ? 1 : -1);
          X0(L.dq(j), c) = -A[j] * om * std::sin(om * t + ph) * (j % 2 ? 1 : -1);
          X0(L.a(j), c) = -A[j] * om * om * std::cos(om * t + ph) * (j % 2 ? 1 : -1);
        }
        X0(L.q(m), c) = p.q(k) + (p.target - p.q(k)) * c / N;
      }
      guesses.push_back({X0, T0});
    }
  }

  DM Xs, Us = DM::zeros(m, N);
  double Ts = NAN;
  std::string status;
  int iters = 0;
  bool warm_used = false;
  // The solver's model integrates each interval by RK4, the simulation by far finer steps: the
  // passive joint's miss at T is that discretization error, nearly the same for a nearby aim. So
  // the aim is shifted by the miss and the problem re-solved from its solution (at most 3 times).
  const int max_pass = 4;
  for (int pass = 0; pass < max_pass; ++pass) {
  bool ok = false;
  for (size_t g = 0; g < guesses.size() && !ok; ++g) {
    casadi::Dict stats;
    const DM U0 = pass ? Us : DM::zeros(m, N);
    solve(guesses[g].first, U0, guesses[g].second, stats, Xs, Us, Ts);
    status = stats.count("return_status") ? stats.at("return_status").get_str() : "?";
    iters += stats.count("iter_count") ? static_cast<int>(stats.at("iter_count")) : 0;
    ok = status == "Solve_Succeeded" || status == "Solved_To_Acceptable_Level";
    if (pass == 0) warm_used = ok && p.warm && g == 0 && p.warm->settled;
  }
  const double solve_cpu = cpu_seconds() - t0;
  if (report) {
    report->status = status, report->iterations = iters, report->duration = Ts, report->solve_seconds = solve_cpu;
    report->warm_started = warm_used, report->intervals = N;
  }
  if (!ok)
    passive::refuse("ocp: IPOPT finds no motion of " + std::to_string(m) + " joints that brakes " + P.name + " at " +
                     deg(p.target) + " deg within the limits (" + status + ")");

  // The solution's active-joint reference: on each interval a constant jerk from the node.
  const std::vector<double> Xv = static_cast<std::vector<double>>(Xs), Uv = static_cast<std::vector<double>>(Us);
  auto X_at = [&](int r, int c) { return Xv[static_cast<size_t>(c) * L.nx() + r]; };  // column-major
  auto U_at = [&](int j, int c) { return Uv[static_cast<size_t>(c) * m + j]; };
  const double hI = Ts / N;
  auto reference = [&](double t, int j, double& q, double& v, double& a) {
    const int c = std::clamp(static_cast<int>(std::floor(t / hI)), 0, N - 1);
    const double s = t - c * hI, jr = U_at(j, c);
    const double q0 = X_at(L.q(j), c), v0 = X_at(L.dq(j), c), a0 = X_at(L.a(j), c);
    q = q0 + v0 * s + a0 * s * s / 2 + jr * s * s * s / 6;
    v = v0 + a0 * s + jr * s * s / 2;
    a = a0 + jr * s;
  };

  // Simulation: steps aligned with the intervals, at most o.dt.
  double eq = 0, ev = 0;
  bool miss = false;
  OcpSim sim(p);
  const int per = std::max(1, static_cast<int>(std::ceil(hI / p.o.dt - 1e-9)));
  const double dts = hI / per;
  const int stride = std::max(1, static_cast<int>(std::floor(p.o.record_dt / dts + 1e-9)));
  const double kp = p.o.gains.kp(), kd = p.o.gains.kd();
  PassiveResult R;
  R.controller = "ocp";
  R.friction = p.friction;
  R.active_joints = p.active;
  R.limits.velocity = p.max_velocity(p.active[0]);
  R.limits.acceleration = p.max_acceleration(p.active[0]);
  R.limits.torque = tmax[0] / margin;
  Series& S = R.series;
  S.n_all = n;
  Eigen::VectorXd q = p.q, dq = dq0;
  bool braked = false;
  double t = 0, t_stop_end = 0;
  std::vector<double> vT(m, 0), qT(m, 0), tstop(m, 0);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  // The active joints' commanded accelerations at (tt, qq, vv): the reference's plus PD on its
  // error (the computed torque below makes them exact on the model; PD absorbs integration drift).
  auto command = [&](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& vv, Eigen::VectorXd& aA) {
    aA = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < m; ++j) {
      const int i = p.active[j];
      double qr, vr, ar;
      if (!braked) {
        reference(std::min(tt, Ts), j, qr, vr, ar);
      } else {
        const double s = std::clamp(tt - Ts, 0.0, tstop[j]), sg = vT[j] > 0 ? 1.0 : -1.0;
        qr = qT[j] + vT[j] * s - sg * amax[j] * s * s / 2;
        vr = vT[j] - sg * amax[j] * s;
        ar = tt - Ts < tstop[j] ? -sg * amax[j] : 0.0;
      }
      aA(i) = ar + kd * (vr - vv(i)) + kp * (qr - qq(i));
    }
  };
  auto record = [&](const Eigen::VectorXd& tq) {
    const Eigen::VectorXd ddq = sim.accel(q, dq, tq, braked);  // for the locked joints' holding torques
    std::vector<double> qs(q.data(), q.data() + n), vs(dq.data(), dq.data() + n), as(ddq.data(), ddq.data() + n);
    const std::vector<double> full = chain_rnea<double>(dg, qs, vs, as);
    S.t.push_back(t);
    const int a0 = p.active[0];
    S.qa.push_back(q(a0)), S.qp.push_back(q(k)), S.dqa.push_back(dq(a0)), S.dqp.push_back(dq(k));
    S.tau.push_back(tq(a0));
    for (int i = 0; i < n; ++i) {
      S.Q.push_back(q(i)), S.dQ.push_back(dq(i));
      const bool act = std::find(p.active.begin(), p.active.end(), i) != p.active.end();
      S.Tau.push_back(act ? tq(i) : (i == k && !braked) ? -p.friction * dq(k) : full[i]);
    }
  };
  double peak_v = 0, peak_a = 0, peak_tau = 0, peak_pv = 0;
  std::string violation;
  auto check = [&](const Eigen::VectorXd& ddq, const Eigen::VectorXd& tq) {
    for (int j = 0; j < m; ++j) {
      const int i = p.active[j];
      const Joint& J = robot.joints()[i];
      peak_v = std::max(peak_v, std::abs(dq(i)) / p.max_velocity(i));
      peak_a = std::max(peak_a, std::abs(ddq(i)) / p.max_acceleration(i));
      if (tmax[j] > 0) peak_tau = std::max(peak_tau, std::abs(tq(i)) / (tmax[j] / margin));
      if (violation.empty() && !within_limits(J, q(i)))
        violation = J.name + " leaves its position limits at t = " + std::to_string(t) + " s (" + deg(q(i)) + " deg)";
    }
    peak_pv = std::max(peak_pv, std::abs(dq(k)));
  };
  const int steps = N * per;
  const double t_hold = 2.0;  // s after the last active joint stops, to show it at rest
  for (int st = 0;; ++st) {
    if (!braked && st == steps) {
      // The brake instant T: the passive joint must be at the target, at rest.
      eq = q(k) - p.target, ev = dq(k);
      if (!(std::abs(eq) <= p.o.tol_q && std::abs(ev) <= p.o.tol_v)) {
        miss = true;
        if (pass + 1 < max_pass) break;
        std::ostringstream s;
        s << "ocp: the simulated motion ends " << P.name << " at " << deg(q(k)) << " deg, rate " << ev * kDegPerRad
          << " deg/s (IPOPT's plan: " << deg(p.target) << " deg at rest after " << Ts << " s); off by more than tol";
        passive::refuse(s.str());
      }
      braked = true;
      dq(k) = 0;
      R.passive_settle_time = t;
      double vmaxb = 0;
      for (int j = 0; j < m; ++j) {
        const int i = p.active[j];
        vT[j] = dq(i), qT[j] = q(i), tstop[j] = std::abs(dq(i)) / amax[j];
        t_stop_end = std::max(t_stop_end, t + tstop[j]);
        vmaxb = std::max(vmaxb, std::abs(dq(i)));
      }
      R.active_speed_at_brake = vmaxb;
      R.brake_in_motion = vmaxb > 1e-9;
    }
    // RK4; the controller acts at every stage (a continuous computed-torque law): the torque it
    // asks for from the full model, then the full model's forward dynamics under that torque.
    auto deriv = [&](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& vv, Eigen::VectorXd& tq) {
      Eigen::VectorXd aA;
      command(tt, qq, vv, aA);
      tq = sim.torque(qq, vv, aA, braked);
      return Eigen::VectorXd(sim.accel(qq, vv, tq, braked));
    };
    Eigen::VectorXd t1, t2, t3, t4;
    const Eigen::VectorXd a1 = deriv(t, q, dq, t1);
    tau = t1;
    if (st % stride == 0 || (braked && st == steps)) record(tau);
    if (braked && t >= t_stop_end + t_hold - 1e-12) break;
    check(a1, tau);
    const Eigen::VectorXd v2 = dq + dts / 2 * a1;
    const Eigen::VectorXd a2 = deriv(t + dts / 2, q + dts / 2 * dq, v2, t2);
    const Eigen::VectorXd v3 = dq + dts / 2 * a2;
    const Eigen::VectorXd a3 = deriv(t + dts / 2, q + dts / 2 * v2, v3, t3);
    const Eigen::VectorXd v4 = dq + dts * a3;
    const Eigen::VectorXd a4 = deriv(t + dts, q + dts * v3, v4, t4);
    q += dts / 6 * (dq + 2 * v2 + 2 * v3 + v4);
    dq += dts / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (braked) dq(k) = 0;
    t = (st + 1) * dts;
    if (t > p.o.t_max + t_stop_end + t_hold + 1) break;
  }
  if (miss) {
    aim_q -= eq, aim_v -= ev;
    guesses = {{Xs, Ts}};
    continue;
  }
  if (!violation.empty()) passive::refuse("ocp: the simulated motion breaks a limit: " + violation);
  if (peak_v > 1 + 1e-6 || peak_a > 1 + 1e-6 || peak_tau > 1 + 1e-6) {
    std::ostringstream s;
    s << "ocp: the simulated motion exceeds a limit (peak speed " << peak_v << ", acceleration " << peak_a
      << ", torque " << peak_tau << " of the limits)";
    passive::refuse(s.str());
  }
  R.settled = braked;
  R.active_settle_time = t_stop_end;
  R.passive_final = S.qp.back();
  R.active_final = S.qa.back();
  R.passive_error = R.passive_final - p.target;
  R.t_end = t;
  R.q_final = q;
  R.reference_duration = Ts;
  R.peak_active_speed = peak_v * p.max_velocity(p.active[0]);
  R.peak_active_acceleration = peak_a * p.max_acceleration(p.active[0]);
  for (size_t s = 0; s < S.t.size(); ++s)
    for (int i : p.active) R.peak_torque = std::max(R.peak_torque, std::abs(S.Tau[s * n + i]));
  R.peak_passive_speed = peak_pv;
  R.solver_status = status;
  R.solver_iterations = iters;
  R.solve_seconds = solve_cpu;
  R.warm_started = warm_used;
  R.solve_seconds = cpu_seconds() - t0;
  return R;
  }
  passive::refuse("ocp: no pass of the target correction ended at the target");
}

std::unique_ptr<PassiveController> make_ocp_controller() {
  return std::make_unique<SeveralJointsController>("ocp", +[](const SeveralJointsProblem& p) { return ocp_adjust(p); });
}

}  // namespace freeswing
