#pragma once
// One collocation phase of the ascent: the templated right-hand side of ode/ascent.hpp (the
// model the integrators fly) in a fixed mode, its guidance phase flown with the `angles` law
// whose elevation θ and azimuth ψ [rad] (docs/model.md §7) are the two controls, passed to
// AscentSystem::rhs as ode::AscentPhaseValues — as doubles, or as dual numbers for the exact
// Jacobian. No physics is written here.
#include <memory>
#include <type_traits>

#include "collocation/dynamics.hpp"
#include "ode/ascent.hpp"

namespace trajopt::collocation {

class AscentPhaseDynamics final : public PhaseDynamics {
 public:
  // sys: a configuration whose phases all use the `angles` law; mode: this phase's.
  AscentPhaseDynamics(std::shared_ptr<const ode::AscentSystem> sys, const ode::AscentMode& mode)
      : sys_(std::move(sys)), mode_(mode) {
    const auto& ph = sys_->config().phases[static_cast<std::size_t>(mode_.phase)];
    thrust_n_ = ph.thrust_n ? *ph.thrust_n : 0.0;
  }
  int states() const override { return ode::AscentSystem::N; }
  int controls() const override { return 2; }
  void evaluate(double t, const double* x, const double* u, double* f, double* jac) const override {
    evaluate_with_duals<ode::AscentSystem::N, 2>(
        [this](const auto& tt, const auto* xx, const auto* uu, auto* ff) {
          using S = std::decay_t<decltype(tt)>;
          const ode::AscentPhaseValues<S> pv{S(thrust_n_), uu[0], uu[1]};
          sys_->rhs(tt, xx, ff, mode_, &pv);
        },
        t, x, u, f, jac);
  }
  const ode::AscentMode& mode() const { return mode_; }
  const ode::AscentSystem& system() const { return *sys_; }

 private:
  std::shared_ptr<const ode::AscentSystem> sys_;
  ode::AscentMode mode_;
  double thrust_n_ = 0;
};

}  // namespace trajopt::collocation
