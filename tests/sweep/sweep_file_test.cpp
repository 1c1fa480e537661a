// The sweep file model: axis expansion (range, linspace, values), case order (product, zip),
// case folder names, and bad files rejected with FILE:LINE: KEY.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "scenario/error.hpp"
#include "sweep/plan.hpp"
#include "sweep/slurm.hpp"
#include "sweep/sweep_file.hpp"

namespace fs = std::filesystem;
using namespace trajopt::sweep;
using trajopt::scenario::ScenarioError;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;

// A sweep file in a temporary folder, its base scenario the repository's baseline.
std::string sweep_file(const std::string& body) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() / ("trajopt_sweepfile_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / ("s" + std::to_string(n++) + ".yaml");
  std::ofstream(p) << "sweep:\n  scenario: " << src << "/scenarios/mav_baseline.yaml\n" << body;
  return p.string();
}

ScenarioError error_of(const std::string& body) {
  try {
    load_sweep(sweep_file(body));
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << body;
  return ScenarioError("", 0, "", "");
}

}  // namespace

TEST(SweepFile, RangeIncludesItsStopAndLinspaceBothEnds) {
  const SweepSpec s = load_sweep(sweep_file("  axes:\n"
                                            "    - {key: launch.latitude_deg, range: [-30, 30, 5]}\n"
                                            "    - {key: target.inclination_deg, linspace: [30, 60, 7]}\n"
                                            "    - {key: integrator.tolerance, range: [0, 1, 0.1]}\n"
                                            "    - {key: launch.longitude_deg, values: \"range(10, 0, -2.5)\"}\n"));
  ASSERT_EQ(s.axes.size(), 4u);
  EXPECT_EQ(s.axes[0].values.size(), 13u);
  EXPECT_EQ(s.axes[0].values.front(), "-30");
  EXPECT_EQ(s.axes[0].values[6], "0");
  EXPECT_EQ(s.axes[0].values.back(), "30");
  EXPECT_EQ(s.axes[1].values, (std::vector<std::string>{"30", "35", "40", "45", "50", "55", "60"}));
  // start + k·step, cleaned of binary noise: 0.1·3 is 0.30000000000000004 in doubles.
  ASSERT_EQ(s.axes[2].values.size(), 11u);
  EXPECT_EQ(s.axes[2].values[3], "0.3");
  EXPECT_EQ(s.axes[2].values[7], "0.7");
  EXPECT_EQ(s.axes[2].values.back(), "1");
  EXPECT_EQ(s.axes[3].values, (std::vector<std::string>{"10", "7.5", "5", "2.5", "0"}));
  EXPECT_EQ(case_count(s), 13u * 7u * 11u * 5u);
  EXPECT_EQ(s.axes[1].line, 5);
}

TEST(SweepFile, ProductVariesTheLastAxisFastestZipPairs) {
  SweepSpec s = load_sweep(sweep_file("  axes:\n"
                                      "    - {key: a.x, values: [1, 2]}\n"
                                      "    - {key: a.y, values: [p, q, r]}\n"));
  ASSERT_EQ(case_count(s), 6u);
  EXPECT_EQ(case_values(s, 0), (std::vector<std::string>{"1", "p"}));
  EXPECT_EQ(case_values(s, 2), (std::vector<std::string>{"1", "r"}));
  EXPECT_EQ(case_values(s, 3), (std::vector<std::string>{"2", "p"}));
  EXPECT_EQ(case_values(s, 5), (std::vector<std::string>{"2", "r"}));
  s = load_sweep(sweep_file("  combine: zip\n  axes:\n"
                            "    - {key: a.x, values: [1, 2, 3]}\n"
                            "    - {key: a.y, values: [p, q, r]}\n"));
  ASSERT_EQ(case_count(s), 3u);
  EXPECT_EQ(case_values(s, 1), (std::vector<std::string>{"2", "q"}));
}

TEST(SweepFile, CaseFolderNamesAreShortUniqueAndSafe) {
  const SweepSpec s = load_sweep(sweep_file("  axes:\n"
                                            "    - {key: vehicle.stages.1.thrust_n, values: [5300]}\n"
                                            "    - {key: vehicle.stages.2.thrust_n, values: [2700]}\n"
                                            "    - {key: ascent_parameters.psi_T1.value, values: [47]}\n"
                                            "    - {key: name, values: [\"a b/c\"]}\n"));
  EXPECT_EQ(case_dir_name(s, 0, case_values(s, 0)),
            "0000-vehicle.stages.1.thrust_n=5300+vehicle.stages.2.thrust_n=2700+psi_T1.value=47+name=a_b_c");
}

