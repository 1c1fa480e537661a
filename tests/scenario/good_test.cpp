// Good-path tests of the scenario layer: includes, --set, INI twin, round trip, coefficients.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario/tree.hpp"
#include "scenario_test_util.hpp"

namespace fs = std::filesystem;
using namespace trajopt::scenario;
using trajopt::scenario::testing::TempDir;

namespace {
const std::string src = TRAJOPT_SOURCE_DIR;
std::string scen(const std::string& rel) { return src + "/scenarios/" + rel; }
}  // namespace

TEST(ScenarioGood, AllShippedScenariosLoadAndRoundTrip) {
  for (const char* f : {"mav_baseline.yaml", "mav_baseline.ini", "verification/falling_body.yaml",
                        "verification/kepler.yaml", "verification/kepler_100.yaml",
                        "verification/mav_open_loop.yaml",
                        "verification/mav_two_stage_gravity_turn.yaml"}) {
    SCOPED_TRACE(f);
    const Scenario a = load_scenario(scen(f));
    const std::string y = to_yaml(a);
    TempDir t;
    const std::string p = t.write("resolved.yaml", y);
    const Scenario b = load_scenario(p);
    EXPECT_TRUE(a == b) << y;
    EXPECT_EQ(to_yaml(b), y);  // deterministic and idempotent
  }
}

TEST(ScenarioGood, IniTwinResolvesToTheIdenticalScenario) {
  const Scenario y = load_scenario(scen("mav_baseline.yaml"));
  const Scenario i = load_scenario(scen("mav_baseline.ini"));
  EXPECT_TRUE(y == i);
  EXPECT_EQ(to_yaml(y), to_yaml(i));  // what `trajopt check` prints for both
}

TEST(ScenarioGood, BaselineMatchesSpec) {
  const Scenario s = load_scenario(scen("mav_baseline.yaml"));
  EXPECT_EQ(s.name, "mav_baseline");
  EXPECT_EQ(s.kind, Kind::ascent);
  // Model and problem inputs, typed here from docs/model.md and docs/formulation.md.
  EXPECT_EQ(s.body.mu_m3ps2, 4.2828314e13);
  EXPECT_EQ(s.body.radius_m, 3396.0e3);
  EXPECT_EQ(s.body.rotation_rate_radps, 7.088e-5);
  EXPECT_EQ(s.launch.latitude_deg, 21.0);
  EXPECT_EQ(s.launch.longitude_deg, 74.5);
  EXPECT_EQ(s.launch.altitude_m, -600.0);
  ASSERT_EQ(s.vehicle.stages.size(), 2u);
  EXPECT_EQ(s.vehicle.stages[0].thrust_n, 5300.0);
  EXPECT_EQ(s.vehicle.stages[1].thrust_n, 2700.0);
  EXPECT_EQ(s.vehicle.stages[0].isp_s, 328.6);
  EXPECT_EQ(s.vehicle.stages[1].isp_s, 328.6);
  EXPECT_EQ(s.vehicle.payload_kg, 5.0);
  EXPECT_EQ(s.aerodynamics.reference_area_m2, 0.091);
  ASSERT_TRUE(s.target.has_value());
  EXPECT_EQ(s.target->periapsis_altitude_m, 460e3);
  EXPECT_EQ(s.target->apoapsis_altitude_m, 580e3);
  EXPECT_EQ(s.target->inclination_deg, 45.0);
  EXPECT_EQ(s.target->inclination_tolerance_deg, 0.2);
  EXPECT_EQ(s.target->max_launch_angle_from_vertical_deg, 35.0);
  EXPECT_EQ(s.integrator.method, Method::rkf78);
  EXPECT_EQ(s.integrator.rtol, 1e-10);
  EXPECT_EQ(s.optimiser.local, LocalSolver::slsqp);
  EXPECT_EQ(s.optimiser.seed, 1u);
  EXPECT_EQ(s.propagation.stop_at, StopAt::insertion);
  // Every seed parameter, in seed order; a, e, i default to the target orbit.
  ASSERT_EQ(s.ascent_parameters.size(), ascent_parameter_count);
  EXPECT_EQ(s.ascent_parameters[0].name(), "t_v");
  EXPECT_EQ(s.ascent_parameters[13].name(), "i");
  const double rp = 3396e3 + 460e3, ra = 3396e3 + 580e3;
  EXPECT_DOUBLE_EQ(s.parameter(AscentParameter::a)->value, (rp + ra) / 2);
  EXPECT_DOUBLE_EQ(s.parameter(AscentParameter::e)->value, (ra - rp) / (ra + rp));
  EXPECT_EQ(s.parameter(AscentParameter::i)->value, 45.0);
  EXPECT_FALSE(s.parameter(AscentParameter::a)->active);
  EXPECT_EQ(s.parameter(AscentParameter::T_T1)->unit(), "N");
  EXPECT_EQ(s.parameter(AscentParameter::t_1)->lower, 40.0);
  EXPECT_TRUE(s.parameter(AscentParameter::t_1)->active);
  EXPECT_EQ(s.parameter(AscentParameter::t_1)->scale, 60.0);  // default scale = upper − lower
}

