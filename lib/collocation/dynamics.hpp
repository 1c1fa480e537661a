#pragma once
// The right-hand side of one collocation phase, ẋ = f(t, x, u), with its exact Jacobian
// (docs/formulation.md §11). Implementations evaluate a scalar-generic model once over dual
// numbers: the Jacobian is the derivative of the same code that gives f.
#include <array>

#include "core/dual.hpp"

namespace trajopt::collocation {

class PhaseDynamics {
 public:
  virtual ~PhaseDynamics() = default;
  virtual int states() const = 0;
  virtual int controls() const = 0;
  // f (states() values) and, when jac is not null, ∂f/∂(x, u, t) row-major: states() rows of
  // states() + controls() + 1 columns (the states, the controls, then time).
  virtual void evaluate(double t, const double* x, const double* u, double* f, double* jac) const = 0;
};

// f and its Jacobian from one evaluation of rhs(t, x, u, f), a callable generic over its scalar
// (double, or Dual with NX + NU + 1 directions: x, u, t); f has NF components (the states', or
// those of a constraint function).
template <int NX, int NU, class Rhs, int NF = NX>
void evaluate_with_duals(const Rhs& rhs, double t, const double* x, const double* u, double* f, double* jac) {
  if (jac == nullptr) {
    rhs(t, x, u, f);
    return;
  }
  constexpr int P = NX + NU + 1;
  using D = Dual<P>;
  std::array<D, NX> xd;
  std::array<D, NU> ud;
  std::array<D, NF> fd;
  for (int i = 0; i < NX; ++i) xd[i] = D::variable(x[i], i);
  for (int i = 0; i < NU; ++i) ud[i] = D::variable(u[i], NX + i);
  const D td = D::variable(t, NX + NU);
  rhs(td, xd.data(), ud.data(), fd.data());
  for (int i = 0; i < NF; ++i) {
    f[i] = fd[i].v;
    for (int k = 0; k < P; ++k) jac[i * P + k] = fd[i].d[k];
  }
}

}  // namespace trajopt::collocation
