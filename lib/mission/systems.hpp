#pragma once
// Scenario kind → the system that is propagated. visit_system(s, f) builds the system of a
// scenario whose propagation is fixed by the file alone (falling_body, kepler, lowthrust,
// explicit-mode ascent) and calls f(system, initial_state, end_time_s). Parameter-mode ascents depend on the
// parameter vector and go through ascent_evaluation.hpp instead.
#include <Eigen/Core>
#include <array>
#include <stdexcept>

#include "mission/ascent_from_scenario.hpp"
#include "mission/lowthrust_from_scenario.hpp"
#include "mission/simple_systems.hpp"
#include "ode/ascent.hpp"
#include "ode/lowthrust.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

template <int N>
Eigen::Matrix<double, N, 1> to_state(const std::array<double, N>& a) {
  Eigen::Matrix<double, N, 1> x;
  for (int i = 0; i < N; ++i) x[i] = a[static_cast<std::size_t>(i)];
  return x;
}

template <class F>
decltype(auto) visit_system(const scenario::Scenario& s, F&& f) {
  switch (s.kind) {
    case scenario::Kind::falling_body: {
      const auto sys = falling_body_system(s);
      return f(sys, to_state<ode::FallingBodySystem::N>(sys.initial_state()), s.propagation.end_time_s);
    }
    case scenario::Kind::kepler: {
      const ode::TwoBodySystem sys(two_body_config(s));
      return f(sys, to_state<ode::TwoBodySystem::N>(sys.initial_state()), s.propagation.end_time_s);
    }
    case scenario::Kind::lowthrust: {
      // USM7: the initial conversion throws usm::UsmSingularity (an std::invalid_argument) for a
      // pure retrograde orbit.
      if (s.propagation.lowthrust.state == scenario::StateRepresentation::usm7) {
        const ode::LowThrustUsmSystem sys(lowthrust_config(s));
        return f(sys, to_state<ode::LowThrustUsmSystem::N>(sys.initial_state()), s.propagation.end_time_s);
      }
      const ode::LowThrustCartesianSystem sys(lowthrust_config(s));
      return f(sys, to_state<ode::LowThrustCartesianSystem::N>(sys.initial_state()), s.propagation.end_time_s);
    }
    case scenario::Kind::ascent:
    default: {
      if (s.parameter_mode()) throw std::invalid_argument("visit_system: parameter-mode ascent");
      const ode::AscentSystem sys(ascent_config_explicit(s));
      return f(sys, to_state<ode::AscentSystem::N>(sys.initial_state()), sys.config().end.end_time_s);
    }
  }
}

}  // namespace trajopt::mission