// Full-precision coefficients of docs/model.md §4.1, typed here independently of the config.
TEST(ScenarioGood, FullPrecisionAtmosphereCoefficientsLoadExactly) {
  const Scenario s = load_scenario(scen("mav_baseline.yaml"));
  ASSERT_EQ(s.atmosphere.model, AtmosphereModel::mars_gram_2005_fit);
  const auto& m = s.atmosphere.mars_gram_2005_fit;
  const std::vector<std::vector<double>> t = {
      {1.941652034325321e2, 3.415126502921027},
      {2.220519114287426e2, -2.129543575042308, 5.776725906697e-3},
      {-1.166700024356974e4, 1.407033824881397e3, -68.293490289773885, 1.732604336852450,
       -2.4282109172326e-2, 1.785414835183911e-4, -5.388211105876920e-7},
      {2.235938205082397e5, -1.522453634203182e4, 4.473778178802255e2, -7.404992496139436,
       7.5523662530184e-2, -4.862260819979541e-4, 1.930903736685301e-6, -4.327597099336157e-9,
       4.194150230099975e-12},
      {136.5}};
  const std::vector<double> bounds = {-0.6, 5.04, 35.53, 75.07, 170.05, 320.0};
  ASSERT_EQ(m.temperature_sections.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(m.temperature_sections[k].coefficients_k, t[k]) << "section " << k + 1;
    EXPECT_EQ(m.temperature_sections[k].lower_altitude_km, bounds[k]);
    EXPECT_EQ(m.temperature_sections[k].upper_altitude_km, bounds[k + 1]);
  }
  const std::vector<double> p = {
      -4.172119763435839,     -0.096179484326282,     1.413771036602e-3,
      -9.603504536940288e-5,  2.272923177465556e-6,   -2.883775814622154e-8,
      2.145912177247706e-10,  -9.620258504409526e-13, 2.558809216119519e-15,
      -3.724118893425651e-18, 2.287447109373264e-21};
  EXPECT_EQ(m.log_density_coefficients, p);
  EXPECT_EQ(m.top_altitude_km(), 320.0);
  EXPECT_EQ(m.upper_density_scale_height_m, 25e3);
  EXPECT_EQ(m.upper_temperature_k, 136.5);
  EXPECT_EQ(s.atmosphere.gas.adiabatic_index, 1.35);
  EXPECT_EQ(s.atmosphere.gas.molar_mass_kgpmol, 0.04334);
  // Independent sanity check against derived values (docs/model.md §4.5): T(-0.6 km) = 192.12 K
  // and rho(0) = 1.5420e-2 kg/m^3 from these coefficients.
  auto poly = [](const std::vector<double>& c, double h) {
    double v = 0;
    for (std::size_t i = c.size(); i-- > 0;) v = v * h + c[i];
    return v;
  };
  EXPECT_NEAR(poly(t[0], -0.6), 192.12, 0.005);
  EXPECT_NEAR(std::exp(poly(p, 0.0)), 1.5420e-2, 1e-6);
  // Whitehead C_D curve (docs/model.md §5).
  const std::vector<CdPoint> cd = {{0.5, 0.2}, {1.0, 0.4}, {1.3, 0.57}, {2.5, 0.4}, {4.0, 0.3}};
  EXPECT_EQ(s.aerodynamics.cd_mach, cd);
}

