#pragma once
// What the propagation driver (integrators/propagate.hpp) shares with its event location
// (integrators/event_location.hpp, rk/event_predictor.hpp): the current point with the
// switching functions of its mode, and the scratch buffers of one step.
#include <Eigen/Core>
#include <array>

#include "ode/hybrid_system.hpp"

namespace trajopt::integrators::detail {

template <ode::HybridSystem Sys>
struct SwitchArrays {
  static constexpr int MS = Sys::max_switches > 0 ? Sys::max_switches : 1;
  using G = std::array<double, MS>;   // one value per switching function
  using Signs = std::array<int, MS>;  // one sign (−1, 0, +1) per switching function
};

// The point the propagation has reached (the start of the next step) and its mode's switches.
template <ode::HybridSystem Sys>
struct PropagationPoint {
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  using G = typename SwitchArrays<Sys>::G;

  explicit PropagationPoint(const Sys& s) : sys(s) {}

  // g_i(tau, y) in the current mode, i < nsw.
  void eval_g(double tau, const State& y, G& g) const {
    if (nsw > 0) sys.switching(tau, y.data(), mode, g.data());
  }

  const Sys& sys;
  double t = 0.0;
  State x = State::Zero();
  Mode mode{};
  int nsw = 0;                              // switching functions of `mode`
  G g0{};                                   // their values at (t, x)
  typename SwitchArrays<Sys>::Signs s0{};   // pre-crossing reference signs; 0 = not yet known
  double t_te = ode::never;                 // next time event, strictly after t
};

// Scratch of one step: the step end, the state-event candidates and their refinement.
template <ode::HybridSystem Sys>
struct StepWorkspace {
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using G = typename SwitchArrays<Sys>::G;
  State x_new = State::Zero();  // end of the step just taken
  State xs = State::Zero();     // samples and dense-output trials
  State xr = State::Zero();     // state_at() trials
  State xe = State::Zero();     // post-crossing state of the located event
  State xj = State::Zero();     // ... of another switch's crossing, compared with it
  G g1{};                       // g at the step end
  G gr{};                       // g at a trial point
  G ge{};                       // g at the located event
  G ga{}, ta{};                 // per switch: left bracket end (value, time)
  G td{};                       // per switch: root on the dense output
  std::array<bool, SwitchArrays<Sys>::MS> crossed{};  // per switch: changed sign in the step
};

}  // namespace trajopt::integrators::detail
