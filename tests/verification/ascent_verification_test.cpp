// SPEC §7 verification cases V1 (mav_open_loop) and V2 (mav_two_stage_gravity_turn), loaded from
// the real scenario files and propagated through the same mission layer as `trajopt propagate`:
//   * every adaptive method agrees with every other at tolerance 1e-12 (< 1 m, < 1 mm/s);
//   * RK4 converges at 4th order as the step halves (error ratio ≈ 16 against DOPRI8(7) 1e-13);
//   * Boost.odeint's runge_kutta_fehlberg78 — an independent integrator that knows nothing of
//     our events: it selects the model sections from the state at every RHS call and simply
//     steps across the kinks under its own error control — lands on the same final state;
//   * the mass follows the rocket equation exactly (constant thrust, known burn times).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include "support/boost_odeint.hpp"
#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

using State = Eigen::Matrix<double, 7, 1>;

scenario::Scenario load(const std::string& name, std::vector<std::string> sets = {}) {
  return scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + name + ".yaml", sets);
}

struct Final {
  State x;
  mission::PropagationReport rep;
};

Final propagate(const scenario::Scenario& s) {
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const State x0 = mission::to_state<7>(sys.initial_state());
  Final f;
  f.rep = mission::run_propagation(sys, s.integrator, 0.0, x0, sys.config().end.end_time_s, 0.0, false);
  EXPECT_TRUE(f.rep.success()) << f.rep.message;
  for (int i = 0; i < 7; ++i) f.x[i] = f.rep.final_x[static_cast<std::size_t>(i)];
  return f;
}

double position_diff(const State& a, const State& b) { return (a.head<3>() - b.head<3>()).norm(); }
double velocity_diff(const State& a, const State& b) { return (a.segment<3>(3) - b.segment<3>(3)).norm(); }

class AscentCase : public ::testing::TestWithParam<std::string> {};

TEST_P(AscentCase, AdaptiveMethodsAgreeAtTightTolerance) {
  const std::vector<std::string> methods{"rkf45", "rkf78", "dopri87"};
  std::vector<State> finals;
  for (const auto& m : methods) {
    const auto s = load(GetParam(), {"integrator.method=" + m, "integrator.tolerance=1e-12"});
    finals.push_back(propagate(s).x);
  }
  for (std::size_t i = 0; i < finals.size(); ++i)
    for (std::size_t j = i + 1; j < finals.size(); ++j) {
      EXPECT_LT(position_diff(finals[i], finals[j]), 1.0) << methods[i] << " vs " << methods[j];
      EXPECT_LT(velocity_diff(finals[i], finals[j]), 1e-3) << methods[i] << " vs " << methods[j];
      EXPECT_NEAR(finals[i][6], finals[j][6], 1e-9);
    }
}

TEST_P(AscentCase, Rk4ConvergesAtFourthOrder) {
  const State ref = propagate(load(GetParam(), {"integrator.method=dopri87", "integrator.tolerance=1e-13"})).x;
  std::vector<double> err;
  for (const char* h : {"3.2", "1.6", "0.8", "0.4"})
    err.push_back(position_diff(propagate(load(GetParam(), {"integrator.method=rk4", std::string("integrator.step_s=") + h})).x, ref));
  std::printf("  %s RK4 position error vs DOPRI8(7)@1e-13, h = 3.2/1.6/0.8/0.4 s: %.3e %.3e %.3e %.3e m\n",
              GetParam().c_str(), err[0], err[1], err[2], err[3]);
  // Halving h divides a 4th-order global error by 16; allow the pre-asymptotic spread.
  for (std::size_t k = 0; k + 1 < err.size(); ++k) {
    const double ratio = err[k] / err[k + 1];
    EXPECT_GT(ratio, 12.0) << "h step " << k << " errors " << err[k] << " " << err[k + 1];
    EXPECT_LT(ratio, 20.0) << "h step " << k << " errors " << err[k] << " " << err[k + 1];
  }
}

