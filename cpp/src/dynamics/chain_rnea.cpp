// The data of the templated Newton-Euler (chain_rnea.hpp) from the robot's canonical form.
#include "freeswing/dynamics/chain_rnea.hpp"

namespace freeswing {

ChainRneaData chain_rnea_data(const Robot& robot, const Eigen::Vector3d& gravity) {
  ChainRneaData d;
  const int n = robot.n();
  d.gravity = gravity;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d& P = i == 0 ? robot.base() : robot.after(i - 1);
    d.R.push_back(P.linear());
    d.p.push_back(P.translation());
    const LinkInertia& L = robot.links()[i];
    const Eigen::Isometry3d& E = robot.body(i);  // body frame in the frame after Rz(q_i)
    d.mass.push_back(L.mass);
    d.com.push_back(E * L.com);
    d.inertia.push_back(E.linear() * L.inertia * E.linear().transpose());
  }
  return d;
}

}  // namespace freeswing
