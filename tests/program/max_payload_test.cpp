// design.objective max_payload (docs/formulation.md §8): the lift-off mass is fixed, the payload is
// what the stages (inert a + b·propellant) and element groups leave of it. Checked against the
// rocket equation and vis-viva for a short burn from a circular orbit, and on the shipped lunar
// example against the max_final_mass optimum of the same vehicle.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "mission/program_optimisation.hpp"
#include "mission/program_problem.hpp"
#include "scenario/emit.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt {
namespace {

using scenario::testing::CliRun;
using scenario::testing::run_in;
using scenario::testing::TempDir;

const std::string src = TRAJOPT_SOURCE_DIR;

// A body rotating at the circular-orbit rate of the pad radius r = R + 100 km: at rest on the
// pad (equator) is a circular orbit. One stage, 1000 kg GLOM, inert 50 kg + 0.1 × propellant,
// burns prograde (local horizontal, east) at 100 g for a fraction of a second; the cutoff is the
// one design variable, the target the semi-major axis 2200 ± 0.1 km.
const char* circular_yaml = R"(name: circular
kind: ascent
body: {name: moonlet, mu_m3ps2: 4.9028e12, radius_m: 1737400, rotation_rate_radps: OMEGA}
atmosphere: {model: none}
launch: {latitude_deg: 0, longitude_deg: 0, altitude_m: 100000}
vehicle:
  initial_mass_kg: 1000
  stages:
    - {name: kick, inert_kg: 50, inert_per_propellant: 0.1, thrust_n: 1000000, isp_s: 300}
burns:
  - {stage: 1, start_s: 0, duration_s: 0.1}
guidance:
  phases:
    - {name: prograde, steering: angles, elevation_deg: 0, azimuth_deg: 90}
target:
  elements:
    semi_major_axis_m: {value: 2200000, tolerance: 100}
design:
  objective: max_payload
  variables:
    - {name: t_burn, bind: burns.1.duration_s, lower: 0.01, upper: 0.5, scale: 0.01}
propagation: {stop_at: cutoff}
integrator: {method: dopri87, tolerance: 1.0e-13, step_s: 0.001}
optimiser: {hops: 3, stop: 2, chains: 1, constraint_tolerance: 1.0e-7, xtol_rel: 1.0e-12, ftol_rel: 1.0e-14}
)";

mission::OptimisationControl one_thread() {
  mission::OptimisationControl c;
  c.threads = 1;
  c.record_best_trajectory = false;
  return c;
}

constexpr double mu = 4.9028e12, r_pad = 1737400.0 + 100000.0;

std::string circular_text() {
  std::string y = circular_yaml;
  char w[64];
  std::snprintf(w, sizeof w, "%.17g", std::sqrt(mu / (r_pad * r_pad * r_pad)));
  y.replace(y.find("OMEGA"), 5, w);
  return y;
}

TEST(MaxPayload, ShortBurnFromACircularOrbitGivesTheRocketEquationPayload) {
  TempDir d;
  const scenario::Scenario s = scenario::load_scenario(d.write("s.yaml", circular_text()));
  ASSERT_EQ(s.design->objective, scenario::Objective::max_payload);
  const mission::ProgramProblem p(s);
  const auto res = mission::optimise_program(s, one_thread());
  ASSERT_TRUE(res.assessment.feasible);
  const double payload = p.objective_kg(res.assessment.objective);
  EXPECT_NEAR(res.best.payload_kg, payload, 1e-9);
  // Independent: the least Δv that reaches a ≥ 2200 km − 100 m from the circular orbit (vis-viva),
  // its propellant from the rocket equation at the fixed GLOM, and the payload m0 − a − (1 + b) m_p.
  // The burn lasts 0.13 s (an arc of 1e-4 rad): its finite-burn loss is ~1e-8 of Δv.
  const double a_t = 2200000.0 - 100.0, v_c = std::sqrt(mu / r_pad);
  const double dv = std::sqrt(mu * (2.0 / r_pad - 1.0 / a_t)) - v_c;
  const double c = constants::g0 * 300.0;
  const double m_p = 1000.0 * (1.0 - std::exp(-dv / c));
  const double expected = 1000.0 - 50.0 - 1.1 * m_p;
  EXPECT_NEAR(dv, 129.45, 0.01) << "hand value";
  EXPECT_NEAR(payload, expected, 2e-4) << "m_p " << m_p;
  // The burn time is the propellant over the mass flow.
  EXPECT_NEAR(res.search.x[0], m_p / (1e6 / c), 1e-6);
}

