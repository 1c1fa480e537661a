// Program-mode keys (design variables, target.elements, steering linear_tangent, stop_at
// cutoff): every bad value stops `check` and `run` alike with file, line and key, exit 2,
// nothing written; good scenarios survive check's round trip (to_yaml → load).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mission/ascent_from_scenario.hpp"
#include "mission/program_problem.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt::scenario {
namespace {

using testing::CliRun;
using testing::run_in;
using testing::TempDir;

const std::string src = TRAJOPT_SOURCE_DIR;

// A vacuum one-stage ascent in program mode; line numbers are those of this text (line 1: name).
const char* base_yaml = R"(name: prog
kind: ascent
include: BODIES/moon.yaml
body: {j2: 0}
atmosphere: {model: none}
launch: {latitude_deg: 0, longitude_deg: 0, altitude_m: 0}
vehicle:
  payload_kg: 0
  stages:
    - {name: s1, inert_kg: 2350, propellant_kg: 2350, thrust_n: 15600, isp_s: 311}
burns:
  - {stage: 1, start_s: 0, duration_s: 410}
guidance:
  phases:
    - {name: rise, until_s: 10, steering: vertical}
    - {name: pitch, until_s: 100, steering: angles, elevation_deg: {t_s: [10, 100], deg: [80, 40]}, azimuth_deg: 90}
    - {name: lt, steering: linear_tangent, tan_a: 0.7, tan_b_per_s: -0.002, azimuth_deg: 90}
target:
  elements:
    semi_major_axis_m: {value: 1787400, tolerance: 100}
    eccentricity: {value: 0.0196, tolerance: 1.0e-5}
design:
  objective: max_final_mass
  variables:
    - {name: t, bind: burns.1.duration_s, lower: 300, upper: 460}
    - {name: a, bind: guidance.phases.3.tan_a, lower: -3, upper: 5, scale: 0.1}
    - {name: el, bind: guidance.phases.2.elevation_deg.deg.2, lower: 0, upper: 90}
propagation:
  stop_at: cutoff
optimiser: {hops: 2, stop: 1, max_wall_s: 10}
)";

std::string base_text() {
  std::string y = base_yaml;
  y.replace(y.find("BODIES"), 6, src + "/configs/bodies");
  return y;
}

// Replaces `count` lines of the base from line `line` (1-based) by `text`.
std::string with_line(int line, const std::string& text, int count = 1) {
  std::string y = base_text();
  std::size_t b = 0;
  for (int i = 1; i < line; ++i) b = y.find('\n', b) + 1;
  std::size_t e = b;
  for (int i = 0; i < count; ++i) e = y.find('\n', e) + 1;
  return y.replace(b, e - 1 - b, text);
}

struct Bad {
  int line;          // the first line to replace
  std::string text;  // its replacement
  int at;            // the line the error names
  std::string key;
  std::string message;  // a part of the message
  int count = 1;        // lines replaced
};

