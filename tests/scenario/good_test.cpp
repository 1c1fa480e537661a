// Good-path tests of the scenario layer: includes, --set, INI twin, round trip, coefficients.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario_test_util.hpp"

namespace fs = std::filesystem;
using namespace trajopt::scenario;
using trajopt::scenario::testing::TempDir;

namespace {
const std::string src = TRAJOPT_SOURCE_DIR;
std::string scen(const std::string& rel) { return src + "/scenarios/" + rel; }
}  // namespace

TEST(ScenarioGood, AllShippedScenariosLoadAndRoundTrip) {
  for (const char* f : {"mav_baseline.yaml", "mav_baseline.ini", "verification/falling_body.yaml",
                        "verification/kepler.yaml", "verification/kepler_100.yaml",
                        "verification/mav_open_loop.yaml",
                        "verification/mav_two_stage_gravity_turn.yaml"}) {
    SCOPED_TRACE(f);
    const Scenario a = load_scenario(scen(f));
    const std::string y = to_yaml(a);
    TempDir t;
    const std::string p = t.write("resolved.yaml", y);
    const Scenario b = load_scenario(p);
    EXPECT_TRUE(a == b) << y;
    EXPECT_EQ(to_yaml(b), y);  // deterministic and idempotent
  }
}