TEST(MaxPayload, PayloadIsGlomLessStagesAndBoostersAtEveryPoint) {
  TempDir d;
  const scenario::Scenario s = scenario::load_scenario(d.write("s.yaml", circular_text()));
  const mission::ProgramProblem p(s);
  const double x = 0.2;
  const mission::ProgramEvaluation ev = p.program(&x, false);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  const double m_p = 1e6 / (constants::g0 * 300.0) * 0.2;
  EXPECT_NEAR(ev.payload_kg, 1000.0 - (50.0 + 1.1 * m_p), 1e-9);
  // What is left at cutoff is the payload and the stage's inert mass.
  EXPECT_NEAR(ev.final_mass_kg, ev.payload_kg + 50.0 + 0.1 * m_p, 1e-9);
  EXPECT_NEAR(p.evaluate(&x).objective * p.mass_reference_kg(), -ev.payload_kg, 1e-9);
}

TEST(MaxPayload, ShippedLunarExampleMatchesTheMaxFinalMassOptimumOfTheSameFlight) {
  // At a fixed GLOM and thrust the flight does not depend on how the mass is split: the best
  // payload burns exactly what the max_final_mass optimum burns, m_p = 4700 − m_f.
  const scenario::Scenario s = scenario::load_scenario(src + "/scenarios/moon/lunar_payload.yaml");
  const auto res = mission::optimise_program(s, one_thread());
  ASSERT_TRUE(res.assessment.feasible);
  const double payload = res.best.payload_kg;
  const scenario::Scenario f = scenario::load_scenario(src + "/scenarios/moon/lunar_ascent.yaml");
  const auto rf = mission::optimise_program(f, one_thread());
  ASSERT_TRUE(rf.assessment.feasible);
  const double m_p = 4700.0 - rf.best.final_mass_kg;
  EXPECT_NEAR(payload, 4700.0 - 1700.0 - 1.1 * m_p, 0.5) << "m_p " << m_p;
}

TEST(MaxPayload, ShippedExampleRoundTripsThroughCheck) {
  const scenario::Scenario s = scenario::load_scenario(src + "/scenarios/moon/lunar_payload.yaml");
  TempDir d;
  const std::string y = scenario::to_yaml(s);
  EXPECT_EQ(y.find("payload_kg"), std::string::npos);
  EXPECT_NE(y.find("objective: max_payload"), std::string::npos);
  EXPECT_TRUE(scenario::load_scenario(d.write("round.yaml", y)) == s);
}

TEST(MaxPayload, BadInputStopsCheckAndRunWithFileLineAndKey) {
  struct Bad {
    std::string from, to;  // a line of the circular scenario and its replacement
    int line;
    std::string key, message;
  };
  const std::vector<Bad> bad{
      {"  initial_mass_kg: 1000\n", "", 6, "vehicle.initial_mass_kg",
       "missing required key (design.objective max_payload fixes the lift-off mass)"},
      {"  initial_mass_kg: 1000", "  initial_mass_kg: 1000\n  payload_kg: 10", 8, "vehicle.payload_kg",
       "not used with design.objective max_payload: the payload is what initial_mass_kg leaves"},
      {"  objective: max_payload", "  objective: max_payloads", 19, "design.objective", "unknown objective 'max_payloads'"},
      // The start value's burn (0.1 s at 339.9 kg/s) needs 33.99 kg; 80 kg leave 80 − 50 − 3.399 = 26.60 kg.
      {"  initial_mass_kg: 1000", "  initial_mass_kg: 80", 7, "vehicle.initial_mass_kg",
       "initial_mass_kg 80 leaves 26.6"},
  };
  for (const Bad& b : bad) {
    std::string y = circular_text();
    y.replace(y.find(b.from), b.from.size(), b.to);
    for (const std::string cmd : {"check", "run"}) {
      TempDir cwd, logs;
      cwd.write("s.yaml", y);
      const CliRun r = run_in(cwd.dir(), cmd + " s.yaml" + (cmd == "check" ? "" : " --quiet --out out"), logs);
      const std::string where = "trajopt " + cmd + ": s.yaml:" + std::to_string(b.line) + ": " + b.key + ": ";
      EXPECT_EQ(r.code, 2) << cmd << " " << b.key << ": " << r.err;
      EXPECT_EQ(r.err.rfind(where, 0), 0u) << cmd << ": expected '" << where << "', got " << r.err;
      EXPECT_NE(r.err.find(b.message), std::string::npos) << cmd << ": " << r.err;
      EXPECT_FALSE(std::filesystem::exists(cwd.dir() / "out"));
    }
  }
}

}  // namespace
}  // namespace trajopt
