// Stage sizing (scenarios/mav_sizing.yaml, docs/formulation.md "Stage sizing"): with inert masses
// that grow with the propellant a stage loads, the optimum stage-1 burn time is interior — the
// optimiser with t_1 free ends strictly inside its bounds, and lower than the optimisations with
// t_1 held on either side of it (a second, one-dimensional search over the same problem).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mission/ascent_optimisation.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

const std::string sizing = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_sizing.yaml";
constexpr std::size_t t1_index = scenario::index(scenario::AscentParameter::t_1);

struct Optimum {
  double glom_kg = 0, t1_s = 0;
  bool feasible = false;
};

Optimum optimum(std::vector<std::string> sets) {
  sets.push_back("optimiser.hops=15");
  sets.push_back("optimiser.chains=2");
  const scenario::Scenario s = scenario::load_scenario(sizing, sets);
  mission::OptimisationControl control;
  control.record_best_trajectory = false;
  const mission::OptimisationResult r = mission::optimise_ascent(s, control);
  return {r.best.glom_kg, r.parameters.at(t1_index).value, r.assessment.feasible};
}

TEST(StageSizing, TheStageOneBurnTimeIsInteriorAndBeatsTheNeighboursHeldFixed) {
  const Optimum free = optimum({});
  ASSERT_TRUE(free.feasible);
  const double lower = 10.0, upper = 100.0;  // the scenario's t_1 bounds
  EXPECT_GT(free.t1_s, lower + 2.0);
  EXPECT_LT(free.t1_s, upper - 2.0);
  for (const double t1 : {free.t1_s - 3.0, free.t1_s + 3.0}) {
    const Optimum held = optimum({"ascent_parameters.t_1.active=false", "ascent_parameters.t_1.value=" + std::to_string(t1)});
    ASSERT_TRUE(held.feasible) << "t_1 = " << t1;
    EXPECT_GT(held.glom_kg, free.glom_kg + 0.01) << "t_1 = " << t1 << " s should cost more than the free optimum at "
                                                 << free.t1_s << " s";
  }
}

}  // namespace
}  // namespace trajopt