const std::vector<Bad> bad_inputs{
    {25, "    - {name: t, bind: burns.1.throttle, lower: 0.1, upper: 1}", 25, "design.variables.1.bind",
     "'burns.1.throttle' is not a numeric quantity a design variable can bind"},
    {25, "    - {name: t, bind: burns.2.duration_s, lower: 300, upper: 460}", 25, "design.variables.1.bind",
     "burn '2' does not exist (burns are numbered 1..1)"},
    {25, "    - {name: t, bind: guidance.phases.1.tan_a, lower: 0, upper: 1}", 25, "design.variables.1.bind",
     "phase 1 steers 'vertical': tan_a belongs to steering linear_tangent"},
    {25, "    - {name: t, bind: guidance.phases.2.elevation_deg, lower: 0, upper: 90}", 25, "design.variables.1.bind",
     "elevation_deg of phase 2 is a programme: bind one node, guidance.phases.2.elevation_deg.deg.K"},
    {25, "    - {name: t, bind: guidance.phases.3.azimuth_deg.deg.1, lower: 0, upper: 90}", 25, "design.variables.1.bind",
     "azimuth_deg of phase 3 is a constant angle: bind guidance.phases.3.azimuth_deg"},
    {25, "    - {name: t, bind: guidance.phases.2.elevation_deg.deg.3, lower: 0, upper: 90}", 25, "design.variables.1.bind",
     "node '3' does not exist (nodes are numbered 1..2)"},
    {25, "    - {name: t, bind: guidance.phases.3.until_s, lower: 300, upper: 460}", 25, "design.variables.1.bind",
     "phase 3 has no until_s (the last phase lasts to the end)"},
    {25, "    - {name: t, bind: guidance.phases.1.elevation_deg, lower: 0, upper: 90}", 25, "design.variables.1.bind",
     "phase 1 (steering 'vertical') does not use elevation_deg"},
    {25, "    - {name: t, bind: vehicle.stages.1.isp_s, lower: 300, upper: 320}", 25, "design.variables.1.bind",
     "'vehicle.stages.1.isp_s' is not a numeric quantity"},
    {25, "    - {name: t, bind: vehicle.stages.1.vacuum_thrust_n, lower: 1000, upper: 20000}", 25, "design.variables.1.bind",
     "stage 1 gives thrust_n: bind vehicle.stages.1.thrust_n"},
    {25, "    - {name: t, bind: burns.1.duration_s, lower: 460, upper: 300}", 25, "design.variables.1.upper",
     "lower bound 460 must be less than upper bound 300"},
    {25, "    - {name: t, bind: burns.1.duration_s, lower: 300, upper: 400}", 25, "design.variables.1.bind",
     "value 410 is outside the bounds [300, 400]"},
    {25, "    - {name: t, bind: burns.1.duration_s, value: 500, lower: 300, upper: 460}", 25, "design.variables.1.value",
     "value 500 is outside the bounds [300, 460]"},
    {25, "    - {name: t, bind: burns.1.duration_s, lower: -1, upper: 460}", 25, "design.variables.1.lower",
     "must be > 0 (a burn duration), found -1"},
    {25, "    - {name: t, bind: burns.1.duration_s, lower: 300, upper: 460, scale: 0}", 25, "design.variables.1.scale",
     "must be > 0, found 0"},
    {25, "    - {name: t, bind: burns.1.duration_s, lowr: 300, upper: 460}", 25, "design.variables.1.lowr",
     "unknown key 'lowr'; did you mean 'lower'?"},
    {25, "    - {name: a, bind: burns.1.duration_s, lower: 300, upper: 460}", 26, "design.variables.2.name",
     "'a' names two design variables"},
    {26, "    - {name: b, bind: burns.1.duration_s, lower: 300, upper: 460}", 26, "design.variables.2.bind",
     "'burns.1.duration_s' is already bound by design variable 't'"},
    {27, "    - {name: el, bind: guidance.phases.1.until_s, value: 150, lower: 5, upper: 200}", 27, "design.variables.3.value",
     "phase 1 would end at 150 s, not before phase 2 at 100 s"},
    {23, "  objective: max_mass", 23, "design.objective", "unknown objective 'max_mass'"},
    {24, "  variables: []\n\n\n", 24, "design.variables", "needs at least one variable", 4},
    {22, "design:\n  objectiv: max_final_mass", 23, "design.objectiv", "unknown key 'objectiv'"},
    {20, "    semi_major_axis_m: {value: 1000, tolerance: 100}", 20, "target.elements.semi_major_axis_m.value",
     "must be > body.radius_m 1737400, found 1000"},
    {21, "    eccentricity: {value: 1.2, tolerance: 1.0e-5}", 21, "target.elements.eccentricity.value",
     "must be in [0, 1) (an ellipse), found 1.2"},
    {21, "    eccentricity: {value: 0.01, tolerance: 0}", 21, "target.elements.eccentricity.tolerance", "must be > 0, found 0"},
    {21, "    eccentricty: {value: 0.01, tolerance: 1}", 21, "target.elements.eccentricty",
     "unknown key 'eccentricty'; did you mean 'eccentricity'?"},
    {21, "    raan_deg: {value: 400, tolerance: 0.01}", 21, "target.elements.raan_deg.value",
     "must be in [-360, 360], found 400"},
    {21, "    inclination_deg: {value: 0.5}", 21, "target.elements.inclination_deg.tolerance", "missing required key"},
    {18, "target:\n  elements: {}\n\n", 19, "target.elements", "needs at least one element", 4},
    {18, "target: {periapsis_altitude_m: 15000, apoapsis_altitude_m: 85000, inclination_deg: 1}\n\n\n", 22,
     "target.elements", "missing required section (program mode constrains the final orbit by its elements)", 4},
    {18, "\n\n\n", 22, "target.elements",
     "missing required section (program mode constrains the final orbit by its elements)", 4},
    {17, "    - {name: lt, steering: linear_tangent, tan_b_per_s: -0.002, azimuth_deg: 90}", 17,
     "guidance.phases.3.tan_a", "missing required key"},
    {17, "    - {name: lt, steering: linear_tangent, tan_a: 0.7, tan_b_per_s: fast, azimuth_deg: 90}", 17,
     "guidance.phases.3.tan_b_per_s", "expected a number"},
    {17, "    - {name: lt, steering: linear_tangent, tan_a: 0.7}", 17, "guidance.phases.3.azimuth_deg",
     "missing required key"},
    {17, "    - {name: lt, steering: angles, tan_a: 0.7, elevation_deg: 10, azimuth_deg: 90}", 17,
     "guidance.phases.3.tan_a", "not used by steering 'angles'"},
    {29, "  stop_at: cutoff\n  end_time_s: 400", 30, "propagation.end_time_s",
     "not used with stop_at 'cutoff' (the end of the last burn)"},
    {29, "  stop_at: apoapsis", 29, "propagation.stop_at",
     "program mode (design) evaluates the final state at the end: stop_at time or cutoff, found 'apoapsis'"},
};

