// Scenario kind `lowthrust` (docs/model.md §10.3): the shipped verification files load, round-trip through
// to_yaml, and every bad input gives one ScenarioError naming file, line, key and the problem.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario_test_util.hpp"

using namespace trajopt::scenario;
using trajopt::scenario::testing::TempDir;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;

const std::vector<std::string> shipped{"lowthrust_no_gravity",          "lowthrust_zero_thrust_earth",
                                       "lowthrust_zero_thrust_asteroid", "lowthrust_tangential_earth",
                                       "lowthrust_normal_earth",         "lowthrust_binormal_earth",
                                       "lowthrust_tangential_asteroid",  "lowthrust_varying_earth"};

TEST(LowThrustScenario, ShippedFilesLoadAndRoundTrip) {
  for (const auto& n : shipped) {
    SCOPED_TRACE(n);
    const Scenario a = load_scenario(src + "/scenarios/verification/" + n + ".yaml");
    EXPECT_EQ(a.kind, Kind::lowthrust);
    EXPECT_EQ(a.name, n);
    EXPECT_EQ(a.propagation.end_time_s, 315576000.0);  // 10 × 365.25 × 86400 s
    TempDir t;
    const std::string y = to_yaml(a);
    const Scenario b = load_scenario(t.write("r.yaml", y));
    EXPECT_TRUE(a == b) << y;
    EXPECT_EQ(to_yaml(b), y);
  }
}

TEST(LowThrustScenario, SeedValuesAreRead) {
  const Scenario v = load_scenario(src + "/scenarios/verification/lowthrust_varying_earth.yaml");
  const auto& l = v.propagation.lowthrust;
  EXPECT_EQ(v.body.mu_m3ps2, 1.32712440018e20);
  EXPECT_EQ(l.state, StateRepresentation::usm7);
  EXPECT_EQ(l.semi_major_axis_m, 1.495960829265199e+11);
  EXPECT_EQ(l.inclination_deg, 0.8854353079654e-3);
  EXPECT_EQ(l.initial_mass_kg, 2000.0);
  EXPECT_EQ(l.isp_s, 3000.0);
  ASSERT_EQ(l.thrust_law, ThrustLaw::table);
  ASSERT_EQ(l.thrust_table.size(), 12u);  // seed Table 7.10 incl. the padding row
  EXPECT_EQ(l.thrust_table[4].normal_n, 1.2121831e-01);
  EXPECT_EQ(l.thrust_table[11].time_s, 3.4713360e+08);
  const Scenario g = load_scenario(src + "/scenarios/verification/lowthrust_no_gravity.yaml",
                                   {"propagation.lowthrust.state=cartesian"});
  EXPECT_FALSE(g.propagation.lowthrust.gravity);
  EXPECT_FALSE(g.propagation.lowthrust.from_orbit);
  EXPECT_TRUE(g.propagation.lowthrust.constant_mass);
  EXPECT_EQ(g.propagation.lowthrust.velocity_mps[0], 1000.0);
  const Scenario c = load_scenario(src + "/scenarios/verification/lowthrust_tangential_asteroid.yaml",
                                   {"propagation.lowthrust.state=cartesian", "integrator.method=dopri87"});
  EXPECT_EQ(c.propagation.lowthrust.state, StateRepresentation::cartesian);
  EXPECT_EQ(c.propagation.lowthrust.tangential_n, 0.15);
  EXPECT_EQ(c.propagation.lowthrust.normal_n, 0.0);
}

// A valid base that each bad case breaks at one key (line numbers refer to `bad.yaml`).
const char* base = R"(name: lt
kind: lowthrust
body: {name: sun, mu_m3ps2: 1.32712440018e20, radius_m: 6.957e8, rotation_rate_radps: 0}
propagation:
  end_time_s: 1.0e7
)";

struct Bad {
  const char* name;
  std::string lowthrust;  // text of the propagation.lowthrust section (indented 2), line 6 on
  int line;
  std::string key, text;
};

const std::string orbit = "    initial_orbit: {semi_major_axis_m: 1.5e11, eccentricity: 0.1, inclination_deg: 10}\n";
const std::string craft = "    spacecraft: {initial_mass_kg: 2000, isp_s: 3000}\n";

