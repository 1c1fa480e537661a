// The collocation refinement on Betts' Delta III launch (scenarios/earth/delta3_betts.yaml;
// Betts 2010, Example 6.15): the exact sparse Jacobian of the real problem against central
// differences, and the refined free-steering optimum against the published one.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "collocation/ascent_refinement.hpp"
#include "collocation/derivative_check.hpp"
#include "collocation/nlp.hpp"
#include "mission/program_optimisation.hpp"
#include "scenario/load.hpp"

namespace trajopt::collocation {
namespace {

scenario::Scenario delta3() {
  return scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/earth/delta3_betts.yaml");
}

std::vector<double> nominal(const scenario::Scenario& s) {
  std::vector<double> x;
  for (const auto& v : s.design->variables) x.push_back(v.value);
  return x;
}

// Phases between the model's time events: 0–2 s (the scenario's vertical rise, steered freely
// here), 2–75.2, 75.2–150.4, 150.4–261 s (jettisons and staging between them), 261 s–cutoff.
TEST(CollocationDelta3, PhasesAndJumpsFollowTheVehicle) {
  const scenario::Scenario s = delta3();
  const AscentCollocation ac = ascent_collocation(s, nominal(s), {});
  const auto& t = ac.problem.times;
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t[1].value, 2.0);
  EXPECT_DOUBLE_EQ(t[2].value, 75.2);
  EXPECT_DOUBLE_EQ(t[3].value, 150.4);
  EXPECT_DOUBLE_EQ(t[4].value, 261.0);
  EXPECT_TRUE(t[5].free);
  EXPECT_DOUBLE_EQ(t[5].lower, 261.0 + 500.0);
  EXPECT_DOUBLE_EQ(t[5].upper, 261.0 + 700.0);
  // mass jumps: 6 casings, 3 casings, stage-1 dry mass (the solids burn out exactly)
  ASSERT_EQ(ac.problem.jumps.size(), 4u);
  EXPECT_DOUBLE_EQ(ac.problem.jumps[0][6], 0.0);
  EXPECT_NEAR(ac.problem.jumps[1][6], -6 * 2280.0, 1e-6);
  EXPECT_NEAR(ac.problem.jumps[2][6], -3 * 2280.0, 1e-6);
  EXPECT_NEAR(ac.problem.jumps[3][6], -8830.0, 1e-6);
  for (const auto& j : ac.problem.jumps)
    for (int i = 0; i < 6; ++i) EXPECT_EQ(j[i], 0.0);
  EXPECT_DOUBLE_EQ(ac.problem.initial_state[6], 301454.0);
}

// Every entry of the NLP Jacobian (defects through the ascent right-hand side over dual numbers,
// linkage, the free cutoff, the five element targets) against central differences at the guess.
TEST(CollocationDelta3, JacobianEqualsCentralDifferences) {
  const scenario::Scenario s = delta3();
  AscentRefineOptions o;
  o.initial_interval_s = 40.0;  // a small mesh: the check costs two evaluations per variable
  const AscentCollocation ac = ascent_collocation(s, nominal(s), o);
  const Nlp nlp(ac.problem, ac.guess);
  const JacobianCheck c = check_jacobian(nlp, nlp.start());
  EXPECT_GT(c.entries, 10000);
  EXPECT_LT(c.max_rel_error, 1e-6) << "row " << c.worst_row << " col " << c.worst_col << " exact " << c.worst_exact
                                   << " fd " << c.worst_fd;
  EXPECT_EQ(c.outside, 0);
}

// Betts' problem has exact targets: with every tolerance 0 the refinement, started from the
// scenario's plain guess (no search), must find his published free-steering optimum,
// m(t_f) = 7529.71 kg at t_f = 924.14 s, and the refined steering flown by DOPRI8(7) must reach
// the orbit (within 10⁻³ of each element's unit: 1 m in a).
TEST(CollocationDelta3, ExactTargetsGiveBettsOptimum) {
  scenario::Scenario s = delta3();
  auto& e = *s.target->elements;
  for (auto* t : {&e.semi_major_axis_m, &e.eccentricity, &e.inclination_deg, &e.raan_deg, &e.arg_periapsis_deg})
    (*t)->tolerance = 0.0;
  const AscentRefinement r = refine_ascent(s, nominal(s), {});
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_NEAR(r.final_mass_kg, 7529.71, 0.02);
  EXPECT_NEAR(r.final_time_s, 924.14, 0.01);
  EXPECT_TRUE(r.verified) << r.verification;
  EXPECT_NEAR(r.propagated_final_mass_kg, r.final_mass_kg, 1e-6);
  EXPECT_LT(r.log.back().max_error, 1e-8);
}

// With the scenario's tolerances, from the search's best point: at least the parametrised
// optimum (7522.36 kg), above Betts' exact-target value by what the tolerances allow, and the
// re-propagated steering within them.
TEST(CollocationDelta3, RefiningTheSearchOptimumGainsOverTheParametrisation) {
  const scenario::Scenario s = delta3();
  mission::OptimisationControl control;
  control.threads = 1;
  control.record_best_trajectory = false;
  const mission::ProgramOptimisationResult best = mission::optimise_program(s, control);
  ASSERT_TRUE(best.assessment.feasible);
  const AscentRefinement r = refine_ascent(s, best.search.x, {});
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_GE(r.final_mass_kg, 7522.36);
  EXPECT_GE(r.final_mass_kg, 7529.71);
  EXPECT_LT(r.final_mass_kg, 7529.71 + 1.0);
  EXPECT_TRUE(r.verified) << r.verification;
  for (const auto& m : r.elements) EXPECT_LE(std::abs(m.collocation - m.target), m.tolerance * (1 + 1e-6)) << m.name;
}

}  // namespace
}  // namespace trajopt::collocation