TEST_P(AscentCase, IndependentOdeintRkf78AgreesWithoutEventHandling) {
  const auto s = load(GetParam(), {"integrator.method=dopri87", "integrator.tolerance=1e-13"});
  const State ref = propagate(s).x;
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  using Arr = std::array<double, 7>;
  namespace oi = boost::numeric::odeint;
  // odeint integrates each interval between the scenario's scheduled instants (burn start/end,
  // phase starts, guidance nodes, staging — inputs, not located by us). Within an interval the
  // schedule-dependent part of the model is that of the interval; the state-dependent sections
  // (altitude, Mach) are chosen from the state at every call, and odeint's own error control
  // steps across those kinks, as a hand-rolled script would.
  std::vector<double> cuts = sys.time_events();
  cuts.push_back(sys.config().end.end_time_s);
  std::sort(cuts.begin(), cuts.end());
  Arr x = sys.initial_state();
  double t = 0.0;
  for (double tc : cuts) {
    if (!(tc > t) || tc > sys.config().end.end_time_s) continue;
    const double t_mid = 0.5 * (t + tc);
    auto rhs = [&](const Arr& xs, Arr& dx, double ts) {
      auto mode = sys.initial_mode(t_mid, xs.data());
      const auto here = sys.initial_mode(ts, xs.data());
      mode.atmosphere_section = here.atmosphere_section;
      mode.cd_segment = here.cd_segment;
      sys.rhs(ts, xs.data(), dx.data(), mode);
    };
    oi::integrate_adaptive(oi::make_controlled<oi::runge_kutta_fehlberg78<Arr>>(1e-12, 1e-12), rhs, x, t, tc,
                           1e-3);
    t = tc;
    for (const auto& sep : sys.config().separations)
      if (sep.time_s == tc) x[6] -= sys.config().stages[static_cast<std::size_t>(sep.stage)].inert_mass_kg;
  }
  State xo;
  for (int i = 0; i < 7; ++i) xo[i] = x[static_cast<std::size_t>(i)];
  EXPECT_LT(position_diff(xo, ref), 1.0);
  EXPECT_LT(velocity_diff(xo, ref), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Spec7, AscentCase, ::testing::Values("mav_open_loop", "mav_two_stage_gravity_turn"));

double mass_flow(double thrust, double isp) { return thrust / (constants::g0 * isp); }

TEST(MavOpenLoop, MassFollowsTheRocketEquation) {
  const State x = propagate(load("mav_open_loop")).x;
  EXPECT_NEAR(x[6], 227.0 - 60.0 * mass_flow(5300.0, 328.6), 1e-9);
}

TEST(MavTwoStage, MassFollowsTheRocketEquationAndStaging) {
  const State x = propagate(load("mav_two_stage_gravity_turn")).x;
  EXPECT_NEAR(x[6], 227.0 - 70.0 * mass_flow(5300.0, 328.6) - 25.0 - 50.0 * mass_flow(2700.0, 328.6), 1e-9);
}

TEST(MavTwoStage, EndsInAClosedOrbitHavingStayedBelow320Km) {
  const auto f = propagate(load("mav_two_stage_gravity_turn"));
  const Vec3<double> r{f.x[0], f.x[1], f.x[2]}, v{f.x[3], f.x[4], f.x[5]};
  const double mu = constants::mars::mu;
  EXPECT_LT(0.5 * squared_norm(v) - mu / norm(r), 0.0);  // bound
  const double a = 1.0 / (2.0 / norm(r) - squared_norm(v) / mu);
  const double e = std::sqrt(1.0 - squared_norm(cross(r, v)) / (mu * a));
  EXPECT_GT(a * (1.0 - e) - constants::mars::reference_radius, 0.0);  // periapsis above ground
  for (const auto& ev : f.rep.events) EXPECT_EQ(ev.detail.find("h=320"), std::string::npos) << ev.detail;
}

}  // namespace
}  // namespace trajopt
