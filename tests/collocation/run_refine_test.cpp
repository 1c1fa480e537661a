// `trajopt run` with optimiser.refine: collocation: the refined files beside the search's, the
// summary keys, the refined final mass on stderr; a refinement that cannot be done still writes
// the search's result.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "support/sandbox.hpp"

namespace {

// summary.csv as key → value (the values have no commas or quotes here).
std::map<std::string, std::string> summary_values(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (const auto c = line.find(','); c != std::string::npos) kv[line.substr(0, c)] = line.substr(c + 1);
  }
  return kv;
}

const std::string delta3 = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/earth/delta3_betts.yaml";

TEST(RunRefine, Delta3WritesTheRefinedSolutionBesideTheSearch) {
  const trajopt::testing::Sandbox box;
  const auto r = box.run("run " + delta3 + " --set optimiser.refine=collocation --threads 1 --out " +
                         box.path("out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"summary.csv", "trajectory.csv", "refined_trajectory.csv", "refined_controls.csv", "refine_log.csv"})
    EXPECT_TRUE(std::filesystem::exists(box.path("out") / f)) << f;
  const std::string summary = box.slurp(box.path("out") / "summary.csv");
  EXPECT_NE(summary.find("refine_status,converged"), std::string::npos);
  EXPECT_NE(summary.find("refine_verified,yes"), std::string::npos);
  EXPECT_NE(summary.find("refined_final_mass_kg,7530.09"), std::string::npos);
  EXPECT_NE(r.err.find("refine delta3_betts: converged: final mass 7530.09"), std::string::npos) << r.err;
  EXPECT_EQ(box.slurp(box.path("out") / "refined_controls.csv").rfind("t_s,phase,ux,uy,uz,pitch_deg,yaw_deg", 0), 0u);
}

TEST(RunRefine, UnrefinableScenarioStillWritesTheSearchResult) {
  const trajopt::testing::Sandbox box;
  // a 2-hop search; the refinement refuses a minimum-propellant objective
  const auto r = box.run("run " + delta3 + " --set optimiser.refine=collocation --set optimiser.hops=2 " +
                         "--set design.objective=min_propellant --threads 1 --out " + box.path("out").string());
  EXPECT_NE(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("refinement not done"), std::string::npos) << r.err;
  const std::string summary = box.slurp(box.path("out") / "summary.csv");
  EXPECT_NE(summary.find("refine_status,failed"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(box.path("out") / "refined_trajectory.csv"));
}

// The lunar ascent (no atmosphere, no plane target): the refinement converges, its steering flown
// again by DOPRI8(7) reaches the orbit with the collocation's final mass, and the free steering
// carries at least the parametrised optimum's mass.
TEST(RunRefine, LunarAscentConvergesAndIsVerified) {
  const trajopt::testing::Sandbox box;
  const std::string lunar = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/moon/lunar_ascent.yaml";
  const auto r = box.run("run " + lunar + " --set optimiser.refine=collocation --threads 1 -q --out " +
                         box.path("out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto kv = summary_values(box.slurp(box.path("out") / "summary.csv"));
  EXPECT_EQ(kv.at("refine_status"), "converged");
  EXPECT_EQ(kv.at("refine_verified"), "yes") << kv["refine_verification"];
  const double refined = std::stod(kv.at("refined_final_mass_kg"));
  EXPECT_GE(refined, std::stod(kv.at("final_mass_kg")));
  EXPECT_NEAR(std::stod(kv.at("refined_propagated_final_mass_kg")), refined, 1e-3);
  EXPECT_LT(std::stod(kv.at("refine_max_relative_error")), 1e-8);
}

}  // namespace
