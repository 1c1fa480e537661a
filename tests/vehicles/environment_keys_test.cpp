// Scenario keys of the environment: aerodynamics model none/constant/mach_table, the optional
// temperature of an exponential atmosphere, a stage's own drag reference area. Bad values stop
// with file, line and key; good ones survive `check`'s round trip (to_yaml → load).
#include <gtest/gtest.h>

#include <string>

#include "mission/ascent_from_scenario.hpp"
#include "ode/ascent.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt::scenario {
namespace {

// An explicit-mode Earth ascent with Betts' exponential atmosphere (no temperature) and C_D 0.5.
const char* base_yaml = R"(name: base
kind: ascent
include: BODIES/earth.yaml
atmosphere:
  model: exponential
  exponential: {surface_density_kgpm3: 1.225, scale_height_m: 7200}
aerodynamics:
  reference_area_m2: 12.566
  cd: 0.5
launch: {latitude_deg: 28.5, longitude_deg: 0, altitude_m: 0}
vehicle:
  payload_kg: 4164
  stages:
    - {name: s1, inert_kg: 8830, thrust_n: 1083100, isp_s: 301.69, reference_area_m2: 20}
    - {name: s2, inert_kg: 2480, thrust_n: 110094, isp_s: 467.21}
burns:
  - {stage: 1, start_s: 0, duration_s: 261}
  - {stage: 2, start_s: 261, duration_s: 300}
guidance:
  phases:
    - {until_s: 10, steering: vertical}
    - {steering: along_ground_velocity}
propagation: {end_time_s: 600}
)";

struct Files {
  testing::TempDir dir;
  std::string base;
  Files() {
    std::string y = base_yaml;
    y.replace(y.find("BODIES"), 6, std::string(TRAJOPT_SOURCE_DIR) + "/configs/bodies");
    base = dir.write("base.yaml", y);
  }
};

TEST(EnvironmentKeys, ConstantCdExponentialWithoutTemperatureAndStageAreaLoadAndRoundTrip) {
  Files f;
  const Scenario s = load_scenario(f.base);
  EXPECT_EQ(s.aerodynamics.model, AerodynamicsModel::constant);
  EXPECT_EQ(s.aerodynamics.cd, 0.5);
  EXPECT_FALSE(s.atmosphere.exponential.temperature_k.has_value());
  ASSERT_TRUE(s.vehicle.stages[0].reference_area_m2.has_value());
  EXPECT_EQ(*s.vehicle.stages[0].reference_area_m2, 20.0);
  EXPECT_FALSE(s.vehicle.stages[1].reference_area_m2.has_value());
  const std::string y = to_yaml(s);
  for (const char* k : {"model: constant", "cd: 0.5", "reference_area_m2: 20"}) EXPECT_NE(y.find(k), std::string::npos) << k;
  EXPECT_EQ(y.find("temperature_k"), std::string::npos);
  EXPECT_TRUE(load_scenario(f.dir.write("round.yaml", y)) == s);
  // The ODE gets the constant C_D, no speed of sound, drag on, stage 1's own area.
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  EXPECT_FALSE(sys.drag_coefficient().depends_on_mach());
  EXPECT_FALSE(sys.atmosphere().has_speed_of_sound());
  EXPECT_TRUE(sys.config().drag_enabled);
  EXPECT_EQ(sys.reference_area_m2(sys.initial_mode(0.0, sys.initial_state().data())), 20.0);
}

TEST(EnvironmentKeys, AerodynamicsNoneTurnsDragOffAndRoundTrips) {
  Files f;
  const Scenario s = load_scenario(f.base, {"aerodynamics.model=none"});
  EXPECT_EQ(s.aerodynamics.model, AerodynamicsModel::none);
  EXPECT_FALSE(mission::ascent_config_explicit(s).drag_enabled);
  EXPECT_TRUE(load_scenario(f.dir.write("round.yaml", to_yaml(s))) == s);
}

struct Bad {
  const char* name;
  std::string file;  // written into the temp dir; includes base.yaml
  std::vector<std::string> sets;
  int line;
  std::string key, text;
};

TEST(EnvironmentKeys, BadValuesNameFileLineAndKey) {
  const Bad cases[] = {
      {"both_cd", "include: base.yaml\naerodynamics:\n  cd_mach: [[0.5, 0.2], [1.0, 0.4]]\n", {}, 3, "aerodynamics.cd_mach",
       "both cd and cd_mach are given: choose with model: constant or mach_table"},
      {"mach_table_no_temperature", "include: base.yaml\naerodynamics:\n  model: mach_table\n  cd_mach: [[0.5, 0.2], [1.0, 0.4]]\n",
       {}, 4, "aerodynamics.cd_mach", "a C_D(Mach) table needs a speed of sound"},
      {"unknown_model", "include: base.yaml\naerodynamics:\n  model: newtonian\n", {}, 3, "aerodynamics.model",
       "unknown aerodynamics model 'newtonian' (valid: none, constant, mach_table)"},
      {"negative_cd", "include: base.yaml\naerodynamics:\n  cd: -0.5\n", {}, 3, "aerodynamics.cd", "must be >= 0"},
      {"constant_needs_cd", "include: base.yaml\naerodynamics:\n  model: constant\n  cd: null\n", {}, 4, "aerodynamics.cd",
       "expected a number"},
      {"negative_stage_area",
       "include: base.yaml\nvehicle:\n  stages:\n    - {name: s1, inert_kg: 1, thrust_n: 1, isp_s: 300, reference_area_m2: -2}\n"
       "    - {name: s2, inert_kg: 1, thrust_n: 1, isp_s: 300}\n",
       {}, 4, "vehicle.stages.1.reference_area_m2", "must be >= 0"},
      {"zero_temperature", "include: base.yaml\natmosphere:\n  exponential:\n    temperature_k: 0\n", {}, 4,
       "atmosphere.exponential.temperature_k", "must be > 0"},
  };
  for (const auto& c : cases) {
    Files f;
    const std::string path = f.dir.write("bad.yaml", c.file);
    try {
      (void)load_scenario(path, c.sets);
      ADD_FAILURE() << c.name << ": no error";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), path) << c.name << ": " << e.what();
      EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
      EXPECT_EQ(e.key(), c.key) << c.name << ": " << e.what();
      EXPECT_NE(e.message().find(c.text), std::string::npos) << c.name << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace trajopt::scenario
