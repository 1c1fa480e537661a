// `check` accepts exactly what `propagate` accepts: what the model layer would reject is rejected
// by the loader, with file, line and key; what the loader accepts propagates (exit 0 or 1). (The
// whole bad-input table goes through check, run and propagate in bad_input_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "scenario_test_util.hpp"

using trajopt::scenario::testing::CliRun;
using trajopt::scenario::testing::run_in;
using trajopt::scenario::testing::TempDir;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string v2 = src + "/scenarios/verification/mav_two_stage_gravity_turn.yaml";

// V2 with the vehicle replaced by `vehicle` (YAML lines from line 3 on).
void expect_both_reject(const std::string& vehicle, int line, const std::string& key, const std::string& message) {
  for (const std::string cmd : {"check", "propagate"}) {
    TempDir cwd, logs;
    cwd.write("s.yaml", "name: s\ninclude: " + v2 + "\n" + vehicle);
    const CliRun r = run_in(cwd.dir(), cmd + " s.yaml" + (cmd == "check" ? "" : " --quiet --out out"), logs);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_EQ(r.err, "trajopt " + cmd + ": s.yaml:" + std::to_string(line) + ": " + key + ": " + message + "\n");
  }
}

}  // namespace

TEST(CheckAgreement, OneRowThrustTableIsRejectedByTheLoader) {
  expect_both_reject(
      "vehicle:\n  payload_kg: 0\n  initial_mass_kg: 227\n  stages:\n"
      "    - {inert_kg: 25, thrust_n: 5300, isp_s: 328.6, thrust_table: [[0, 5300]]}\n"
      "    - {inert_kg: 0, thrust_n: 2700, isp_s: 328.6}\n",
      7, "vehicle.stages.1.thrust_table", "needs at least 2 rows [time_s, thrust_n(, isp_s)] (linear between rows)");
}

TEST(CheckAgreement, InitialMassThatSeparationsUseUpIsRejectedByTheLoader) {
  // payload 0 + inert 25 + 0: 25 kg is >= payload + inert, but stage 1 drops all 25 kg.
  expect_both_reject("vehicle:\n  initial_mass_kg: 25\n", 4, "vehicle.initial_mass_kg",
                     "initial_mass_kg 25 leaves no mass after the separations (inert masses of stages 1..1: 25 kg); "
                     "it must be greater");
}

TEST(CheckAgreement, LiftOffMassWithoutInitialMassMustRemainAfterSeparations) {
  // V2 without initial_mass_kg: payload 0 + inert 25 + 0 + no propellant_kg = 25 kg, all dropped.
  std::string text = trajopt::testing::slurp(v2);
  for (std::size_t p; (p = text.find("../../configs/")) != std::string::npos;) text.replace(p, 14, src + "/configs/");
  const auto m = text.find("  initial_mass_kg: 227.0\n");
  ASSERT_NE(m, std::string::npos);
  text.erase(m, 25);
  const int vehicle_line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(text.find("vehicle:")), '\n'));
  for (const std::string cmd : {"check", "propagate"}) {
    TempDir cwd, logs;
    cwd.write("s.yaml", text);
    const CliRun r = run_in(cwd.dir(), cmd + " s.yaml" + (cmd == "check" ? "" : " --quiet --out out"), logs);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_EQ(r.err, "trajopt " + cmd + ": s.yaml:" + std::to_string(vehicle_line) +
                         ": vehicle.initial_mass_kg: missing: the lift-off mass payload + inert + propellant_kg = 25 kg "
                         "leaves no mass after the separations (25 kg dropped); give initial_mass_kg or propellant_kg\n");
  }
}

TEST(CheckAgreement, HugeThrustThatCheckAcceptsPropagates) {
  // The loaded propellant of a 1e300 N stage is finite (T·t/(g0·Isp) ≈ 1e300 kg·s/s): before, the
  // mass-flow series multiplied 0 by an overflowed power of the burn time and gave NaN.
  TempDir cwd, logs;
  const std::string set = " --set vehicle.stages.1.thrust_n=1e300";
  const CliRun c = run_in(cwd.dir(), "check " + src + "/scenarios/mav_baseline.yaml" + set, logs);
  EXPECT_EQ(c.code, 0) << c.err;
  const CliRun p = run_in(cwd.dir(), "propagate " + src + "/scenarios/mav_baseline.yaml --quiet --out out" + set, logs);
  EXPECT_TRUE(p.code == 0 || p.code == 1) << p.code << ": " << p.err;
  EXPECT_EQ(p.err.find("must be > 0"), std::string::npos) << p.err;
}

TEST(CheckAgreement, RunNamesTheFileOfAScenarioThatIsNotAnOptimisationProblem) {
  // Valid for check and propagate (explicit mode without a design): run has nothing to optimise.
  TempDir cwd, logs;
  EXPECT_EQ(run_in(cwd.dir(), "check " + v2, logs).code, 0);
  const CliRun r = run_in(cwd.dir(), "run " + v2 + " --quiet --out out", logs);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("trajopt run: " + v2 + ": the optimisation problem needs an ascent scenario in parameter mode", 0), 0u)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(cwd.dir() / "out"));
}