TEST(ProgramKeys, EveryBadInputStopsCheckAndRunWithFileLineAndKeyAndWritesNothing) {
  for (const Bad& b : bad_inputs) {
    for (const std::string cmd : {"check", "run"}) {
      TempDir cwd, logs;
      cwd.write("s.yaml", with_line(b.line, b.text, b.count));
      const CliRun r = run_in(cwd.dir(), cmd + " s.yaml" + (cmd == "check" ? "" : " --quiet --out out"), logs);
      const std::string where = "trajopt " + cmd + ": s.yaml:" + std::to_string(b.at) + ": " + b.key + ": ";
      EXPECT_EQ(r.code, 2) << cmd << " " << b.key << ": " << r.err;
      EXPECT_EQ(r.err.rfind(where, 0), 0u) << cmd << ": expected '" << where << "', got " << r.err;
      EXPECT_NE(r.err.find(b.message), std::string::npos) << cmd << ": expected '" << b.message << "' in " << r.err;
      EXPECT_EQ(r.out, "") << cmd;
      EXPECT_FALSE(std::filesystem::exists(cwd.dir() / "out")) << cmd << " wrote results for " << b.key;
    }
  }
}

TEST(ProgramKeys, CutoffIsNotAStopOfParameterModeInCheckAndRun) {
  for (const std::string cmd : {"check", "run"}) {
    TempDir cwd, logs;
    const CliRun r = run_in(cwd.dir(), cmd + " " + src + "/scenarios/mav_baseline.yaml --set propagation.stop_at=cutoff" +
                                           (cmd == "check" ? "" : " --quiet --out out"),
                            logs);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("propagation.stop_at: cutoff (the end of the last burn) needs an explicit-mode ascent"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(cwd.dir() / "out"));
  }
}

TEST(ProgramKeys, WhatCheckAcceptsRunAccepts) {
  // The base and the shipped program-mode scenarios: check exits 0, run optimises (0 or 1).
  for (const std::string& path : {std::string("BASE"), src + "/scenarios/earth/delta3_betts.yaml",
                                 src + "/scenarios/moon/lunar_ascent.yaml"}) {
    TempDir cwd, logs;
    const std::string file = path == "BASE" ? cwd.write("s.yaml", base_text()) : path;
    const CliRun c = run_in(cwd.dir(), "check " + file, logs);
    EXPECT_EQ(c.code, 0) << file << ": " << c.err;
    const CliRun r = run_in(cwd.dir(), "run " + file + " --quiet --out out --threads 1 --set optimiser.hops=1 --set optimiser.stop=1 "
                                       "--set optimiser.local_max_evaluations=20",
                            logs);
    EXPECT_TRUE(r.code == 0 || r.code == 1) << file << ": " << r.code << " " << r.err;
    for (const char* f : {"summary.csv", "parameters.csv", "trajectory.csv", "events.csv", "mbh_log.csv"})
      EXPECT_TRUE(std::filesystem::exists(cwd.dir() / "out" / f)) << file << ": " << f;
  }
}

TEST(ProgramKeys, ResolvedScenarioRoundTripsThroughCheck) {
  for (const std::string& path : {src + "/scenarios/earth/delta3_betts.yaml", src + "/scenarios/moon/lunar_ascent.yaml"}) {
    const Scenario s = load_scenario(path);
    ASSERT_TRUE(s.program_mode()) << path;
    TempDir dir;
    const Scenario back = load_scenario(dir.write("back.yaml", to_yaml(s)));
    EXPECT_TRUE(back == s) << path << "\n" << to_yaml(s) << "\n---\n" << to_yaml(back);
  }
}

