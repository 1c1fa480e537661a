// The descriptor table of the ascent parameters (scenario/ascent_parameters.hpp) drives the
// loader, `check`'s output and parameters.csv; SCHEMA.md's table is generated from it and the
// committed text must be the current one (TRAJOPT_UPDATE_SCHEMA=1: the test rewrites the section
// instead; then review the diff).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "scenario/ascent_parameters.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "support/slurp.hpp"
#include "scenario_test_util.hpp"

namespace {

const std::string schema_path = std::string(TRAJOPT_SOURCE_DIR) + "/lib/scenario/SCHEMA.md";
const std::string begin_marker = "<!-- generated from lib/scenario/ascent_parameters.hpp";
const std::string end_marker = "<!-- end generated -->";

TEST(SchemaSection, AscentParameterTableIsTheGeneratedOne) {
  std::string text = trajopt::testing::slurp(schema_path);
  const std::size_t b = text.find(begin_marker);
  ASSERT_NE(b, std::string::npos) << "no generated section in " << schema_path;
  const std::size_t body = text.find('\n', b) + 1;
  const std::size_t e = text.find(end_marker, body);
  ASSERT_NE(e, std::string::npos) << "generated section of " << schema_path << " has no end marker";
  const std::string expected = trajopt::scenario::ascent_parameters_schema_table();
  if (const char* u = std::getenv("TRAJOPT_UPDATE_SCHEMA"); u && std::string(u) == "1") {
    text.replace(body, e - body, expected);
    std::ofstream(schema_path, std::ios::binary) << text;
    GTEST_SKIP() << "rewrote the generated section of " << schema_path;
  }
  EXPECT_EQ(text.substr(body, e - body), expected)
      << "SCHEMA.md is out of date: run TRAJOPT_UPDATE_SCHEMA=1 build/release/tests/test_scenario "
         "--gtest_filter='SchemaSection.*'";
}

TEST(SchemaSection, EveryParameterHasItsOwnName) {
  for (const auto& p : trajopt::scenario::ascent_parameter_table) {
    EXPECT_EQ(trajopt::scenario::ascent_parameter_named(p.name), p.id) << p.name;
    EXPECT_FALSE(p.meaning.empty()) << p.name;
  }
  EXPECT_FALSE(trajopt::scenario::ascent_parameter_named("insertion_reserve_kg"));
}

TEST(AscentParameterTable, DrivesTheLoaderCheckAndParametersCsv) {
  using namespace trajopt::scenario;
  const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";
  const Scenario s = load_scenario(baseline);
  ASSERT_EQ(s.ascent_parameters.size(), ascent_parameter_count);
  const std::string yaml = to_yaml(s);
  const auto rows = trajopt::mission::parameter_rows(s, trajopt::mission::nominal_parameters(s), 1.0);
  ASSERT_EQ(rows.size(), ascent_parameter_count + 1);  // and the insertion reserve
  for (const auto& d : ascent_parameter_table) {
    const std::string name(d.name), unit(d.unit);
    EXPECT_EQ(s.ascent_parameters[index(d.id)].id, d.id);
    EXPECT_EQ(s.parameter(d.id)->unit(), d.unit);
    // check: one line per parameter, with its unit
    const std::size_t line = yaml.find("\n  " + name + ": {value: ");
    ASSERT_NE(line, std::string::npos) << name;
    EXPECT_NE(yaml.substr(line, yaml.find('\n', line + 1) - line).find("unit: \"" + unit + "\""), std::string::npos) << name;
    // parameters.csv: one row per parameter, in table order, with its unit
    EXPECT_EQ(rows[index(d.id)].name, name);
    EXPECT_EQ(rows[index(d.id)].unit, unit);
    // the loader: a value outside the domain names the key
    std::string bad;
    switch (d.domain) {
      case ParameterDomain::time:
      case ParameterDomain::thrust: bad = "-1"; break;
      case ParameterDomain::inclination: bad = "181"; break;
      case ParameterDomain::eccentricity: bad = "1"; break;
      case ParameterDomain::semi_major_axis: bad = "1000"; break;
      case ParameterDomain::angle: continue;  // any finite value
    }
    try {
      (void)load_scenario(baseline, {"ascent_parameters." + name + "=" + bad});
      ADD_FAILURE() << name << " = " << bad << " was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key(), "ascent_parameters." + name);
      EXPECT_NE(std::string(e.what()).find(", found " + bad), std::string::npos) << e.what();
    }
  }
  // A required parameter that is missing names its key.
  for (const auto& d : ascent_parameter_table) {
    if (d.fallback != ParameterDefault::required) continue;
    trajopt::scenario::testing::TempDir dir;
    std::string text = trajopt::testing::slurp(baseline);
    const std::string line = "\n  " + std::string(d.name) + ":";
    const std::size_t at = text.find(line);
    ASSERT_NE(at, std::string::npos) << d.name;
    text.erase(at + 1, text.find('\n', at + 1) - at);
    for (std::size_t p; (p = text.find("../configs/")) != std::string::npos;) text.replace(p, 11, std::string(TRAJOPT_SOURCE_DIR) + "/configs/");
    try {
      (void)load_scenario(dir.write("s.yaml", text));
      ADD_FAILURE() << d.name << " missing was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key(), "ascent_parameters." + std::string(d.name)) << e.what();
    }
  }
}

}  // namespace