TEST(ScenarioGood, VerificationCasesMatchSpecSection7) {
  const Scenario fb = load_scenario(scen("verification/falling_body.yaml"));
  EXPECT_EQ(fb.kind, Kind::falling_body);
  EXPECT_EQ(fb.propagation.falling_body.g_mps2, 9.81);
  EXPECT_EQ(fb.propagation.end_time_s, 25.0);
  EXPECT_EQ(fb.output.times_s, (std::vector<double>{1, 5, 15, 25}));

  const Scenario v2 = load_scenario(scen("verification/mav_two_stage_gravity_turn.yaml"));
  EXPECT_EQ(v2.vehicle.initial_mass_kg, 227.0);
  ASSERT_EQ(v2.burns.size(), 2u);
  EXPECT_EQ(v2.burns[0].start_s, 0.0);
  EXPECT_EQ(v2.burns[0].duration_s, 70.0);
  EXPECT_EQ(v2.burns[1].stage, 2);
  EXPECT_EQ(v2.burns[1].start_s, 480.0);
  EXPECT_EQ(v2.burns[1].duration_s, 50.0);
  EXPECT_EQ(v2.vehicle.stages[0].inert_kg, 25.0);
  EXPECT_EQ(v2.vehicle.stages[0].separation_s, 70.0);  // default: end of its last burn
  EXPECT_FALSE(v2.vehicle.stages[1].separation_s.has_value());
  ASSERT_EQ(v2.guidance.phases.size(), 3u);
  EXPECT_EQ(v2.guidance.phases[1].elevation_deg.t_s, (std::vector<double>{10, 70}));
  EXPECT_EQ(v2.guidance.phases[1].elevation_deg.deg, (std::vector<double>{90, 0}));
  EXPECT_EQ(v2.guidance.phases[2].steering, Steering::along_ground_velocity);
  EXPECT_EQ(v2.guidance.phases[2].until_s, unbounded);
  EXPECT_EQ(v2.propagation.end_time_s, 600.0);

  const Scenario v1 = load_scenario(scen("verification/mav_open_loop.yaml"));
  // 90 − 1.5 °/s · (30 − 10) s = 60°
  EXPECT_EQ(v1.guidance.phases[1].elevation_deg.deg, (std::vector<double>{90, 60}));
  EXPECT_TRUE(v1.guidance.phases[2].elevation_deg.is_constant());
  EXPECT_EQ(v1.propagation.end_time_s, 60.0);

  const Scenario k1 = load_scenario(scen("verification/kepler.yaml"));
  const Scenario k100 = load_scenario(scen("verification/kepler_100.yaml"));
  const double a = 3396e3 + 520e3;
  const double period = 2 * 3.141592653589793 * std::sqrt(a * a * a / 4.2828314e13);
  EXPECT_NEAR(k1.propagation.end_time_s, period, 1e-9 * period);
  EXPECT_NEAR(k100.propagation.end_time_s, 100 * period, 1e-9 * period);
  EXPECT_EQ(k100.propagation.kepler.periods, 100.0);
  const Scenario kset = load_scenario(scen("verification/kepler.yaml"),
                                      {"propagation.kepler.periods=100", "name=kepler_100",
                                       "output.sample_step_s=600"});
  EXPECT_TRUE(kset == k100);
}

TEST(ScenarioGood, IncludesDeepMergeInOrder) {
  TempDir t;
  t.write("presets/a.yaml",
          "integrator:\n  method: rk4\n  step_s: 0.5\n  tolerance: 1e-8\n"
          "output: {sample_step_s: 2}\n");
  // b.yaml is in the same folder as a.yaml and includes c.yaml relative to itself.
  t.write("presets/b.yaml", "include: sub/c.yaml\nintegrator:\n  step_s: 0.25\n");
  t.write("presets/sub/c.yaml", "integrator:\n  safety: 0.8\n  step_s: 0.125\n");
  const std::string main = t.write(
      "main.yaml",
      "name: fb\nkind: falling_body\ninclude: [presets/a.yaml, presets/b.yaml]\n"
      "integrator:\n  tolerance: 1e-9\npropagation: {end_time_s: 1, falling_body: {g_mps2: 9.81}}\n");
  const Scenario s = load_scenario(main);
  EXPECT_EQ(s.integrator.method, Method::rk4);  // only in a
  EXPECT_EQ(s.integrator.initial_step_s, 0.25);         // b (later) beats a and b's own include c
  EXPECT_EQ(s.integrator.safety, 0.8);          // from c, merged, not replaced
  EXPECT_EQ(s.integrator.rtol, 1e-9);      // the including file wins
  EXPECT_EQ(s.output.sample_step_s, 2.0);
  // Errors inside included files name the included file.
  t.write("presets/sub/c.yaml", "integrator:\n  safety: 2\n");
  try {
    (void)load_scenario(main);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), t.path("presets/sub/c.yaml"));
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key(), "integrator.safety");
  }
}

