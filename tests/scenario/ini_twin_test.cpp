// The INI twin of the lunar ascent (program mode: numbered sections for burns, phases and
// design variables, nested target.elements) resolves to the identical Scenario as the YAML
// file, and `propagate` and a short `run` of the two give byte-identical result files.
#include <gtest/gtest.h>

#include <string>

#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario_test_util.hpp"
#include "support/slurp.hpp"

namespace {

using trajopt::scenario::testing::CliRun;
using trajopt::scenario::testing::run_in;
using trajopt::scenario::testing::TempDir;

const std::string moon = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/moon/";

TEST(IniTwin, LunarAscentResolvesToTheIdenticalScenario) {
  const auto y = trajopt::scenario::load_scenario(moon + "lunar_ascent.yaml");
  const auto i = trajopt::scenario::load_scenario(moon + "lunar_ascent.ini");
  ASSERT_TRUE(y.program_mode());
  EXPECT_TRUE(y == i);
  EXPECT_EQ(trajopt::scenario::to_yaml(y), trajopt::scenario::to_yaml(i));  // what `check` prints
}

TEST(IniTwin, LunarAscentPropagatesAndOptimisesIdentically) {
  const std::string run_args = " --threads 1 --set optimiser.hops=2 --set optimiser.stop=1 --set optimiser.local_max_evaluations=30";
  for (const std::string cmd : {"propagate", "run"}) {
    TempDir cwd, logs;
    for (const std::string ext : {"yaml", "ini"}) {
      const CliRun r = run_in(cwd.dir(), cmd + " " + moon + "lunar_ascent." + ext + " --quiet --out " + ext +
                                             (cmd == "run" ? run_args : ""),
                              logs);
      ASSERT_TRUE(r.code == 0 || r.code == 1) << cmd << " " << ext << ": " << r.code << " " << r.err;
    }
    for (const char* f : {"trajectory.csv", "events.csv", "final_state.csv", "parameters.csv"}) {
      const std::string a = trajopt::testing::slurp((cwd.dir() / "yaml" / f).string());
      EXPECT_FALSE(a.empty()) << cmd << " " << f;
      EXPECT_EQ(a, trajopt::testing::slurp((cwd.dir() / "ini" / f).string())) << cmd << " " << f;
    }
  }
}

}  // namespace
