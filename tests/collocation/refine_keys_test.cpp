// optimiser.refine / refine_tolerance: values, refusals with the key named, and the round trip
// through the emitted scenario.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "scenario/emit.hpp"
#include "scenario/error.hpp"
#include "scenario/load.hpp"

namespace trajopt::scenario {
namespace {

const std::string delta3 = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/earth/delta3_betts.yaml";
const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";

std::string error_of(const std::string& path, const std::vector<std::string>& sets) {
  try {
    (void)load_scenario(path, sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(RefineKeys, DefaultsAndValues) {
  const Scenario d = load_scenario(delta3);
  EXPECT_EQ(d.optimiser.refine, Refine::none);
  EXPECT_DOUBLE_EQ(d.optimiser.refine_tolerance, 1e-8);
  const Scenario c = load_scenario(delta3, {"optimiser.refine=collocation", "optimiser.refine_tolerance=1e-6"});
  EXPECT_EQ(c.optimiser.refine, Refine::collocation);
  EXPECT_DOUBLE_EQ(c.optimiser.refine_tolerance, 1e-6);
}

TEST(RefineKeys, BadValuesNameTheKey) {
  EXPECT_NE(error_of(delta3, {"optimiser.refine=spline"}).find("optimiser.refine"), std::string::npos);
  EXPECT_NE(error_of(delta3, {"optimiser.refine_tolerance=0"}).find("optimiser.refine_tolerance"), std::string::npos);
  EXPECT_NE(error_of(delta3, {"optimiser.refine_tolerance=2"}).find("optimiser.refine_tolerance"), std::string::npos);
  // parameter mode has no design to refine
  const std::string e = error_of(baseline, {"optimiser.refine=collocation"});
  EXPECT_NE(e.find("optimiser.refine"), std::string::npos) << e;
  EXPECT_NE(e.find("program-mode"), std::string::npos) << e;
}

TEST(RefineKeys, RoundTripThroughTheEmittedScenario) {
  const Scenario c = load_scenario(delta3, {"optimiser.refine=collocation", "optimiser.refine_tolerance=3e-9"});
  const std::string path = testing::TempDir() + "refine_roundtrip.yaml";
  std::ofstream(path) << to_yaml(c);
  EXPECT_EQ(load_scenario(path), c);
}

}  // namespace
}  // namespace trajopt::scenario
