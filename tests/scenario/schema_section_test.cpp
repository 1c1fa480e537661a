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
#include "scenario/schema_tables.hpp"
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

// The integrator, optimiser and output tables come from their options rows (defaults from the
// structs); the same update switch rewrites them.
TEST(SchemaSection, OptionTablesAreTheGeneratedOnes) {
  std::string text = trajopt::testing::slurp(schema_path);
  const bool update = std::getenv("TRAJOPT_UPDATE_SCHEMA") && std::string(std::getenv("TRAJOPT_UPDATE_SCHEMA")) == "1";
  for (const auto& t : trajopt::scenario::option_schema_tables()) {
    const std::size_t b = text.find("<!-- generated from " + t.source);
    ASSERT_NE(b, std::string::npos) << "no generated section for " << t.source << " in " << schema_path;
    const std::size_t body = text.find('\n', b) + 1;
    const std::size_t e = text.find(end_marker, body);
    ASSERT_NE(e, std::string::npos) << t.source << ": no end marker";
    if (update) text.replace(body, e - body, t.text);
    else EXPECT_EQ(text.substr(body, e - body), t.text) << "SCHEMA.md's table from " << t.source
                                                         << " is out of date: run TRAJOPT_UPDATE_SCHEMA=1 "
                                                            "build/release/tests/test_scenario --gtest_filter='SchemaSection.*'";
  }
  if (update) {
    std::ofstream(schema_path, std::ios::binary) << text;
    GTEST_SKIP() << "rewrote the option tables of " << schema_path;
  }
}

// Every row's default is the struct's own initialiser, and the loader reads back what `check`
// writes: a resolved scenario with every option changed from its default loads to the same values.
TEST(SchemaSection, OptionRowsRoundTripThroughCheck) {
  using namespace trajopt::scenario;
  using trajopt::core::format_value;
  const std::string file = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/falling_body.yaml";
  const std::vector<std::string> sets = {
      "integrator.method=tsi", "integrator.order=17", "integrator.tolerance=1e-9", "integrator.step_s=0.5",
      "integrator.atol_position_m=1e-5", "integrator.atol_velocity_mps=1e-8", "integrator.atol_mass_kg=1e-8",
      "integrator.atol_other=1e-11", "integrator.min_step_s=1e-9", "integrator.max_step_s=100", "integrator.safety=0.8",
      "integrator.max_growth=4", "integrator.min_shrink=0.3", "integrator.max_steps=12345",
      "integrator.tsi_step_rule=scott_martini", "integrator.tsi_step_check=defect", "integrator.tsi_compile=true",
      "optimiser.local=ipopt", "optimiser.seed=7", "optimiser.hops=9", "optimiser.stop=3", "optimiser.perturb=[0.2, 0.3]",
      "optimiser.perturbation=cauchy", "optimiser.chains=2", "optimiser.max_evaluations=999", "optimiser.max_wall_s=3",
      "optimiser.xtol_rel=1e-7", "optimiser.ftol_rel=1e-9", "optimiser.constraint_tolerance=1e-5",
      "optimiser.local_max_evaluations=50", "optimiser.local_max_iterations=40", "optimiser.gradients=central", "optimiser.refine_tolerance=1e-6",
      "output.sample_step_s=2", "output.times_s=[0.5, 3]", "output.steps=true"};
  const Scenario s = load_scenario(file, sets);
  EXPECT_EQ(s.integrator.order, 17);
  EXPECT_EQ(s.integrator.rtol, 1e-9);
  EXPECT_EQ(s.integrator.initial_step_s, 0.5);
  EXPECT_EQ(s.integrator.tsi_step_check, trajopt::integrators::StepCheck::defect);
  EXPECT_EQ(s.optimiser.seed, 7u);
  EXPECT_EQ(s.optimiser.perturb, (std::vector<double>{0.2, 0.3}));
  EXPECT_EQ(s.output.times_s, (std::vector<double>{0.5, 3}));
  // every key was changed from its default (a new row needs a line above) ...
  for (const auto& row : trajopt::integrators::integrator_options)
    EXPECT_NE(format_value(s.integrator, row), format_value(IntegratorOptions{}, row)) << row.key;
  for (const auto& row : optimiser_options)
    if (row.key != "refine") {
      EXPECT_NE(format_value(s.optimiser, row), format_value(Optimiser{}, row)) << row.key;
    }
  for (const auto& row : output_options) EXPECT_NE(format_value(s.output, row), format_value(Output{}, row)) << row.key;
  // ... and what `check` writes loads back to the same options
  trajopt::scenario::testing::TempDir dir;
  const Scenario again = load_scenario(dir.write("resolved.yaml", to_yaml(s)));
  EXPECT_EQ(again.integrator, s.integrator);
  EXPECT_EQ(again.optimiser, s.optimiser);
  EXPECT_EQ(again.output, s.output);
}

// IsValid (the Ceres contract) names the key; the loader turns that key into file:line:key.
TEST(SchemaSection, IsValidNamesTheKey) {
  using namespace trajopt::scenario;
  std::string error;
  IntegratorOptions i;
  EXPECT_TRUE(i.IsValid(&error));
  i.safety = 1.5;
  EXPECT_FALSE(i.IsValid(&error));
  EXPECT_EQ(error, "safety: must be in (0, 1], found 1.5");
  i = {};
  i.min_step_s = 2;
  i.max_step_s = 1;
  EXPECT_FALSE(i.IsValid(&error));
  EXPECT_EQ(error, "max_step_s: min_step_s 2 is greater than max_step_s 1");
  Optimiser o;
  o.perturb = {0.1, 0};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "perturb: must be in (0, 1] (a fraction of upper − lower), found 0");
  Output out;
  out.times_s = {1, 1};
  EXPECT_FALSE(out.IsValid(&error));
  EXPECT_EQ(error, "times_s: must be strictly increasing (1 after 1)");
  // the given key of the two a rule is about: min_step_s alone -> min_step_s's line
  const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";
  try {
    (void)load_scenario(baseline, {"integrator.min_step_s=1e7"});
    ADD_FAILURE() << "min_step_s > max_step_s accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "integrator.min_step_s");
    EXPECT_NE(std::string(e.what()).find("min_step_s 10000000 is greater than max_step_s 1000000"), std::string::npos) << e.what();
  }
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
