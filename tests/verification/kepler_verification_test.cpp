// `kepler` (docs/model.md §9) from the real scenario files: after one and 100 periods the propagated state
// matches the analytic Kepler solution, and the orbital energy is conserved.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

struct KeplerOutcome {
  double position_rel_error, velocity_rel_error, energy_rel_error;
};

KeplerOutcome run(const std::string& file, const std::vector<std::string>& sets) {
  const auto s = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + file, sets);
  const ode::TwoBodySystem sys(mission::two_body_config(s));
  const auto x0 = mission::to_state<6>(sys.initial_state());
  const auto rep = mission::run_propagation(sys, s.integrator, 0.0, x0, s.propagation.end_time_s, 0.0, false);
  EXPECT_TRUE(rep.success()) << rep.message;
  EXPECT_DOUBLE_EQ(rep.final_time_s, s.propagation.end_time_s);
  const auto exact = sys.analytic_state(rep.final_time_s);
  const Vec3<double> r{rep.final_x[0], rep.final_x[1], rep.final_x[2]};
  const Vec3<double> v{rep.final_x[3], rep.final_x[4], rep.final_x[5]};
  const double mu = s.body.mu_m3ps2;
  auto energy = [mu](const Vec3<double>& rr, const Vec3<double>& vv) { return 0.5 * squared_norm(vv) - mu / norm(rr); };
  const Vec3<double> r0{x0[0], x0[1], x0[2]}, v0{x0[3], x0[4], x0[5]};
  return {norm(r - exact.r) / norm(exact.r), norm(v - exact.v) / norm(exact.v),
          std::abs(energy(r, v) - energy(r0, v0)) / std::abs(energy(r0, v0))};
}

TEST(KeplerScenario, OnePeriodRkf78) {
  const auto o = run("kepler.yaml", {});
  EXPECT_LT(o.position_rel_error, 1e-10);
  EXPECT_LT(o.energy_rel_error, 1e-11);
}

TEST(KeplerScenario, HundredPeriodsRkf78At1e13) {
  // Position error < 1e-6 relative after 100 periods with RKF7(8) at 1e-13.
  const auto o = run("kepler_100.yaml", {"integrator.method=rkf78", "integrator.tolerance=1e-13"});
  std::printf("  kepler 100 periods RKF7(8) 1e-13: position %.3e, velocity %.3e, energy %.3e (relative)\n",
              o.position_rel_error, o.velocity_rel_error, o.energy_rel_error);
  EXPECT_LT(o.position_rel_error, 1e-6);
  EXPECT_LT(o.energy_rel_error, 1e-9);
}

TEST(KeplerScenario, HundredPeriodsDopri87At1e13) {
  const auto o = run("kepler_100.yaml", {"integrator.method=dopri87", "integrator.tolerance=1e-13"});
  EXPECT_LT(o.position_rel_error, 1e-6);
  EXPECT_LT(o.energy_rel_error, 1e-9);
}

}  // namespace
}  // namespace trajopt
