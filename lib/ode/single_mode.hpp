#pragma once
// The HybridSystem members of a system that is one smooth piece ending at a fixed time: no
// switching functions, one terminal time event. Systems derive from it and add N, state_kinds
// and rhs (falling body, two-body).
#include "ode/hybrid_system.hpp"

namespace trajopt::ode {

class SingleModeSystem {
 public:
  static constexpr int max_switches = 0;
  struct Mode {};

  explicit SingleModeSystem(double end_time_s) : end_time_s_(end_time_s) {}

  Mode initial_mode(double, const double*) const { return {}; }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double t, const Mode&) const { return t < end_time_s_ ? end_time_s_ : never; }
  EventAction on_time_event(double, double*, Mode&) const { return {true, true, "end", "end time"}; }
  EventAction on_switch(int, int, double, double*, Mode&) const { return {false, false, "", ""}; }

 private:
  double end_time_s_;
};

}  // namespace trajopt::ode
