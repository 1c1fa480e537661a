// `trajopt bench --mode run`: complete optimisations per integrator setting, through the binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "output/csv.hpp"
#include "support/slurp.hpp"

namespace fs = std::filesystem;

namespace {

using trajopt::testing::slurp;

int run(const std::string& args, const fs::path& out) {
  const std::string cmd = std::string(TRAJOPT_EXE) + " bench " + args + " --quiet --out " + out.string() +
                          " > " + out.string() + ".log 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(BenchRunMode, TimesCompleteOptimisationsPerSetting) {
  const fs::path out = fs::temp_directory_path() / ("trajopt_bench_run_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const int rc = run(std::string(TRAJOPT_SOURCE_DIR) +
                         "/scenarios/mav_baseline.yaml --mode run --integrators rkf78,tsi --tolerances 1e-8 "
                         "--orders 10 --repeat 1 --set optimiser.hops=3",
                     out);
  ASSERT_EQ(rc, 0) << slurp(out.string() + ".log");
  const auto t = trajopt::output::parse_csv(slurp(out / "cpu_times.csv"));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][0], "rkf78");
  EXPECT_EQ(t.rows[1][0], "tsi");
  EXPECT_EQ(t.rows[1][1], "10");
  for (const auto& r : t.rows) {
    EXPECT_GT(std::stod(r[5]), 0.0);   // cpu_s_median of a whole optimisation
    EXPECT_GT(std::stoll(r[7]), 3);    // propagations: more than one per hop
    EXPECT_EQ(std::stoll(r[8]), 3);    // local solves = hops
    EXPECT_TRUE(std::isfinite(std::stod(r[11])));  // |GLOM − reference|: both feasible
    EXPECT_LT(std::stod(r[11]), 1.0);  // the same optimum within 1 kg of the DOPRI8(7) reference
  }
  const std::string summary = slurp(out / "summary.csv");
  EXPECT_NE(summary.find("mode,run"), std::string::npos);
  EXPECT_NE(summary.find("reference,optimisation with dopri87"), std::string::npos);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

std::map<std::string, std::string> key_values(const fs::path& csv) {
  std::map<std::string, std::string> kv;
  for (const auto& r : trajopt::output::parse_csv(slurp(csv)).rows)
    if (r.size() >= 2) kv[r[0]] = r[1];
  return kv;
}

TEST(BenchRunMode, ProgramModeTimesTheDesignOptimisation) {
  // The lunar ascent in program mode (maximum final mass): its reference optimisation is the
  // `run` of the same scenario with DOPRI8(7) at rtol 1e-13, which gives the same final mass.
  const std::string scenario = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/moon/lunar_ascent.yaml";
  const std::string budget = " --threads 1 --set optimiser.hops=2 --set optimiser.stop=1";
  const fs::path out = fs::temp_directory_path() / ("trajopt_bench_run_program_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const int rc = run(scenario + " --mode run --integrators rkf78 --tolerances 1e-12 --repeat 1" + budget, out);
  ASSERT_EQ(rc, 0) << slurp(out.string() + ".log");
  const auto t = trajopt::output::parse_csv(slurp(out / "cpu_times.csv"));
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_GT(std::stod(t.rows[0][5]), 0.0);  // cpu_s_median of a whole optimisation
  EXPECT_EQ(std::stoll(t.rows[0][8]), 2);   // local solves = hops
  EXPECT_LT(std::stod(t.rows[0][11]), 1.0);  // |final mass − reference|: the same optimum within 1 kg
  auto kv = key_values(out / "summary.csv");
  EXPECT_EQ(kv["reference_feasible"], "true");
  ASSERT_TRUE(kv.count("reference_final_mass_kg")) << slurp(out / "summary.csv");
  const fs::path ref = out.string() + "_run";
  const std::string cmd = std::string(TRAJOPT_EXE) + " run " + scenario + budget +
                          " --set integrator.method=dopri87 --set integrator.tolerance=1e-13 --quiet --out " +
                          ref.string() + " > " + ref.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(ref.string() + ".log");
  const double run_final_mass = std::stod(key_values(ref / "summary.csv")["final_mass_kg"]);
  EXPECT_NEAR(std::stod(kv["reference_final_mass_kg"]), run_final_mass, 1e-9 * run_final_mass);
  for (const fs::path& p : {out, ref}) {
    fs::remove_all(p);
    fs::remove(p.string() + ".log");
  }
}

TEST(BenchRunMode, NonOptimisableScenarioIsAUsageError) {
  const fs::path out = fs::temp_directory_path() / ("trajopt_bench_run_bad_" + std::to_string(::getpid()));
  fs::remove_all(out);
  EXPECT_EQ(run(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/kepler.yaml --mode run --integrators rkf78 "
                                                 "--tolerances 1e-8 --repeat 1",
                out),
            2);
  EXPECT_NE(slurp(out.string() + ".log").find("parameter mode"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  fs::remove(out.string() + ".log");
}

}  // namespace
