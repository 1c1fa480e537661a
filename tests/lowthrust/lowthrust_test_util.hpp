#pragma once
// Runs a lowthrust scenario file through the same path as `trajopt propagate`
// (load_scenario → visit_system → run_propagation) and returns the final Cartesian state.
#include <string>
#include <vector>

#include "core/elements.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "scenario/load.hpp"

namespace trajopt::lowthrust_testing {

inline std::string scenario_path(const std::string& name) {
  return std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + name + ".yaml";
}

struct Final {
  double t = 0;
  Vec3<double> r, v;
  double mass = 0;
  integrators::IntegratorCounters counters;
  bool ok = false;
  std::string message;
};

inline Final run_final(const std::string& name, const std::vector<std::string>& sets) {
  const scenario::Scenario sc = scenario::load_scenario(scenario_path(name), sets);
  Final f;
  mission::visit_system(sc, [&](const auto& sys, const auto& x0, double t_end) {
    const auto rep = mission::run_propagation(sys, sc.integrator, 0.0, x0, t_end, 0.0, false);
    const auto& s = rep.final_state;
    f.t = rep.final_time_s;
    f.r = {s.x_m, s.y_m, s.z_m};
    f.v = {s.vx_mps, s.vy_mps, s.vz_mps};
    f.mass = s.mass_kg;
    f.counters = rep.counters;
    f.ok = rep.success();
    f.message = rep.message;
  });
  return f;
}

}  // namespace trajopt::lowthrust_testing
