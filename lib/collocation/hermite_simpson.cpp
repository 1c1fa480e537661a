#include "collocation/hermite_simpson.hpp"

#include <algorithm>
#include <cmath>

namespace trajopt::collocation {

void interval_defects(int n, double h, const double* xa, const double* xm, const double* xb, const double* fa,
                      const double* fm, const double* fb, double* out) {
  for (int i = 0; i < n; ++i) {
    out[i] = xm[i] - 0.5 * (xa[i] + xb[i]) - h / 8.0 * (fa[i] - fb[i]);
    out[n + i] = xb[i] - xa[i] - h / 6.0 * (fa[i] + 4.0 * fm[i] + fb[i]);
  }
}

void interval_jacobian(int n, int nu, double tau_a, double tau_b, double duration, const PointEvaluation& a,
                       const PointEvaluation& m, const PointEvaluation& b, double* out) {
  const int p = n + nu;          // variables per point
  const int cols = 3 * p + 2;    // + t_start, t_end
  const int jc = n + nu + 1;     // columns of a point Jacobian (x, u, t)
  const double dtau = tau_b - tau_a, h = dtau * duration;
  const double tau_m = 0.5 * (tau_a + tau_b);
  std::fill(out, out + 2 * n * cols, 0.0);
  // Point q ∈ {a, m, b} at column offset q·p; its time derivative ∂t/∂t_start = 1 − τ, ∂t/∂t_end = τ.
  const PointEvaluation* pts[3] = {&a, &m, &b};
  const double taus[3] = {tau_a, tau_m, tau_b};
  const double hermite_w[3] = {-h / 8.0, 0.0, h / 8.0};      // coefficient of f in the Hermite row
  const double simpson_w[3] = {-h / 6.0, -4.0 * h / 6.0, -h / 6.0};
  for (int i = 0; i < n; ++i) {
    double* hr = out + i * cols;
    double* sr = out + (n + i) * cols;
    // the linear terms in the states
    hr[0 * p + i] += -0.5;
    hr[1 * p + i] += 1.0;
    hr[2 * p + i] += -0.5;
    sr[0 * p + i] += -1.0;
    sr[2 * p + i] += 1.0;
    for (int q = 0; q < 3; ++q) {
      const double* J = pts[q]->jac.data() + i * jc;
      for (int c = 0; c < p; ++c) {
        hr[q * p + c] += hermite_w[q] * J[c];
        sr[q * p + c] += simpson_w[q] * J[c];
      }
      const double ft = J[p];  // ∂f_i/∂t
      hr[3 * p] += hermite_w[q] * ft * (1.0 - taus[q]);
      hr[3 * p + 1] += hermite_w[q] * ft * taus[q];
      sr[3 * p] += simpson_w[q] * ft * (1.0 - taus[q]);
      sr[3 * p + 1] += simpson_w[q] * ft * taus[q];
    }
    // h = dτ (t_end − t_start) in front of the f terms
    const double hf = -(a.f[i] - b.f[i]) / 8.0 * dtau;
    const double sf = -(a.f[i] + 4.0 * m.f[i] + b.f[i]) / 6.0 * dtau;
    hr[3 * p] -= hf;
    hr[3 * p + 1] += hf;
    sr[3 * p] -= sf;
    sr[3 * p + 1] += sf;
  }
}

void hermite_state(int n, double s, double h, const double* xa, const double* fa, const double* xb, const double* fb,
                   double* x, double* xdot) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  for (int i = 0; i < n; ++i) {
    x[i] = h00 * xa[i] + h10 * h * fa[i] + h01 * xb[i] + h11 * h * fb[i];
    xdot[i] = (d00 * xa[i] + d01 * xb[i]) / h + d10 * fa[i] + d11 * fb[i];
  }
}

void quadratic_control(int nu, double s, const double* ua, const double* um, const double* ub, double* u) {
  const double l0 = 2 * (s - 0.5) * (s - 1), lm = -4 * s * (s - 1), l1 = 2 * s * (s - 0.5);
  for (int i = 0; i < nu; ++i) u[i] = l0 * ua[i] + lm * um[i] + l1 * ub[i];
}

double interval_error(const PhaseDynamics& dyn, double t_a, double h, const double* xa, const double* ua,
                      const double* xm, const double* um, const double* xb, const double* ub, const double* fa,
                      const double* fb, const std::vector<double>& weight) {
  (void)xm;
  const int n = dyn.states(), nu = dyn.controls();
  std::vector<double> x(n), xdot(n), u(nu), f(n), sum(n, 0.0);
  for (double s : {0.25, 0.75}) {
    hermite_state(n, s, h, xa, fa, xb, fb, x.data(), xdot.data());
    quadratic_control(nu, s, ua, um, ub, u.data());
    dyn.evaluate(t_a + s * h, x.data(), u.data(), f.data(), nullptr);
    for (int i = 0; i < n; ++i) sum[i] += std::abs(xdot[i] - f[i]);
  }
  double e = 0;
  for (int i = 0; i < n; ++i) e = std::max(e, h / 3.0 * sum[i] / (1.0 + weight[static_cast<std::size_t>(i)]));
  return e;
}

}  // namespace trajopt::collocation
