// `trajopt run` with optimiser.refine: collocation: the refined files beside the search's, the
// summary keys, the refined final mass on stderr; a refinement that cannot be done still writes
// the search's result.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstdlib>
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

  // scripts/plot trajectory on that folder: the parametrised and the refined solution together,
  // altitude, speed, pitch, mass.
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0) {
    const std::string dump = box.path("dump.csv").string();
    ASSERT_EQ(std::system((std::string(TRAJOPT_SOURCE_DIR) + "/scripts/plot trajectory " + box.path("out").string() +
                           " --out " + box.path("t.png").string() + " --dump " + dump + " > /dev/null")
                              .c_str()),
              0);
    const std::string d = box.slurp(dump);
    for (const char* series : {"altitude,parametrised,", "altitude,refined,", "speed,parametrised,", "speed,refined,",
                               "pitch,refined: thrust pitch,", "mass,parametrised,", "mass,refined,"})
      EXPECT_NE(d.find(series), std::string::npos) << series;
  }

  // `trajopt refine --from` a hand-made result folder holding the scenario's nominal design
  // (not the search's optimum): the same free-steering optimum from another start.
  const std::string from = box.path("nominal").string();
  std::filesystem::create_directories(from);
  box.write("nominal/summary.csv", "key,value\nscenario,lunar_ascent\ncommand,run\nfinal_mass_kg,2500\n");
  box.write("nominal/parameters.csv", "name,value\nt_burn,420\ntan_a,0.8\ntan_b,-0.0025\n");
  const auto f = box.run("refine " + lunar + " --from " + from + " -q --out " + box.path("refined").string());
  ASSERT_EQ(f.code, 0) << f.err;
  auto kf = summary_values(box.slurp(box.path("refined") / "summary.csv"));
  EXPECT_EQ(kf.at("command"), "refine");
  EXPECT_EQ(kf.at("refine_verified"), "yes") << kf["refine_verification"];
  EXPECT_NEAR(std::stod(kf.at("refined_final_mass_kg")), refined, 0.01);
  EXPECT_NEAR(std::stod(kf.at("refined_gain_kg")), refined - 2500.0, 0.01);
  for (const char* file : {"refined_trajectory.csv", "refined_controls.csv", "refine_log.csv", "scenario.yaml"})
    EXPECT_TRUE(std::filesystem::exists(box.path("refined") / file)) << file;
}

// Bad input to `trajopt refine`: exit 2 naming the folder, file, line and key; nothing written.
TEST(RunRefine, RefineFromRejectsWhatIsNotThisScenariosResult) {
  const trajopt::testing::Sandbox box;
  const std::string lunar = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/moon/lunar_ascent.yaml";
  const std::string out = " -q --out " + box.path("out").string();
  auto expect_usage = [&](const std::string& args, const std::string& message) {
    const auto r = box.run("refine " + args + out);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(box.path("out"))) << args;
  };
  expect_usage(lunar + " --from " + box.path("missing").string(), "missing: no such result folder");
  std::filesystem::create_directories(box.path("empty"));
  expect_usage(lunar + " --from " + box.path("empty").string(), "no summary.csv (not a result folder of `trajopt run`)");
  // a result folder of another scenario
  std::filesystem::create_directories(box.path("delta3"));
  box.write("delta3/summary.csv", "key,value\nscenario,delta3_betts\ncommand,run\nfinal_mass_kg,7522\n");
  box.write("delta3/parameters.csv", "name,value\nt_burn,420\n");
  expect_usage(lunar + " --from " + box.path("delta3").string(),
               "summary.csv:2: scenario: the result folder is of scenario 'delta3_betts', not 'lunar_ascent'");
  // the right scenario, a design value outside its bounds, a missing design variable
  std::filesystem::create_directories(box.path("bad"));
  box.write("bad/summary.csv", "key,value\nscenario,lunar_ascent\ncommand,run\nfinal_mass_kg,2500\n");
  box.write("bad/parameters.csv", "name,value\nt_burn,420\ntan_a,9\ntan_b,0\n");
  expect_usage(lunar + " --from " + box.path("bad").string(),
               "parameters.csv:3: tan_a: 9 is outside the scenario's bounds [-3, 5]");
  box.write("bad/parameters.csv", "name,value\nt_burn,420\ntan_b,0\n");
  expect_usage(lunar + " --from " + box.path("bad").string(), "parameters.csv: tan_a: the design variable has no row");
  // parameter mode: not refinable (yet), refused as the scenario's refine key is
  expect_usage(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml --from " + box.path("bad").string(),
               "collocation refines a program-mode ascent only");
}

}  // namespace
