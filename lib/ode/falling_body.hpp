#pragma once
// Verification system "falling_body" (SPEC §7; seed-000 Table 8.1): constant gravity g along
// −z, no drag. State (x, y, z, v_x, v_y, v_z). Analytic: v_z(t) = v_z0 − g t.
#include <array>
#include <cmath>
#include <limits>

#include "ode/hybrid_system.hpp"

namespace trajopt::ode {

struct FallingBodyConfig {
  double gravity_mps2 = 9.81;
  std::array<double, 6> initial_state{0, 0, 0, 0, 0, 0};
  double end_time_s = std::numeric_limits<double>::infinity();
};

class FallingBodySystem {
 public:
  static constexpr int N = 6;
  static constexpr int max_switches = 0;
  static constexpr std::array<StateKind, N> state_kinds{StateKind::position, StateKind::position, StateKind::position,
                                                        StateKind::velocity, StateKind::velocity, StateKind::velocity};
  struct Mode {};

  explicit FallingBodySystem(FallingBodyConfig c = {}) : cfg_(c) {}
  const FallingBodyConfig& config() const { return cfg_; }
  std::array<double, N> initial_state() const { return cfg_.initial_state; }

  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S& /*t*/, const S* x, S* dxdt, const Mode&) const {
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = S(0.0);
    dxdt[4] = S(0.0);
    dxdt[5] = S(-cfg_.gravity_mps2);
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double t, const Mode&) const { return t < cfg_.end_time_s ? cfg_.end_time_s : never; }
  EventAction on_time_event(double, double*, Mode&) const { return {true, true, "end", "end time"}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {false, false, "", ""}; }

 private:
  FallingBodyConfig cfg_;
};

static_assert(HybridSystem<FallingBodySystem>);

}  // namespace trajopt::ode