TEST(ProgramKeys, BindingsResolveToTypedTargetsAndPrintBack) {
  TempDir dir;
  const Scenario s = load_scenario(dir.write("s.yaml", base_text()));
  ASSERT_TRUE(s.design);
  const auto& v = s.design->variables;
  ASSERT_EQ(v.size(), 3u);
  EXPECT_TRUE(std::holds_alternative<BurnDuration>(v[0].target));
  EXPECT_EQ(std::get<BurnDuration>(v[0].target).burn, 0u);
  EXPECT_TRUE(std::holds_alternative<TangentOffset>(v[1].target));
  EXPECT_EQ(std::get<TangentOffset>(v[1].target).phase, 2u);
  ASSERT_TRUE(std::holds_alternative<AngleNode>(v[2].target));
  const AngleNode n = std::get<AngleNode>(v[2].target);
  EXPECT_EQ(n.phase, 1u);
  EXPECT_EQ(n.node, 1u);
  EXPECT_EQ(n.field, AngleField::elevation);
  EXPECT_EQ(binding_key(v[0].target), "burns.1.duration_s");
  EXPECT_EQ(binding_key(v[1].target), "guidance.phases.3.tan_a");
  EXPECT_EQ(binding_key(v[2].target), "guidance.phases.2.elevation_deg.deg.2");
  // A value given in the design is written into the scenario (what propagate flies).
  const Scenario t = load_scenario(dir.write("t.yaml", with_line(25, "    - {name: t, bind: burns.1.duration_s, value: 420, lower: 300, upper: 460}")));
  EXPECT_EQ(t.burns[0].duration_s, 420.0);
  EXPECT_EQ(t.propagation.end_time_s, 420.0);  // stop_at cutoff: the end of the last burn
}

}  // namespace
}  // namespace trajopt::scenario

namespace trajopt::mission {
namespace {

TEST(ProgramDesign, BurnStartThrustAndASeparationThatFollowsAMovedBurn) {
  scenario::testing::TempDir dir;
  std::string y = R"(name: two
kind: ascent
include: BODIES/moon.yaml
atmosphere: {model: none}
launch: {latitude_deg: 0, longitude_deg: 0, altitude_m: 0}
vehicle:
  payload_kg: 100
  stages:
    - {name: s1, inert_kg: 500, propellant_kg: 2000, thrust_n: 20000, isp_s: 300}
    - {name: s2, inert_kg: 200, propellant_kg: 800, thrust_n: 5000, isp_s: 320}
burns:
  - {stage: 1, start_s: 0, duration_s: 100}
  - {stage: 2, start_s: 120, duration_s: 150}
guidance:
  phases:
    - {name: rise, until_s: 10, steering: vertical}
    - {name: lt, steering: linear_tangent, tan_a: 0.5, azimuth_deg: 90}
target:
  elements:
    eccentricity: {value: 0.01, tolerance: 0.001}
design:
  variables:
    - {name: t1, bind: burns.1.duration_s, lower: 50, upper: 110}
    - {name: s2, bind: burns.2.start_s, lower: 115, upper: 140}
    - {name: T2, bind: vehicle.stages.2.thrust_n, lower: 1000, upper: 9000}
propagation: {stop_at: cutoff}
)";
  y.replace(y.find("BODIES"), 6, std::string(TRAJOPT_SOURCE_DIR) + "/configs/bodies");
  const scenario::Scenario s = scenario::load_scenario(dir.write("s.yaml", y));
  ASSERT_TRUE(s.design);
  EXPECT_TRUE(std::holds_alternative<scenario::BurnStart>(s.design->variables[1].target));
  EXPECT_TRUE(std::holds_alternative<scenario::StageThrust>(s.design->variables[2].target));
  EXPECT_EQ(s.design->separation_follows_burns, std::vector<std::size_t>{0});
  const double x[3] = {110, 130, 9000};
  const scenario::Scenario c = program_scenario(s, x);
  EXPECT_EQ(c.burns[0].duration_s, 110.0);
  EXPECT_EQ(c.burns[1].start_s, 130.0);
  EXPECT_EQ(c.vehicle.stages[1].thrust_n, 9000.0);
  ASSERT_TRUE(c.vehicle.stages[0].separation_s);
  EXPECT_EQ(*c.vehicle.stages[0].separation_s, 110.0);  // follows the longer burn
  const auto cfg = ascent_config_explicit(c);
  EXPECT_EQ(cfg.end.end_time_s, 280.0);  // cutoff: 130 + 150 s
  // The point propagates; the burn of stage 2 at 9 kN runs dry after 800 kg / (9000 N / (g0 · 320 s)).
  const ProgramEvaluation ev = evaluate_program(s, x, false);
  EXPECT_TRUE(ev.failure.empty() || ev.failure.find("inconsistent") == std::string::npos) << ev.failure;
  // An infeasible order at a point is a failure of that point, not an exception.
  const double bad[3] = {110, 105, 5000};  // stage 2 ignites before stage 1 has burnt out
  const ProgramProblem p(s);
  const optimise::Evaluation e = p.evaluate(bad);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("inconsistent"), std::string::npos) << e.reason;
}

}  // namespace
}  // namespace trajopt::mission
