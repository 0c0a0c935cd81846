#pragma once
// Classical fixed-step Runge–Kutta 4. Vec is a fixed-size (or fixed-max-size) Eigen vector so a
// step allocates nothing; f(x) returns ẋ (inputs are held over the step: zero-order hold).
namespace freeswing {

template <class Vec, class F>
inline void rk4_step(Vec& x, double dt, F&& f) {
  const Vec k1 = f(x);
  Vec y = x + (0.5 * dt) * k1;
  const Vec k2 = f(y);
  y = x + (0.5 * dt) * k2;
  const Vec k3 = f(y);
  y = x + dt * k3;
  const Vec k4 = f(y);
  x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace freeswing
