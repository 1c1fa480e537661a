// An ascent with `atmosphere.model: none`: no density anywhere, so no dynamic pressure, no drag,
// no altitude-section events, Mach 0 (no speed of sound; SCHEMA.md "atmosphere"), and a
// dynamic-pressure limit is met by any vacuum ascent.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/ascent_problem.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";

// The baseline vehicle and parameters lifting off from the Moon (no atmosphere).
scenario::Scenario lunar(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"body.name=moon", "body.mu_m3ps2=4.9028e12", "body.radius_m=1737.4e3",
                                "body.rotation_rate_radps=2.6617e-6", "atmosphere.model=none", "launch.altitude_m=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return scenario::load_scenario(baseline, sets);
}

TEST(Vacuum, NoDynamicPressureMachOrAltitudeSectionsWithoutAtmosphere) {
  const scenario::Scenario s = lunar();
  const mission::AscentEvaluation ev = mission::evaluate_ascent(s, mission::nominal_parameters(s), -1.0, true);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  ASSERT_GT(ev.propagation.trajectory.size(), 10u);
  double max_speed = 0;
  for (const auto& r : ev.propagation.trajectory) {
    EXPECT_EQ(r.dynamic_pressure_pa, 0.0) << "t=" << r.t_s;
    EXPECT_EQ(r.mach, 0.0) << "t=" << r.t_s;
    EXPECT_EQ(r.drag_n, 0.0) << "t=" << r.t_s;
    max_speed = std::max(max_speed, r.ground_speed_mps);
  }
  EXPECT_GT(max_speed, 1000.0);  // a real ascent, not a pad sitter
  EXPECT_EQ(ev.path.max_dynamic_pressure_pa, 0.0);
  for (const auto& e : ev.propagation.events)
    EXPECT_EQ(e.event.find("altitude_section"), std::string::npos) << e.t_s << " " << e.event << " " << e.detail;
}

TEST(Vacuum, DynamicPressureLimitIsMetByAVacuumAscent) {
  // Short burns that reach the lunar apoapsis and insert (the baseline's would escape).
  const mission::AscentProblem p(lunar({"target.max_dynamic_pressure_pa=1000",
                                        "ascent_parameters.t_1={value: 15, lower: 5, upper: 100, active: true}",
                                        "ascent_parameters.t_2={value: 5, lower: 1, upper: 100, active: true}",
                                        "ascent_parameters.t_c1={value: 100, lower: 1, upper: 800, active: true}"}));
  ASSERT_TRUE(p.has_q_limit());
  const std::vector<double> x = p.nominal_point();
  const mission::AscentEvaluation ev = p.ascent(x.data(), true);
  const optimise::Evaluation e = p.evaluation_of(x.data(), ev);
  ASSERT_TRUE(ev.reached_insertion) << ev.failure;
  ASSERT_EQ(e.ineq.size(), 6u);
  EXPECT_DOUBLE_EQ(e.ineq[5], -1.0);  // (0 − 1000 Pa) / 1 kPa
}

}  // namespace
}  // namespace trajopt
