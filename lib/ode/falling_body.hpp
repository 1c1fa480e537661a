#pragma once
// Verification system "falling_body" (docs/model.md §9; Petrovic-T Table 8.1): constant gravity g along
// −z, no drag. State (x, y, z, v_x, v_y, v_z). Analytic: v_z(t) = v_z0 − g t.
#include <array>
#include <cmath>
#include <limits>

#include "ode/hybrid_system.hpp"
#include "ode/single_mode.hpp"

namespace trajopt::ode {

struct FallingBodyConfig {
  double gravity_mps2 = 9.81;
  std::array<double, 6> initial_state{0, 0, 0, 0, 0, 0};
  double end_time_s = std::numeric_limits<double>::infinity();
};

class FallingBodySystem : public SingleModeSystem {
 public:
  static constexpr int N = 6;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::position, StateKind::position,
                                                        StateKind::velocity, StateKind::velocity, StateKind::velocity};
  using Mode = SingleModeSystem::Mode;

  explicit FallingBodySystem(FallingBodyConfig c = {}) : SingleModeSystem(c.end_time_s), cfg_(c) {}
  const FallingBodyConfig& config() const { return cfg_; }
  std::array<double, N> initial_state() const { return cfg_.initial_state; }

  template <class S>
  void rhs(const S& /*t*/, const S* x, S* dxdt, const Mode&) const {
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = S(0.0);
    dxdt[4] = S(0.0);
    dxdt[5] = S(-cfg_.gravity_mps2);
  }

 private:
  FallingBodyConfig cfg_;
};

static_assert(HybridSystem<FallingBodySystem>);

}  // namespace trajopt::ode