TEST(ScenarioGood, SetOverridesAfterIncludes) {
  const Scenario s = load_scenario(
      scen("mav_baseline.yaml"),
      {"integrator.method=tsi", "integrator.order=20", "integrator.tolerance=1e-12",
       "vehicle.stages.2.thrust_n=2800", "optimiser.seed=42", "ascent_parameters.t_2.value=60",
       "optimiser.perturb=[0.1, 0.1, 0.2, 0.2, 0.1, 0.05, 0.1]", "output.sample_step_s=0.5",
       "aerodynamics.cd_mach=[[0, 0.3], [5, 0.3]]", "target.max_dynamic_pressure_pa=8e3",
       "integrator.order=auto"});  // later --set wins
  EXPECT_EQ(s.integrator.method, Method::tsi);
  EXPECT_EQ(s.integrator.order, 0);
  EXPECT_EQ(s.integrator.rtol, 1e-12);
  EXPECT_EQ(s.vehicle.stages[1].thrust_n, 2800.0);
  EXPECT_EQ(s.optimiser.seed, 42u);
  EXPECT_EQ(s.parameter(AscentParameter::t_2)->value, 60.0);
  EXPECT_EQ(s.parameter(AscentParameter::t_2)->lower, 10.0);  // the rest of the parameter is kept
  EXPECT_EQ(s.optimiser.perturb.size(), 7u);
  EXPECT_EQ(s.output.sample_step_s, 0.5);
  EXPECT_EQ(s.aerodynamics.cd_mach.size(), 2u);
  EXPECT_EQ(s.target->max_dynamic_pressure_pa, 8e3);
  // The overridden scenario round-trips too.
  TempDir t;
  EXPECT_TRUE(load_scenario(t.write("r.yaml", to_yaml(s))) == s);
  // A key valid in the schema but absent from the file can be set.
  const Scenario j2 = load_scenario(scen("mav_baseline.yaml"), {"body.j2=1960.45e-6"});
  EXPECT_EQ(j2.body.j2, 1960.45e-6);
  EXPECT_FALSE(j2 == load_scenario(scen("mav_baseline.yaml")));
}

TEST(ScenarioGood, CsvTablesEqualInlineTables) {
  TempDir t;
  t.write("tables/cd.csv", "# Whitehead 2004\nmach,cd\n0.5,0.2\n1.0,0.4\n\n1.3,0.57\n2.5,0.4\n4.0,0.3\n");
  t.write("tables/thrust.csv", "0, 5300, 328.6\n30, 5200, 328.6\n60, 5000, 328.0\n");
  t.write("tables/atm.csv", "altitude_m,temperature_k,density_kgpm3\n0,210,0.015\n10000,200,0.006\n");
  const std::string base = src + "/scenarios/verification/mav_open_loop.yaml";
  const std::string csv = t.write(
      "s/csv.yaml",
      "include: " + base + "\naerodynamics:\n  cd_mach: ../tables/cd.csv\n"
      "vehicle:\n  payload_kg: 0\n  initial_mass_kg: 227\n  stages:\n"
      "    - {name: engine, inert_kg: 0, thrust_n: 5300, isp_s: 328.6, thrust_table: ../tables/thrust.csv}\n"
      "atmosphere:\n  model: table\n  table: ../tables/atm.csv\n");
  const Scenario c = load_scenario(csv);
  const Scenario inline_ = load_scenario(base);
  EXPECT_EQ(c.aerodynamics.cd_mach, inline_.aerodynamics.cd_mach);
  ASSERT_EQ(c.vehicle.stages[0].thrust_table.size(), 3u);
  EXPECT_EQ(c.vehicle.stages[0].thrust_table[2].isp_s, 328.0);
  EXPECT_EQ(c.vehicle.stages[0].thrust_table[1].thrust_n, 5200.0);
  ASSERT_EQ(c.atmosphere.table.size(), 2u);
  EXPECT_EQ(c.atmosphere.table[1].density_kgpm3, 0.006);
  // Resolved scenario is self-contained (tables inlined) and round-trips.
  const std::string y = to_yaml(c);
  EXPECT_EQ(y.find(".csv"), std::string::npos);
  EXPECT_TRUE(load_scenario(t.write("elsewhere/r.yaml", y)) == c);
}

