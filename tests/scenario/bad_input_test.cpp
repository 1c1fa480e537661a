// Bad-input tests: every invalid scenario gives ONE ScenarioError naming the file, the line
// and the dotted key. Each case writes its files into a fresh temp dir.
#include <gtest/gtest.h>

#include <iostream>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "scenario/load.hpp"
#include "scenario_test_util.hpp"

using namespace trajopt::scenario;
using trajopt::scenario::testing::TempDir;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string baseline = src + "/scenarios/mav_baseline.yaml";

// A valid explicit-mode ascent that bad files include and then break one key at a time.
const char* base_yaml = R"(name: base
kind: ascent
body: {name: mars, mu_m3ps2: 4.2828314e13, radius_m: 3396.0e3, rotation_rate_radps: 7.088e-5}
atmosphere:
  model: exponential
  exponential: {surface_density_kgpm3: 0.015, scale_height_m: 11100, temperature_k: 210}
aerodynamics:
  reference_area_m2: 0.091
  cd_mach: [[0.5, 0.2], [1.0, 0.4]]
launch: {latitude_deg: 21, longitude_deg: 74.5, altitude_m: -600}
vehicle:
  payload_kg: 5
  stages:
    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6}
    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}
burns:
  - {stage: 1, start_s: 0, duration_s: 70}
  - {stage: 2, start_s: 100, duration_s: 50}
guidance:
  phases:
    - {until_s: 10, steering: vertical}
    - {steering: along_ground_velocity}
propagation: {end_time_s: 600}
)";

struct Case {
  const char* name;
  std::map<std::string, std::string> files;  // written into the temp dir (plus base.yaml)
  std::string main;                           // file to load
  std::vector<std::string> sets;
  std::string file;  // expected error file: name in the temp dir, "--set ..." or "" (none)
  int line;          // expected line (0 = none)
  std::string key;   // expected dotted key ("" = whole file)
  std::string text;  // expected substring of the message
};

