// Path constraints of the collocation refinement (docs/formulation.md §11): a dynamic-pressure
// limit on Betts' Delta III launch, its exact Jacobian, and the re-propagated ascent within it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "collocation/ascent_refinement.hpp"
#include "collocation/derivative_check.hpp"
#include "collocation/nlp.hpp"
#include "scenario/load.hpp"

namespace trajopt::collocation {
namespace {

constexpr double q_limit_pa = 45e3;  // Betts' free-steering optimum peaks near 61 kPa

scenario::Scenario delta3_exact_with_q_limit() {
  scenario::Scenario s =
      scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/earth/delta3_betts.yaml");
  auto& e = *s.target->elements;
  for (auto* t : {&e.semi_major_axis_m, &e.eccentricity, &e.inclination_deg, &e.raan_deg, &e.arg_periapsis_deg})
    (*t)->tolerance = 0.0;
  s.target->max_dynamic_pressure_pa = q_limit_pa;
  return s;
}

std::vector<double> nominal(const scenario::Scenario& s) {
  std::vector<double> x;
  for (const auto& v : s.design->variables) x.push_back(v.value);
  return x;
}

// The path rows (altitude floor and q at every collocation point) through the dual-number
// right-hand side against central differences, with every other row of the NLP.
TEST(CollocationPath, JacobianWithPathConstraintsEqualsCentralDifferences) {
  const scenario::Scenario s = delta3_exact_with_q_limit();
  AscentRefineOptions o;
  o.initial_interval_s = 40.0;
  const AscentCollocation ac = ascent_collocation(s, nominal(s), o);
  ASSERT_TRUE(ac.problem.phases[1].path);
  EXPECT_EQ(ac.problem.phases[1].path->size(), 2);  // altitude floor, q
  const Nlp nlp(ac.problem, ac.guess);
  const JacobianCheck c = check_jacobian(nlp, nlp.start());
  EXPECT_LT(c.max_rel_error, 1e-6) << "row " << c.worst_row << " col " << c.worst_col << " exact " << c.worst_exact
                                   << " fd " << c.worst_fd;
  EXPECT_EQ(c.outside, 0);
}

// With q ≤ 45 kPa the refined ascent, flown again by DOPRI8(7), keeps q within the limit (its
// extremum located on the solution, docs/formulation.md §10) and reaches the exact orbit; it
// costs mass against Betts' published unconstrained optimum, 7529.71 kg.
TEST(CollocationPath, DynamicPressureLimitHoldsOnTheRepropagatedAscent) {
  const scenario::Scenario s = delta3_exact_with_q_limit();
  const AscentRefinement r = refine_ascent(s, nominal(s), {});
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_TRUE(r.verified) << r.verification;
  EXPECT_LE(r.propagated_path.max_dynamic_pressure_pa, q_limit_pa + s.optimiser.constraint_tolerance * 1e3);
  EXPECT_GT(r.propagated_path.max_dynamic_pressure_pa, q_limit_pa - 100.0);  // the limit is active
  EXPECT_LT(r.final_mass_kg, 7529.71 - 1.0);
  EXPECT_NEAR(r.propagated_final_mass_kg, r.final_mass_kg, 1e-6);
  for (const auto& p : r.trajectory) EXPECT_LE(p.dynamic_pressure_pa, q_limit_pa * (1 + 1e-9)) << p.t_s;
}

}  // namespace
}  // namespace trajopt::collocation