TEST(ScenarioGood, DefaultsAreApplied) {
  TempDir t;
  const Scenario s = load_scenario(t.write(
      "m.yaml", "name: m\nkind: falling_body\npropagation: {end_time_s: 3, falling_body: {g_mps2: 1}}\n"));
  const Integrator def;
  EXPECT_TRUE(s.integrator == def);
  EXPECT_TRUE(s.optimiser == Optimiser{});
  EXPECT_EQ(s.output.sample_step_s, 1.0);
  EXPECT_EQ(s.propagation.stop_at, StopAt::time);
  EXPECT_EQ(s.propagation.falling_body.initial_height_m, 0.0);
  EXPECT_TRUE(s.body == Body{});  // Mars (configs/mars.yaml values)
  EXPECT_EQ(s.body.mu_m3ps2, 4.2828314e13);
}

TEST(ScenarioGood, IniListsAndFlowValues) {
  TempDir t;
  const Scenario s = load_scenario(t.write(
      "m.ini",
      "name = m\nkind = falling_body\n[propagation]\nend_time_s = 25\n[propagation.falling_body]\n"
      "g_mps2 = 9.81 ; inline comment\n[output]\ntimes_s = 1, 5, 15, 25\n[integrator]\n"
      "method = rk4\n"));
  EXPECT_EQ(s.output.times_s, (std::vector<double>{1, 5, 15, 25}));
  EXPECT_EQ(s.propagation.falling_body.g_mps2, 9.81);
  EXPECT_TRUE(s == load_scenario(scen("verification/falling_body.yaml"),
                                 {"name=m", "propagation.falling_body.initial_height_m=0",
                                  "integrator.step_s=1"}));
}

TEST(ScenarioGood, ErrorSuggestionHelpers) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(closest("metod", {"method", "order"}), "method");
  EXPECT_EQ(closest("zzzzzz", {"method", "order"}), "");
}

TEST(ScenarioGood, ToYamlDoublesRoundTripBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(1e-15, 1.0);
  TempDir t;
  for (int k = 0; k < 200; ++k) {
    const double tol = u(rng) * 0.999;
    const double lat = u(rng) * 90.0 - 45.0;
    char a[64], b[64];
    std::snprintf(a, sizeof a, "integrator.tolerance=%.17g", tol);
    std::snprintf(b, sizeof b, "launch.latitude_deg=%.17g", lat);
    const Scenario s = load_scenario(scen("verification/mav_open_loop.yaml"), {a, b});
    ASSERT_EQ(s.integrator.rtol, tol);
    ASSERT_EQ(s.launch.latitude_deg, lat);
    const Scenario r = load_scenario(t.write("r.yaml", to_yaml(s)));
    ASSERT_TRUE(r == s) << a << " " << b;
  }
}

TEST(ScenarioGood, IniStageSectionsInTheSpecSpellingAreAccepted) {
  // [vehicle.stage.N] is accepted as an alias; the shipped twin uses [vehicle.stages.N].
  std::ifstream in(scen("mav_baseline.ini"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (const char* n : {"1", "2"}) {
    const std::string from = std::string("[vehicle.stages.") + n + "]";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, from.size(), std::string("[vehicle.stage.") + n + "]");
  }
  // Same layout as the source tree (scenarios/ next to configs/), so its relative includes resolve.
  TempDir tmp;
  fs::create_directory_symlink(src + "/configs", tmp.dir() / "configs");
  const std::string path = tmp.write("scenarios/mav_baseline.ini", text);
  EXPECT_TRUE(load_scenario(path) == load_scenario(scen("mav_baseline.ini")));
}