TEST(SweepFile, SlurmTasksCoverEveryCaseOnce) {
  SweepSpec s;
  s.slurm.cases_per_task = 4;
  EXPECT_EQ(slurm_tasks(s, 91), 23u);
  EXPECT_EQ(slurm_task_cases(s, 91, 0), (std::pair<std::size_t, std::size_t>{0, 4}));
  EXPECT_EQ(slurm_task_cases(s, 91, 22), (std::pair<std::size_t, std::size_t>{88, 91}));
  EXPECT_EQ(slurm_time(3 * 3600 + 61.2), "0-03:01:02");
  EXPECT_EQ(slurm_time(86400 * 2 + 5), "2-00:00:05");
}

TEST(SweepFile, BadFilesNameFileLineAndKey) {
  auto e = error_of("  axes:\n    - {key: a.x, values: [1]}\n  summry_keys: [GLOM_kg]\n");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.key(), "sweep.summry_keys");
  EXPECT_NE(e.message().find("did you mean 'summary_keys'"), std::string::npos) << e.what();

  e = error_of("  axes:\n    - key: a.x\n      values: []\n");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.key(), "sweep.axes.1.values");
  EXPECT_NE(e.message().find("empty"), std::string::npos) << e.what();

  e = error_of("  axes:\n    - key: a.x\n      range: [0, 10, 0]\n");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.key(), "sweep.axes.1.range");
  EXPECT_NE(e.message().find("step is zero"), std::string::npos) << e.what();

  e = error_of("  axes:\n    - {key: a.x, range: [0, 10, -1]}\n");
  EXPECT_NE(e.message().find("range is empty"), std::string::npos) << e.what();

  e = error_of("  axes:\n    - {key: a.x, linspace: [0, 10, 2.5]}\n");
  EXPECT_NE(e.message().find("expected an integer"), std::string::npos) << e.what();

  e = error_of("  combine: zip\n  axes:\n    - {key: a.x, values: [1, 2]}\n    - {key: a.y, values: [1]}\n");
  EXPECT_EQ(e.line(), 6);
  EXPECT_NE(e.message().find("equal length"), std::string::npos) << e.what();

  e = error_of("  axes:\n    - {key: a.x, values: [1]}\n    - {key: a.x, values: [2]}\n");
  EXPECT_NE(e.message().find("repeated"), std::string::npos) << e.what();

  e = error_of("  command: optimise\n  axes:\n    - {key: a.x, values: [1]}\n");
  EXPECT_EQ(e.key(), "sweep.command");

  e = error_of("  axes:\n    - {key: a.x, values: [1], range: [1, 2, 1]}\n");
  EXPECT_NE(e.message().find("exactly one"), std::string::npos) << e.what();
}

TEST(SweepPlan, AnUnknownScenarioKeyNamesTheAxisLine) {
  const SweepSpec s = load_sweep(sweep_file("  axes:\n"
                                            "    - {key: launch.latitude_deg, values: [0]}\n"
                                            "    - {key: launch.latitud_deg, values: [1]}\n"));
  try {
    make_plan(s);
    FAIL() << "accepted an unknown key";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), s.file);
    EXPECT_EQ(e.line(), 5);
    EXPECT_EQ(e.key(), "sweep.axes.2");
    EXPECT_NE(e.message().find("launch.latitud_deg"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("latitude_deg"), std::string::npos) << e.what();  // the did-you-mean
  }
}

TEST(SweepPlan, TheHashFollowsTheResolvedScenarioNotItsSpelling) {
  // 21 and 21.0 are the same latitude: same hash; 22 is another scenario.
  const SweepSpec s = load_sweep(sweep_file("  axes:\n    - {key: launch.latitude_deg, values: [21, 21.0, 22]}\n"));
  const Plan p = make_plan(s);
  ASSERT_EQ(p.cases.size(), 3u);
  EXPECT_EQ(p.cases[0].hash, p.cases[1].hash);
  EXPECT_NE(p.cases[0].hash, p.cases[2].hash);
  EXPECT_EQ(p.cases[0].hash.size(), 16u);
}
