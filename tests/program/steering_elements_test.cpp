// The linear-tangent steering law against its closed form, and the element targets of program
// mode against a Kepler orbit built by hand (angles wrapped: RAAN −90.2° meets 269.8°).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/program_problem.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt::mission {
namespace {

constexpr double deg = constants::deg;

const char* vacuum_yaml = R"(name: lt
kind: ascent
include: BODIES/moon.yaml
body: {j2: 0}
atmosphere: {model: none}
launch: {latitude_deg: 20, longitude_deg: 30, altitude_m: 0}
vehicle:
  payload_kg: 100
  stages:
    - {name: s1, inert_kg: 500, propellant_kg: 1000, thrust_n: 15000, isp_s: 300}
burns:
  - {stage: 1, start_s: 0, duration_s: 150}
guidance:
  phases:
    - {name: rise, until_s: 10, steering: vertical}
    - {name: lt, steering: linear_tangent, tan_a: 0.8, tan_b_per_s: -0.004, azimuth_deg: 60}
target:
  elements:
    inclination_deg: {value: 30, tolerance: 0.1}
design:
  variables:
    - {name: b, bind: guidance.phases.2.tan_b_per_s, lower: -0.01, upper: 0.01, scale: 0.001}
propagation: {stop_at: cutoff}
)";

TEST(LinearTangent, ThrustDirectionIsTheClosedFormAtAGivenTime) {
  scenario::testing::TempDir dir;
  std::string y = vacuum_yaml;
  y.replace(y.find("BODIES"), 6, std::string(TRAJOPT_SOURCE_DIR) + "/configs/bodies");
  const scenario::Scenario s = scenario::load_scenario(dir.write("s.yaml", y));
  const ode::AscentSystem sys(ascent_config_explicit(s));
  // Some point above latitude 35°, longitude 50° at t = 60 s (50 s into the phase).
  const double lat = 35 * deg, lon = 50 * deg, r = 1737.4e3 + 20e3, t = 60.0, mass = 1200.0;
  const double x[7] = {r * std::cos(lat) * std::cos(lon), r * std::cos(lat) * std::sin(lon), r * std::sin(lat), 100, 200, 300, mass};
  const auto m = sys.initial_mode(t, x);
  ASSERT_EQ(m.phase, 1);
  double dx[7];
  sys.rhs(t, x, dx, m);
  // Gravity −μ r/|r|³ removed, the rest is the thrust acceleration T/m û.
  const double mu = s.body.mu_m3ps2;
  double a[3];
  for (int k = 0; k < 3; ++k) a[k] = dx[3 + k] + mu * x[k] / (r * r * r);
  // Closed form: θ = atan(0.8 − 0.004 · 50) = atan(0.6), ψ = 60°; N, E, U of (lat, lon).
  const double th = std::atan(0.6), psi = 60 * deg;
  const double U[3] = {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
  const double E[3] = {-std::sin(lon), std::cos(lon), 0.0};
  const double N[3] = {-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat)};
  for (int k = 0; k < 3; ++k) {
    const double u = std::cos(th) * (std::cos(psi) * N[k] + std::sin(psi) * E[k]) + std::sin(th) * U[k];
    EXPECT_NEAR(a[k], 15000.0 / mass * u, 1e-9) << k;
  }
  EXPECT_NEAR(dx[6], -15000.0 / (constants::g0 * 300.0), 1e-12);
}

// The state at periapsis of an orbit (a, e, i, Ω, ω) by the textbook perifocal unit vectors
// P (to periapsis) and Q (direction of motion there), not core/elements.hpp's conversion.
elements::KeplerElements elements_at_periapsis(double a, double e, double i, double raan, double argp, double mu) {
  const double cO = std::cos(raan), sO = std::sin(raan), cw = std::cos(argp), sw = std::sin(argp);
  const double ci = std::cos(i), si = std::sin(i);
  const Vec3<double> P{cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si};
  const Vec3<double> Q{-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si};
  const double rp = a * (1 - e), vp = std::sqrt(mu * (1 + e) / rp);
  return elements::kepler_from_cartesian(P * rp, Q * vp, mu);
}

