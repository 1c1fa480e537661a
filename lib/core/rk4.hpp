#pragma once
// One classical fourth-order Runge–Kutta step, written out (Hairer I §II.1), on any vector type
// with size(), operator[] and data() (Eigen vectors, std::array): the one RK4 step of the
// integrators' single steps (integrators/rk/classical_rk4.hpp) and of the path-extremum re-flight
// (ode/path_extrema.hpp).

namespace trajopt::core {

// out = x + h/6·(k1 + 2k2 + 2k3 + k4) from (t, x) with k1 = f(t, x) given: three calls
// rhs(t, const double* x, double* dx), into k2, k3, k4 (y is scratch). out may be x.
template <class Rhs, class V>
void classical_rk4_step(const Rhs& rhs, double t, const V& x, double h, const V& k1, V& k2, V& k3, V& k4, V& y, V& out) {
  const auto n = x.size();
  for (decltype(x.size()) i = 0; i < n; ++i) y[i] = x[i] + (0.5 * h) * k1[i];
  rhs(t + 0.5 * h, y.data(), k2.data());
  for (decltype(x.size()) i = 0; i < n; ++i) y[i] = x[i] + (0.5 * h) * k2[i];
  rhs(t + 0.5 * h, y.data(), k3.data());
  for (decltype(x.size()) i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
  rhs(t + h, y.data(), k4.data());
  for (decltype(x.size()) i = 0; i < n; ++i) out[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

}  // namespace trajopt::core