std::string bin(const char* s, std::size_t n) { return std::string(s, n); }

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"unknown_key", {{"bad.yaml", "include: base.yaml\nfoo: 1\n"}}, "bad.yaml", {},
       "bad.yaml", 2, "foo", "unknown key 'foo' (valid keys here: name, kind"},
      {"typo_did_you_mean", {{"bad.yaml", "include: base.yaml\nintegrator:\n  metod: rk4\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "integrator.metod",
       "unknown key 'metod'; did you mean 'method'?"},
      {"typo_nested_stage_key",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6}\n"
                     "    - {name: s2, inert_kg: 20, thrust: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 6, "vehicle.stages.2.thrust",
       "did you mean 'thrust_n'?"},
      {"wrong_type_number", {{"bad.yaml", "include: base.yaml\nintegrator:\n  tolerance: abc\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "integrator.tolerance", "expected a number, found 'abc'"},
      {"wrong_type_quoted_number",
       {{"bad.yaml", "include: base.yaml\noutput:\n  sample_step_s: \"1.0\"\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "output.sample_step_s", "expected a number, found '1.0'"},
      {"wrong_type_section", {{"bad.yaml", "include: base.yaml\nintegrator: 5\n"}}, "bad.yaml", {},
       "bad.yaml", 2, "integrator", "expected a mapping of keys, found '5'"},
      {"wrong_type_bool",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_v: {value: 10, lower: 2, upper: 20, active: yes}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "ascent_parameters.t_v.active",
       "expected true or false, found 'yes'"},
      {"missing_required_name",
       {{"bad.yaml", "kind: falling_body\npropagation: {end_time_s: 1, falling_body: {g_mps2: 9.81}}\n"}},
       "bad.yaml", {}, "bad.yaml", 1, "name", "missing required key"},
      {"missing_required_nested",
       {{"bad.yaml", "name: fb\nkind: falling_body\npropagation:\n  end_time_s: 5\n  falling_body:\n"
                     "    initial_height_m: 0\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "propagation.falling_body.g_mps2", "missing required key"},
      {"missing_required_stage_isp",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.isp_s", "missing required key"},
      {"empty_file", {{"bad.yaml", "\n# only a comment\n\n"}}, "bad.yaml", {}, "bad.yaml", 0, "",
       "file is empty"},
      {"binary_garbage", {{"bad.yaml", bin("name: x\n\x7f" "ELF\x02\x01\x01\x00\x00\xff\xfe", 20)}},
       "bad.yaml", {}, "bad.yaml", 2, "", "not a text file"},
      {"invalid_utf8", {{"bad.yaml", "name: x\nkind: asc\xe9nt\n"}}, "bad.yaml", {}, "bad.yaml", 2,
       "", "invalid UTF-8"},
      {"truncated_yaml", {{"bad.yaml", "name: x\nintegrator:\n  method: [rk4,\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "", "YAML syntax error: end of sequence flow not found"},
      {"yaml_bad_indentation", {{"bad.yaml", "name: x\nintegrator:\n  method: rk4\n   tolerance: 1\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "", "YAML syntax error"},
      {"yaml_top_level_list", {{"bad.yaml", "- a\n- b\n"}}, "bad.yaml", {}, "bad.yaml", 1, "",
       "the top level must be a mapping"},
      {"yaml_two_documents", {{"bad.yaml", "name: a\n---\nname: b\n"}}, "bad.yaml", {}, "bad.yaml",
       0, "", "exactly one YAML document, found 2"},
      {"duplicate_key_yaml",
       {{"bad.yaml", "include: base.yaml\nintegrator:\n  tolerance: 1e-8\n  tolerance: 1e-9\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "integrator.tolerance", "duplicate key (first defined at line 3)"},
      {"duplicate_key_ini",
       {{"bad.ini", "include = base.yaml\n[integrator]\ntolerance = 1e-8\n; note\ntolerance = 1e-9\n"}},
       "bad.ini", {}, "bad.ini", 5, "integrator.tolerance", "duplicate key (first defined at line 3)"},
      {"include_cycle",
       {{"a.yaml", "name: a\ninclude: b.yaml\n"}, {"b.yaml", "include: [base.yaml, a.yaml]\n"}},
       "a.yaml", {}, "b.yaml", 1, "include", "include cycle"},
      {"include_missing", {{"bad.yaml", "name: x\ninclude:\n  - base.yaml\n  - nope.yaml\n"}}, "bad.yaml",
       {}, "bad.yaml", 4, "include", "cannot open included file"},
      {"include_wrong_type", {{"bad.yaml", "name: x\ninclude: {a: 1}\n"}}, "bad.yaml", {}, "bad.yaml",
       2, "include", "expected a file path or a list of paths"},
      {"non_monotonic_table",
       {{"bad.yaml", "include: base.yaml\naerodynamics:\n  cd_mach:\n    - [0.5, 0.2]\n"
                     "    - [1.0, 0.4]\n    - [0.9, 0.5]\n"}},
       "bad.yaml", {}, "bad.yaml", 6, "aerodynamics.cd_mach",
       "row 3: mach 0.9 does not increase (previous 1)"},
      {"negative_mass",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6}\n"
                     "    - {name: s2, inert_kg: -20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 6, "vehicle.stages.2.inert_kg", "must be >= 0 (a mass), found -20"},
      {"negative_payload", {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: -1\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "vehicle.payload_kg", "must be >= 0 (a mass)"},
      {"isp_zero",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - name: s1\n      inert_kg: 25\n      thrust_n: 5300\n      isp_s: 0\n"}},
       "bad.yaml", {}, "bad.yaml", 8, "vehicle.stages.1.isp_s", "must be > 0, found 0"},
      {"thrust_negative",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - name: s1\n      inert_kg: 25\n      thrust_n: -1\n      isp_s: 300\n"}},
       "bad.yaml", {}, "bad.yaml", 7, "vehicle.stages.1.thrust_n", "must be >= 0"},
      {"tolerance_zero", {{"bad.yaml", "include: base.yaml\nintegrator:\n  tolerance: 0\n"}}, "bad.yaml",
       {}, "bad.yaml", 3, "integrator.tolerance", "must be in (0, 1), found 0"},
      {"tolerance_negative", {{"bad.yaml", "include: base.yaml\nintegrator: {method: rkf45, tolerance: -1e-9}\n"}},
       "bad.yaml", {}, "bad.yaml", 2, "integrator.tolerance", "must be in (0, 1)"},
      {"order_zero", {{"bad.yaml", "include: base.yaml\nintegrator:\n  method: tsi\n  order: 0\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "integrator.order", "TSI order must be in 1..100 or 'auto', found 0"},
      {"order_not_integer", {{"bad.yaml", "include: base.yaml\nintegrator:\n  order: 2.5\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "integrator.order", "expected an integer >= 1 or 'auto'"},
      {"bounds_reversed",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_1: {value: 70, lower: 100, upper: 40}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "ascent_parameters.t_1.upper",
       "lower bound 100 is greater than upper bound 40"},
      {"value_outside_bounds",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_2:\n    value: 200\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "ascent_parameters.t_2.value",
       "value 200 is outside the bounds [10, 100]"},
      {"step_bounds_reversed",
       {{"bad.yaml", "include: base.yaml\nintegrator:\n  min_step_s: 1\n  max_step_s: 0.5\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "integrator.max_step_s", "min_step_s 1 is greater than max_step_s 0.5"},
      {"unknown_integrator", {{"bad.yaml", "include: base.yaml\nintegrator:\n  method: rk5\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "integrator.method",
       "unknown integrator method 'rk5'; did you mean 'rk4'? (valid: rk4, rkf45, rkf78, dopri87, tsi)"},
      {"unknown_atmosphere_model", {{"bad.yaml", "include: base.yaml\natmosphere:\n  model: marsgram\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "atmosphere.model",
       "unknown atmosphere model 'marsgram' (valid: mars_gram_2005_fit, exponential, table, none)"},
      {"unknown_kind", {{"bad.yaml", "include: base.yaml\nkind: low_thrust\n"}}, "bad.yaml", {},
       "bad.yaml", 2, "kind", "unknown kind 'low_thrust'; did you mean 'lowthrust'?"},
      {"unknown_local_solver", {{"bad.yaml", "include: base.yaml\noptimiser: {local: snopt}\n"}},
       "bad.yaml", {}, "bad.yaml", 2, "optimiser.local", "(valid: slsqp, ipopt)"},
      {"negative_local_max_iterations", {{"bad.yaml", "include: base.yaml\noptimiser:\n  local_max_iterations: -1\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "optimiser.local_max_iterations", "-1"},
      {"bad_set_path", {}, "base.yaml", {"integrator.metod=rk4"}, "--set integrator.metod=rk4", 0,
       "integrator.metod", "did you mean 'method'?"},
      {"bad_set_top_level_path", {}, "base.yaml", {"integratr.method=rk4"}, "--set integratr.method=rk4",
       0, "integratr", "did you mean 'integrator'?"},
      {"bad_set_value", {}, "base.yaml", {"integrator.tolerance=abc"}, "--set integrator.tolerance=abc",
       0, "integrator.tolerance", "expected a number, found 'abc'"},
      {"bad_set_value_range", {}, "base.yaml", {"vehicle.stages.1.isp_s=-5"},
       "--set vehicle.stages.1.isp_s=-5", 0, "vehicle.stages.1.isp_s", "must be > 0, found -5"},
      {"bad_set_index", {}, "base.yaml", {"vehicle.stages.3.thrust_n=1"},
       "--set vehicle.stages.3.thrust_n=1", 0, "vehicle.stages.3", "index 3 out of range"},
      {"bad_set_syntax", {}, "base.yaml", {"integrator.tolerance"}, "--set integrator.tolerance", 0, "",
       "expected KEY=VALUE"},
      {"bad_set_unparsable", {}, "base.yaml", {"output.times_s=[1, 2"}, "--set output.times_s=[1, 2", 0,
       "output.times_s", "cannot parse value"},
      {"ini_section_typo", {{"bad.ini", "include = base.yaml\n\n[integrater]\nmethod = rk4\n"}},
       "bad.ini", {}, "bad.ini", 3, "integrater", "did you mean 'integrator'?"},
      {"ini_key_typo", {{"bad.ini", "include = base.yaml\n[integrator]\nmethd = rk4\n"}}, "bad.ini", {},
       "bad.ini", 3, "integrator.methd", "did you mean 'method'?"},
      {"ini_syntax_error", {{"bad.ini", "name = x\n[integrator]\nmethod rk4\n"}}, "bad.ini", {},
       "bad.ini", 3, "", "INI syntax error"},
      {"ini_stage_gap",
       {{"bad.ini", "include = base.yaml\n[vehicle]\npayload_kg = 5\n[vehicle.stages.1]\nname = a\n"
                    "[vehicle.stages.3]\nname = c\n"}},
       "bad.ini", {}, "bad.ini", 6, "vehicle.stages.3", "numbered 1..2 without gaps"},
      {"ini_wrong_type", {{"bad.ini", "include = base.yaml\n[output]\nsample_step_s = fast\n"}}, "bad.ini",
       {}, "bad.ini", 3, "output.sample_step_s", "expected a number, found 'fast'"},
      {"csv_non_numeric",
       {{"bad.yaml", "include: base.yaml\naerodynamics:\n  cd_mach: tables/cd.csv\n"},
        {"tables/cd.csv", "mach,cd\n0.5,0.2\n1.0,abc\n"}},
       "bad.yaml", {}, "tables/cd.csv", 3, "aerodynamics.cd_mach", "column 2: 'abc' is not a number"},
      {"csv_missing", {{"bad.yaml", "include: base.yaml\naerodynamics:\n  cd_mach: nope.csv\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "aerodynamics.cd_mach", "cannot open table file"},
      {"csv_non_monotonic_thrust",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6, thrust_table: t.csv}\n"},
        {"t.csv", "# thrust curve\ntime_s,thrust_n\n0,5300\n10,5200\n10,5100\n"}},
       "bad.yaml", {}, "t.csv", 5, "vehicle.stages.1.thrust_table", "row 3: time_s 10 does not increase"},
      {"csv_wrong_columns",
       {{"bad.yaml", "include: base.yaml\natmosphere:\n  model: table\n  table: atm.csv\n"},
        {"atm.csv", "altitude_m,temperature_k,density_kgpm3\n0,210,0.015\n1000,209\n"}},
       "bad.yaml", {}, "atm.csv", 3, "atmosphere.table", "expected 3 or 4 columns, found 2"},
      {"latitude_out_of_range", {{"bad.yaml", "include: base.yaml\nlaunch:\n  latitude_deg: 95\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "launch.latitude_deg", "must be in [-90, 90], found 95"},
      {"target_apoapsis_below_periapsis",
       {{"bad.yaml", "include: " + baseline + "\ntarget:\n  apoapsis_altitude_m: 400e3\n"}}, "bad.yaml",
       {}, "bad.yaml", 3, "target.apoapsis_altitude_m", "is below periapsis_altitude_m 460000"},
      {"burns_overlap",
       {{"bad.yaml", "include: base.yaml\nburns:\n  - {stage: 1, start_s: 0, duration_s: 70}\n"
                     "  - {stage: 2, start_s: 60, duration_s: 50}\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "burns.2.start_s", "before burn 1 ends at 70 s"},
      {"burn_unknown_stage",
       {{"bad.yaml", "include: base.yaml\nburns:\n  - {stage: 3, start_s: 0, duration_s: 70}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "burns.1.stage", "stage 3 does not exist"},
      {"steering_unknown",
       {{"bad.yaml", "include: base.yaml\nguidance:\n  phases:\n    - {until_s: 10, steering: vertical}\n"
                     "    - {steering: gravity_turn}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "guidance.phases.2.steering", "unknown steering 'gravity_turn'"},
      {"angles_missing_elevation",
       {{"bad.yaml", "include: base.yaml\nguidance:\n  phases:\n    - {until_s: 10, steering: vertical}\n"
                     "    - steering: angles\n      azimuth_deg: 45\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "guidance.phases.2.elevation_deg", "missing required key"},
      {"angle_on_vertical",
       {{"bad.yaml", "include: base.yaml\nguidance:\n  phases:\n    - until_s: 10\n      steering: vertical\n"
                     "      elevation_deg: 80\n    - {steering: along_ground_velocity}\n"}},
       "bad.yaml", {}, "bad.yaml", 6, "guidance.phases.1.elevation_deg", "not used by steering 'vertical'"},
      {"angle_program_not_increasing",
       {{"bad.yaml", "include: base.yaml\nguidance:\n  phases:\n    - steering: angles\n"
                     "      elevation_deg: {t_s: [10, 5], deg: [90, 60]}\n      azimuth_deg: 45\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "guidance.phases.1.elevation_deg.t_s", "strictly increasing"},
      {"section_not_for_kind",
       {{"bad.yaml", "name: fb\nkind: falling_body\nvehicle: {payload_kg: 1}\n"
                     "propagation: {end_time_s: 1, falling_body: {g_mps2: 9.81}}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "vehicle", "section not used by kind 'falling_body'"},
      {"perturb_length",
       {{"bad.yaml", "include: " + baseline + "\noptimiser:\n  perturb: [0.1, 0.2]\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "optimiser.perturb", "has 2 values but there are 7 active parameters"},
      {"unknown_parameter",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_c2: 5\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "ascent_parameters.t_c2", "did you mean 't_c1'?"},
      {"initial_mass_below_dry",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  initial_mass_kg: 40\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "vehicle.initial_mass_kg", "is less than payload + inert masses 50"},
      {"initial_mass_below_dry_and_loaded_propellant",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  initial_mass_kg: 100\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, propellant_kg: 60, thrust_n: 5300, isp_s: 328.6}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "vehicle.initial_mass_kg",
       "initial_mass_kg 100 is less than payload + inert masses + loaded propellant 110"},
      // The vacuum form of an engine (vacuum thrust and nozzle exit area, docs/model.md §6).
      {"vacuum_form_with_thrust_n",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n    - {name: s1, inert_kg: 25, thrust_n: 5300, vacuum_thrust_n: 5300, vacuum_isp_s: 330, nozzle_exit_area_m2: 0.01}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.thrust_n", "give either thrust_n and isp_s (a fixed thrust) or vacuum_thrust_n"},
      {"vacuum_form_without_isp",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n    - {name: s1, inert_kg: 25, vacuum_thrust_n: 5300, nozzle_exit_area_m2: 0.01}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.vacuum_isp_s", "missing required key"},
      {"vacuum_form_with_thrust_table",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n    - {name: s1, inert_kg: 25, vacuum_thrust_n: 5300, vacuum_isp_s: 330, nozzle_exit_area_m2: 0.01, thrust_table: [[0, 5300], [100, 5300]]}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.thrust_table", "a thrust table cannot be combined with nozzle_exit_area_m2"},
      {"vacuum_form_negative_exit_area",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n    - {name: s1, inert_kg: 25, vacuum_thrust_n: 5300, vacuum_isp_s: 330, nozzle_exit_area_m2: -0.01}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.nozzle_exit_area_m2", "must be >= 0 (an area), found -0.01"},
      // p_pad = 0.015 · μ/R² · 11100 · e^(600/11100) = 652.7 Pa: 10 m² take 6527 N off 5300 N.
      {"vacuum_form_no_thrust_on_the_pad",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n    - {name: s1, inert_kg: 25, vacuum_thrust_n: 5300, vacuum_isp_s: 330, nozzle_exit_area_m2: 10}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.nozzle_exit_area_m2", "the stage delivers -1226"},
      {"vacuum_form_element_no_thrust_on_the_pad",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6, element_groups: [{count: 2, vacuum_thrust_n: 100, vacuum_isp_s: 250, nozzle_exit_area_m2: 1, propellant_kg: 2, inert_kg: 1}]}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "vehicle.stages.1.element_groups.1.nozzle_exit_area_m2", "each element delivers -552"},
      {"vacuum_form_table_atmosphere_without_pressure",
       {{"bad.yaml", "include: base.yaml\natmosphere:\n  model: table\n  table: [[-1000, 210, 0.017], [10000, 200, 0.006]]\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, vacuum_thrust_n: 5300, vacuum_isp_s: 330, nozzle_exit_area_m2: 0.01}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 8, "vehicle.stages.1.nozzle_exit_area_m2", "needs the ambient pressure"},
      {"atmosphere_table_pressure_rising",
       {{"bad.yaml", "include: base.yaml\natmosphere:\n  model: table\n  table:\n    - [-1000, 210, 0.017, 700]\n    - [10000, 200, 0.006, 710]\n"}},
       "bad.yaml", {}, "bad.yaml", 6, "atmosphere.table", "row 2: pressure_pa 710 does not fall with altitude (previous 700)"},
      {"exponential_reference_pressure_zero",
       {{"bad.yaml", "include: base.yaml\natmosphere:\n  exponential:\n    reference_pressure_pa: 0\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "atmosphere.exponential.reference_pressure_pa", "must be > 0, found 0"},
      {"vacuum_form_in_parameter_mode",
       {{"bad.yaml", "include: " + baseline + "\n"}}, "bad.yaml", {"vehicle.stages.1.nozzle_exit_area_m2=0.01"},
       "--set vehicle.stages.1.nozzle_exit_area_m2=0.01", 0, "vehicle.stages.1.nozzle_exit_area_m2", "not used in parameter mode"},
      // Explicit mode: the burns of stages without propellant_kg (s1 burns 1.6447 kg/s × 70 s =
      // 115.13 kg, s2 0.83787 kg/s × 50 s = 41.89 kg) and their inert share must fit in initial_mass_kg.
      {"initial_mass_leaves_too_little_for_the_burns",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  initial_mass_kg: 150\n"}}, "bad.yaml", {}, "bad.yaml", 3,
       "vehicle.initial_mass_kg", "initial_mass_kg 150 leaves 100 kg of propellant, but the burns of the stages without propellant_kg use 157.02"},
      {"initial_mass_below_the_inert_share_of_the_burns",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  initial_mass_kg: 100\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, inert_per_propellant: 0.5, thrust_n: 5300, isp_s: 328.6}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "vehicle.initial_mass_kg",
       "initial_mass_kg 100 is less than payload + inert masses + propellant_kg 107.56"},
      // Parameter mode is the seeds' two-stage parametrisation; program mode takes any vehicle.
      {"parameter_mode_three_stages",
       {{"bad.yaml", "include: " + baseline + "\nvehicle:\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"
                     "    - {name: s3, inert_kg: 10, thrust_n: 1000, isp_s: 328.6}\n"}},
       "bad.yaml", {}, baseline, 41, "ascent_parameters",
       "vehicle.stages has 3: for any other vehicle use program mode (burns, guidance and a design section"},
      {"name_not_a_folder_name", {{"bad.yaml", "include: base.yaml\nname: a/b\n"}}, "bad.yaml", {},
       "bad.yaml", 2, "name", "may contain only letters"},
      // name: one plain path component ("." and ".." pass the character check).
      {"name_dot_dot", {{"bad.yaml", "include: base.yaml\nname: ..\n"}}, "bad.yaml", {},
       "bad.yaml", 2, "name", "'..' is not a plain folder name"},
      {"name_dot", {{"bad.yaml", "include: base.yaml\nname: .\n"}}, "bad.yaml", {},
       "bad.yaml", 2, "name", "'.' is not a plain folder name"},
      {"name_dot_dot_set", {}, "base.yaml", {"name=.."}, "--set name=..", 0, "name",
       "'..' is not a plain folder name"},
      // trajectory rows = duration / output.sample_step_s + 1 must stay <= 10 000 000.
      {"sample_step_too_many_rows", {{"bad.yaml", "include: base.yaml\noutput:\n  sample_step_s: 1e-9\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "output.sample_step_s",
       "trajectory.csv would have 600000000001 rows (600 s of propagation, sampled every 1e-09 s), more "
       "than the limit of 10000000 rows"},
      {"sample_step_too_many_rows_set", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"output.sample_step_s=1e-9"}, "--set output.sample_step_s=1e-9", 0, "output.sample_step_s",
       "would have 7200000000001 rows (7200 s of propagation"},
      {"end_time_too_many_rows", {{"bad.yaml", "include: base.yaml\npropagation:\n  end_time_s: 1e30\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "propagation.end_time_s", "more than the limit of 10000000 rows"},
      {"max_time_too_many_rows_set", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"propagation.max_time_s=1e30"}, "--set propagation.max_time_s=1e30", 0, "propagation.max_time_s",
       "would have 1e+30 rows"},
      {"kepler_periods_too_many_rows",
       {{"bad.yaml", "include: " + src + "/scenarios/verification/kepler.yaml\npropagation:\n  kepler:\n    periods: 1e12\n"}},
       "bad.yaml", {}, "bad.yaml", 4, "propagation.kepler.periods", "= periods x orbital period"},
      {"steps_max_steps_too_many_rows",
       {{"bad.yaml", "include: base.yaml\nintegrator:\n  max_steps: 100000000\noutput: {steps: true}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "integrator.max_steps", "must be <= 10000000 with output.steps true"},
      // Times and thrusts among the ascent parameters are >= 0; e in [0, 1); a > body radius.
      {"parameter_time_negative_value",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_1: {value: -5, lower: -10, upper: 100}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "ascent_parameters.t_1.value", "must be >= 0 (a time), found -5"},
      {"parameter_time_negative_lower",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_c1:\n    value: 500\n    lower: -10\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "ascent_parameters.t_c1.lower", "must be >= 0 (a time), found -10"},
      {"parameter_time_negative_set", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"ascent_parameters.t_1.value=-5", "ascent_parameters.t_1.lower=-10"}, "--set ascent_parameters.t_1.value=-5",
       0, "ascent_parameters.t_1.value", "must be >= 0 (a time), found -5"},
      {"parameter_time_negative_lower_set", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"ascent_parameters.t_1.lower=-10"}, "--set ascent_parameters.t_1.lower=-10", 0,
       "ascent_parameters.t_1.lower", "must be >= 0 (a time), found -10"},
      {"parameter_time_negative_shorthand",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  t_T2: -1\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "ascent_parameters.t_T2", "must be >= 0 (a time), found -1"},
      {"parameter_thrust_negative",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  T_T2: {value: -1}\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "ascent_parameters.T_T2.value", "must be >= 0 (a thrust), found -1"},
      {"parameter_eccentricity_upper_one",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  e: {value: 0.01, lower: 0, upper: 1, active: true}\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "ascent_parameters.e.upper", "must be in [0, 1)"},
      {"parameter_eccentricity_negative",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  e: -0.1\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "ascent_parameters.e", "must be in [0, 1) (the eccentricity of the target orbit), found -0.1"},
      {"parameter_semi_major_axis_inside_body",
       {{"bad.yaml", "include: " + baseline + "\nascent_parameters:\n  a: 3000e3\n"}}, "bad.yaml", {},
       "bad.yaml", 3, "ascent_parameters.a", "must be > body.radius_m 3396000"},
      // A thrust table gives no thrust after its last row: a burn may not outlast it.
      {"burn_outlasts_thrust_table",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6, thrust_table: [[0, 5300], [60, 5300]]}\n"
                     "    - {name: s2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"
                     "burns:\n  - {stage: 1, start_s: 0, duration_s: 70}\n  - {stage: 2, start_s: 100, duration_s: 50}\n"}},
       "bad.yaml", {}, "bad.yaml", 8, "burns.1.duration_s",
       "the burn lasts 70 s but the thrust_table of stage 1 ends 60 s after ignition"},
      {"parameter_burn_outlasts_thrust_table",
       {{"bad.yaml", "include: " + baseline + "\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: stage1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6, thrust_table: [[0, 5300], [80, 5300]]}\n"
                     "    - {name: stage2, inert_kg: 20, thrust_n: 2700, isp_s: 328.6}\n"
                     "ascent_parameters:\n  t_1: {value: 40, lower: 40, upper: 100, active: true}\n"}},
       "bad.yaml", {}, "bad.yaml", 8, "ascent_parameters.t_1.upper",
       "a stage-1 burn of 100 s outlasts its thrust_table, which ends 80 s after ignition"},
      // Parameter mode: the lift-off mass and loaded propellant follow from the parameters.
      {"parameter_mode_initial_mass",
       {{"bad.yaml", "include: " + baseline + "\nvehicle:\n  initial_mass_kg: 227\n"}}, "bad.yaml", {}, "bad.yaml", 3,
       "vehicle.initial_mass_kg", "not used in parameter mode"},
      {"parameter_mode_propellant_set", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"vehicle.stages.2.propellant_kg=30"}, "--set vehicle.stages.2.propellant_kg=30", 0,
       "vehicle.stages.2.propellant_kg", "not used in parameter mode"},
      // Preconditions of `run` (the optimisation problem) are the loader's: an active eps_T1 whose
      // lower bound exceeds the launch constraint, a perturb list that does not match the active
      // parameters (none here: only the reserve is optimised).
      {"launch_angle_below_eps_T1_lower_set", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"target.max_launch_angle_from_vertical_deg=1", "ascent_parameters.eps_T1.lower=5"},
       "--set ascent_parameters.eps_T1.lower=5", 0, "ascent_parameters.eps_T1.lower",
       "lower bound 5 exceeds target.max_launch_angle_from_vertical_deg 1 (eps_T1 is the launch angle from the vertical)"},
      {"launch_angle_below_eps_T1_lower",
       {{"bad.yaml", "include: " + baseline +
                         "\ntarget:\n  max_launch_angle_from_vertical_deg: 10\nascent_parameters:\n"
                         "  eps_T1: {value: 20, lower: 15, upper: 35, active: true}\n"}},
       "bad.yaml", {}, "bad.yaml", 5, "ascent_parameters.eps_T1.lower",
       "lower bound 15 exceeds target.max_launch_angle_from_vertical_deg 10"},
      {"perturb_list_without_active_parameters",
       {{"bad.yaml", "include: " + baseline +
                         "\nascent_parameters:\n  t_v: 3\n  t_T1: 20\n  eps_T1: 35\n  psi_T1: 47\n  t_1: 40\n"
                         "  t_c1: 500\n  t_2: 30\noptimiser:\n  perturb: [0.1, 0.2]\n"}},
       "bad.yaml", {}, "bad.yaml", 11, "optimiser.perturb", "has 2 values but there are 0 active parameters"},
      {"parameter_inclination_out_of_range", {{"p.yaml", "include: " + baseline + "\n"}}, "p.yaml",
       {"ascent_parameters.i=200"}, "--set ascent_parameters.i=200", 0, "ascent_parameters.i",
       "must be in [0, 180] (the inclination of the target orbit), found 200"},
      {"element_groups_on_a_stage_that_never_burns",
       {{"bad.yaml", "include: base.yaml\nvehicle:\n  payload_kg: 5\n  stages:\n"
                     "    - {name: s1, inert_kg: 25, thrust_n: 5300, isp_s: 328.6}\n"
                     "    - name: s2\n      inert_kg: 20\n      thrust_n: 2700\n      isp_s: 328.6\n"
                     "      element_groups: [{name: b, thrust_n: 100, isp_s: 200, propellant_kg: 10, inert_kg: 5}]\n"
                     "burns:\n  - {stage: 1, start_s: 0, duration_s: 70}\n"}},
       "bad.yaml", {}, "bad.yaml", 10, "vehicle.stages.2.element_groups",
       "stage 2 has element groups but no burn in burns ignites it"},
      {"kepler_end_time_conflict",
       {{"bad.yaml", "include: " + src + "/scenarios/verification/kepler.yaml\npropagation:\n  end_time_s: 10\n"}},
       "bad.yaml", {}, "bad.yaml", 3, "propagation.end_time_s", "ends after propagation.kepler.periods"},
  };
  return c;
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, NamesFileLineAndKey) {
  const Case& c = GetParam();
  TempDir t;
  t.write("base.yaml", base_yaml);
  for (const auto& [name, content] : c.files) t.write(name, content);
  // Nothing written: afterwards the directory holds exactly the files the case wrote.
  auto listing = [&] {
    std::set<std::string> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(t.dir()))
      files.insert(std::filesystem::relative(e.path(), t.dir()).string());
    return files;
  };
  const std::set<std::string> before = listing();
  struct ListingCheck {
    const std::set<std::string>& before;
    decltype(listing)& now;
    ~ListingCheck() { EXPECT_EQ(now(), before) << "the loader wrote files"; }
  } listing_check{before, listing};
  try {
    (void)load_scenario(t.path(c.main), c.sets);
    FAIL() << "no error for " << c.name;
  } catch (const ScenarioError& e) {
    std::cout << "    message: " << e.what() << "\n";
    const std::string expected_file = c.file.rfind("--set", 0) == 0 ? c.file
                                      : c.file.empty()              ? std::string{}
                                                                    : t.path(c.file);
    EXPECT_EQ(e.file(), expected_file) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.text), std::string::npos) << e.what();
    // what() is exactly FILE[:LINE]: [KEY: ]message
    std::string prefix = expected_file;
    if (c.line > 0) prefix += ":" + std::to_string(c.line);
    prefix += ": ";
    if (!c.key.empty()) prefix += c.key + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// `check` accepts exactly what `run` and `propagate` accept: each case stops all three with the
// loader's message (file, line, key), exit 2, nothing on stdout and nothing written.
TEST_P(BadInput, CheckRunAndPropagateRejectItAlike) {
  const Case& c = GetParam();
  TempDir t, logs;
  t.write("base.yaml", base_yaml);
  for (const auto& [name, content] : c.files) t.write(name, content);
  std::string expected;
  try {
    (void)load_scenario(t.path(c.main), c.sets);
  } catch (const ScenarioError& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty()) << c.name;
  const std::set<std::string> before = trajopt::scenario::testing::listing(t.dir());
  std::string sets;
  for (const auto& s : c.sets) sets += " --set " + shell_quoted(s);
  for (const std::string cmd : {"check", "run", "propagate"}) {
    const std::string args =
        cmd + " " + shell_quoted(t.path(c.main)) + sets + (cmd == "check" ? "" : " --quiet --threads 1 --out out");
    const trajopt::scenario::testing::CliRun r = trajopt::scenario::testing::run_in(t.dir(), args, logs);
    EXPECT_EQ(r.code, 2) << cmd << " " << c.name << ": " << r.err;
    EXPECT_EQ(r.err, "trajopt " + cmd + ": " + expected + "\n") << cmd << " " << c.name;
    EXPECT_EQ(r.out, "") << cmd << " " << c.name;
    EXPECT_EQ(trajopt::scenario::testing::listing(t.dir()), before) << cmd << " " << c.name << " wrote files";
  }
}

INSTANTIATE_TEST_SUITE_P(Scenario, BadInput, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(BadInputCount, AtLeastThirtyDistinctCases) { EXPECT_GE(cases().size(), 30u); }

TEST(BadInput, MissingMainFile) {
  try {
    (void)load_scenario("/nonexistent/dir/x.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/x.yaml: cannot open file");
  }
}

}  // namespace