const std::vector<Bad>& bad_cases() {
  static const std::vector<Bad> v{
      {"unknown key", "    stat: usm7\n" + orbit + craft, 7, "propagation.lowthrust.stat", "did you mean 'state'"},
      {"bad state", "    state: usm6\n" + orbit + craft, 7, "propagation.lowthrust.state", "unknown state representation 'usm6'"},
      {"no initial state", craft, 6, "propagation.lowthrust.initial_orbit", "missing required section"},
      {"both initial states",
       orbit + "    initial_state: {position_m: [1, 0, 0], velocity_mps: [0, 1, 0]}\n" + craft, 8,
       "propagation.lowthrust.initial_state", "not both"},
      {"hyperbolic", "    initial_orbit: {semi_major_axis_m: 1.5e11, eccentricity: 1.2, inclination_deg: 10}\n" + craft, 7,
       "propagation.lowthrust.initial_orbit.eccentricity", "must be in [0, 1)"},
      {"negative a", "    initial_orbit: {semi_major_axis_m: -1, eccentricity: 0.1, inclination_deg: 10}\n" + craft, 7,
       "propagation.lowthrust.initial_orbit.semi_major_axis_m", "must be > 0"},
      {"inclination", "    initial_orbit: {semi_major_axis_m: 1.5e11, eccentricity: 0.1, inclination_deg: 190}\n" + craft, 7,
       "propagation.lowthrust.initial_orbit.inclination_deg", "must be in [0, 180]"},
      {"missing a", "    initial_orbit: {eccentricity: 0.1, inclination_deg: 10}\n" + craft, 7,
       "propagation.lowthrust.initial_orbit.semi_major_axis_m", "missing required key"},
      {"position not 3", "    initial_state: {position_m: [1, 0], velocity_mps: [0, 1, 0]}\n" + craft, 7,
       "propagation.lowthrust.initial_state.position_m", "expected 3 numbers"},
      {"position at centre", "    initial_state: {position_m: [0, 0, 0], velocity_mps: [0, 1, 0]}\n" + craft, 7,
       "propagation.lowthrust.initial_state.position_m", "centre of the body"},
      {"no gravity usm", "    gravity: false\n    initial_state: {position_m: [0, 0, 0], velocity_mps: [1, 0, 0]}\n" + craft, 7,
       "propagation.lowthrust.gravity", "needs state cartesian"},
      {"no gravity orbit", "    state: cartesian\n    gravity: false\n" + orbit + craft, 9,
       "propagation.lowthrust.initial_orbit", "need gravity"},
      {"gravity not bool", "    gravity: maybe\n" + orbit + craft, 7, "propagation.lowthrust.gravity", "expected true or false"},
      {"no spacecraft", orbit, 6, "propagation.lowthrust.spacecraft", "missing required section"},
      {"negative mass", orbit + "    spacecraft: {initial_mass_kg: -5, isp_s: 3000}\n", 8,
       "propagation.lowthrust.spacecraft.initial_mass_kg", "must be > 0"},
      {"zero isp", orbit + "    spacecraft: {initial_mass_kg: 2000, isp_s: 0}\n", 8,
       "propagation.lowthrust.spacecraft.isp_s", "must be > 0"},
      {"bad law", orbit + craft + "    thrust: {law: spiral}\n", 9, "propagation.lowthrust.thrust.law",
       "unknown thrust law 'spiral' (valid: none, constant, table)"},
      {"law typo", orbit + craft + "    thrust: {law: constnat}\n", 9, "propagation.lowthrust.thrust.law",
       "did you mean 'constant'?"},
      {"constant without components", orbit + craft + "    thrust: {law: constant}\n", 9,
       "propagation.lowthrust.thrust.tangential_n", "needs tangential_n"},
      {"component with law none", orbit + craft + "    thrust: {law: none, normal_n: 0.1}\n", 9,
       "propagation.lowthrust.thrust.normal_n", "only for thrust law constant"},
      {"table with law constant", orbit + craft + "    thrust: {law: constant, tangential_n: 0.1, table: [[0, 1, 0, 0], [1, 1, 0, 0]]}\n", 9,
       "propagation.lowthrust.thrust.table", "only for thrust law table"},
      {"table missing", orbit + craft + "    thrust: {law: table}\n", 9, "propagation.lowthrust.thrust.table", "missing required key"},
      {"table one row", orbit + craft + "    thrust:\n      law: table\n      table: [[0, 1, 0, 0]]\n", 11,
       "propagation.lowthrust.thrust.table", "at least 2 rows"},
      {"table 3 columns", orbit + craft + "    thrust:\n      law: table\n      table:\n        - [0, 1, 0, 0]\n        - [1, 1, 0]\n", 13,
       "propagation.lowthrust.thrust.table", "expected 4 columns, found 3"},
      {"table time not increasing", orbit + craft + "    thrust:\n      law: table\n      table:\n        - [0, 1, 0, 0]\n        - [5, 1, 0, 0]\n        - [5, 1, 0, 0]\n", 14,
       "propagation.lowthrust.thrust.table", "does not increase"},
      {"table not a number", orbit + craft + "    thrust:\n      law: table\n      table:\n        - [0, 1, 0, 0]\n        - [5, x, 0, 0]\n", 13,
       "propagation.lowthrust.thrust.table", "expected a number"},
  };
  return v;
}

TEST(LowThrustScenario, BadInputsNameFileLineKeyAndProblem) {
  for (const auto& c : bad_cases()) {
    SCOPED_TRACE(c.name);
    TempDir t;
    const std::string p = t.write("bad.yaml", std::string(base) + "  lowthrust:\n" + c.lowthrust);
    try {
      (void)load_scenario(p);
      ADD_FAILURE() << "no error for " << c.name;
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), p) << e.what();
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.key(), c.key) << e.what();
      EXPECT_NE(e.message().find(c.text), std::string::npos) << e.what();
    }
  }
}

TEST(LowThrustScenario, SectionBelongsToItsKind) {
  TempDir t;
  // lowthrust without its section
  std::string p = t.write("a.yaml", base);
  try {
    (void)load_scenario(p);
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "propagation.lowthrust") << e.what();
  }
  // lowthrust needs end_time_s
  p = t.write("b.yaml", "name: lt\nkind: lowthrust\nbody: {name: sun, mu_m3ps2: 1.3e20, radius_m: 7e8, rotation_rate_radps: 0}\n"
                        "propagation:\n  lowthrust:\n" + orbit + craft);
  try {
    (void)load_scenario(p);
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "propagation.end_time_s") << e.what();
  }
  // the section in another kind
  try {
    (void)load_scenario(src + "/scenarios/verification/kepler.yaml", {"propagation.lowthrust.state=usm7"});
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "propagation.lowthrust") << e.what();
    EXPECT_NE(e.message().find("only for kind lowthrust"), std::string::npos);
  }
  // an ascent section in kind lowthrust
  try {
    (void)load_scenario(src + "/scenarios/verification/lowthrust_tangential_earth.yaml", {"launch.latitude_deg=3"});
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "launch") << e.what();
  }
}

}  // namespace