TEST(ElementTargets, KeplerOrbitMeetsItsElementsWithAnglesWrapped) {
  const double mu = 3.986012e14;
  ProgramEvaluation ev;
  ev.propagated = ev.bound = true;
  ev.elements = elements_at_periapsis(24361140.0, 0.7308, 28.5 * deg, -90.2 * deg, 130.5 * deg, mu);
  EXPECT_NEAR(element_value(Element::raan, ev.elements, 269.8), 269.8, 1e-9);
  EXPECT_NEAR(element_value(Element::raan, ev.elements, -90.2), -90.2, 1e-9);
  EXPECT_NEAR(element_value(Element::arg_periapsis, ev.elements, -229.5), -229.5, 1e-9);
  EXPECT_NEAR(element_value(Element::semi_major_axis, ev.elements, 0), 24361140.0, 1e-6);
  EXPECT_NEAR(element_value(Element::eccentricity, ev.elements, 0), 0.7308, 1e-12);
  EXPECT_NEAR(element_value(Element::inclination, ev.elements, 0), 28.5, 1e-10);

  scenario::testing::TempDir dir;
  std::string y = vacuum_yaml;
  y.replace(y.find("BODIES"), 6, std::string(TRAJOPT_SOURCE_DIR) + "/configs/bodies");
  const std::string t = "    inclination_deg: {value: 30, tolerance: 0.1}";
  y.replace(y.find(t), t.size(),
            "    semi_major_axis_m: {value: 24361140, tolerance: 100}\n    eccentricity: {value: 0.7308, tolerance: 1e-5}\n"
            "    inclination_deg: {value: 28.5, tolerance: 0.01}\n    raan_deg: {value: 269.8, tolerance: 0.01}\n"
            "    arg_periapsis_deg: {value: 130.52, tolerance: 0.01}");
  const ProgramProblem p(scenario::load_scenario(dir.write("s.yaml", y)));
  const auto c = p.constraint_records(ev);
  ASSERT_EQ(c.size(), 10u);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_TRUE(c[k].satisfied()) << c[k].name << " " << c[k].value;
  // ω = 130.5° against 130.52 ± 0.01°: 0.01° short, normalised by 0.1°.
  EXPECT_EQ(c[9].name, "arg_periapsis_min");
  EXPECT_NEAR(c[9].violation(), 0.01, 1e-9);
  EXPECT_NEAR(c[9].normalised, 0.1, 1e-8);
  EXPECT_TRUE(c[8].satisfied());
  const optimise::Evaluation e = p.evaluation_of(ev);
  EXPECT_TRUE(e.ok);
  EXPECT_NEAR(optimise::constraint_violation(e), 0.1, 1e-8);
}

TEST(ProgramObjectives, EachObjectiveIsItsMassOverTheDryMassAtCutoff) {
  scenario::testing::TempDir dir;
  std::string y = vacuum_yaml;
  y.replace(y.find("BODIES"), 6, std::string(TRAJOPT_SOURCE_DIR) + "/configs/bodies");
  ProgramEvaluation ev;
  ev.propagated = ev.bound = true;
  ev.glom_kg = 1600;
  ev.final_mass_kg = 900;
  ev.dropped_kg = 50;
  const double m_ref = 100 + 500;  // payload + the last stage's inert mass
  for (const auto& [name, f] : std::vector<std::pair<std::string, double>>{
           {"max_final_mass", -900 / m_ref}, {"min_propellant", (1600 - 900 - 50) / m_ref}, {"min_glom", 1600 / m_ref}}) {
    const scenario::Scenario s = scenario::load_scenario(dir.write("s.yaml", y), {"design.objective=" + name});
    const ProgramProblem p(s);
    EXPECT_EQ(p.mass_reference_kg(), m_ref);
    EXPECT_NEAR(p.evaluation_of(ev).objective, f, 1e-15) << name;
  }
}

}  // namespace
}  // namespace trajopt::mission
