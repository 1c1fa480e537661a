// Vacuum-form engines (docs/model.md §6): vacuum thrust and nozzle exit area, delivered thrust
// T_vac − p(h)·A_e at the fixed mass flow T_vac/(g0 Isp_vac). Checked against hand calculations
// on the pad, bit for bit against a plain engine in vacuum and with A_e = 0, and through the dual
// path of the right-hand side against the closed-form derivative.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/dual.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt {
namespace {

constexpr double g0 = constants::g0;
constexpr double mu = 3.986012e14, radius = 6378145.0;

// One stage on Betts' Earth with his exponential atmosphere; ENGINE is the stage's engine keys.
const char* base_yaml = R"(name: nozzle
kind: ascent
body: {name: earth, mu_m3ps2: 3.986012e14, radius_m: 6378145, rotation_rate_radps: 7.29211585e-5}
atmosphere:
  model: exponential
  exponential: {surface_density_kgpm3: 1.225, scale_height_m: 7200}
aerodynamics: {reference_area_m2: 4.0, cd: 0.5}
launch: {latitude_deg: 28.5, longitude_deg: 0, altitude_m: 0}
vehicle:
  payload_kg: 1000
  stages:
    - {name: s1, inert_kg: 5000, ENGINE}
burns:
  - {stage: 1, start_s: 0, duration_s: 120}
guidance:
  phases:
    - {until_s: 10, steering: vertical}
    - {steering: angles, elevation_deg: 60, azimuth_deg: 90}
propagation: {end_time_s: 150}
)";

const std::string plain = "thrust_n: 600000, isp_s: 280";
std::string vacuum(double area) {
  char b[128];
  std::snprintf(b, sizeof b, "vacuum_thrust_n: 600000, vacuum_isp_s: 280, nozzle_exit_area_m2: %.17g", area);
  return b;
}

scenario::Scenario load(const std::string& engine, std::vector<std::string> sets = {}) {
  std::string y = base_yaml;
  y.replace(y.find("ENGINE"), 6, engine);
  scenario::testing::TempDir d;
  return scenario::load_scenario(d.write("s.yaml", y), sets);
}

mission::PropagationReport fly(const scenario::Scenario& s) {
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  return mission::run_propagation(sys, s.integrator, 0.0, mission::to_state<ode::AscentSystem::N>(sys.initial_state()),
                                  s.propagation.end_time_s, 10.0, true);
}

TEST(Nozzle, PadThrustIsVacuumThrustLessPadPressureTimesExitAreaAtTheVacuumMassFlow) {
  const scenario::Scenario s = load(vacuum(1.5), {"atmosphere.exponential.reference_pressure_pa=101325"});
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const auto x0 = sys.initial_state();
  const auto m0 = sys.initial_mode(0.0, x0.data());
  // 600000 N − 101325 Pa × 1.5 m² = 448012.5 N.
  EXPECT_NEAR(sys.diagnose(0.0, x0.data(), m0).thrust_n, 448012.5, 1e-9 * 448012.5);
  std::array<double, 7> dx{};
  sys.rhs(0.0, x0.data(), dx.data(), m0);
  EXPECT_EQ(dx[6], -600000.0 / (g0 * 280.0)) << "the mass flow is the vacuum one";
  // Sensed acceleration on the pad (V_G = 0: no drag) is the delivered thrust over the mass.
  const Vec3<double> r{x0[0], x0[1], x0[2]};
  const Vec3<double> sensed = Vec3<double>{dx[3], dx[4], dx[5]} - models::gravity_acceleration(r, sys.config().body.gravity);
  EXPECT_NEAR(norm(sensed), 448012.5 / x0[6], 1e-12 * norm(sensed));
  // The effective Isp on the pad: T/(g0 ṁ) = 280 s × 448012.5/600000 = 209.07 s.
  EXPECT_NEAR(448012.5 / (g0 * -dx[6]), 209.0725, 1e-4);
}

TEST(Nozzle, ExponentialPressureDefaultsToHydrostaticOfTheBody) {
  // p0 = ρ0 g H, g = μ/R² = 3.986012e14/6378145² = 9.798278 m/s²: 1.225 · 9.798278 · 7200 = 86420.83 Pa;
  // p(h) = p0 exp(−h/H).
  const scenario::Scenario s = load(vacuum(1.5));
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  EXPECT_NEAR(sys.atmosphere().pressure(0.0, 0), 86420.83, 0.01);
  EXPECT_NEAR(sys.atmosphere().pressure(10e3, 0), 86420.83 * std::exp(-10e3 / 7200.0), 0.01);
  const auto x0 = sys.initial_state();
  EXPECT_NEAR(sys.diagnose(0.0, x0.data(), sys.initial_mode(0.0, x0.data())).thrust_n, 600000.0 - 1.5 * 86420.83, 0.02);
}

TEST(Nozzle, InVacuumTheVacuumFormIsThePlainEngineToTheLastBit) {
  const auto a = fly(load(vacuum(1.5), {"atmosphere.model=none"}));
  const auto b = fly(load(plain, {"atmosphere.model=none"}));
  ASSERT_TRUE(a.success() && b.success()) << a.message << b.message;
  ASSERT_EQ(a.final_x.size(), b.final_x.size());
  for (std::size_t i = 0; i < a.final_x.size(); ++i) EXPECT_EQ(a.final_x[i], b.final_x[i]) << i;
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) EXPECT_EQ(a.trajectory[i].thrust_n, b.trajectory[i].thrust_n) << i;
}

TEST(Nozzle, ZeroExitAreaIsTodaysAscentToTheLastBit) {
  const auto a = fly(load(vacuum(0.0)));
  const auto b = fly(load(plain));
  ASSERT_TRUE(a.success() && b.success()) << a.message << b.message;
  for (std::size_t i = 0; i < a.final_x.size(); ++i) EXPECT_EQ(a.final_x[i], b.final_x[i]) << i;
  // With an exit area the same burn delivers less: lower, slower, same mass.
  const auto c = fly(load(vacuum(1.5)));
  ASSERT_TRUE(c.success()) << c.message;
  EXPECT_NEAR(c.final_x[6], b.final_x[6], 1e-9) << "the same propellant (other steps: round-off)";
  EXPECT_LT(c.final_state.ground_speed_mps, b.final_state.ground_speed_mps - 10.0);
}

TEST(Nozzle, DualRightHandSideCarriesTheDerivativeOfTheBackPressure) {
  // On the pad with vertical thrust, ∂(a·r̂)/∂(r along r̂) = 2μ/r³ (gravity) + (p0/H)·A_e/m0 (the
  // pressure loss falls with altitude); V_G = 0, so drag (quadratic in V_G) contributes nothing.
  const scenario::Scenario s = load(vacuum(1.5), {"atmosphere.exponential.reference_pressure_pa=101325"});
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const auto x0 = sys.initial_state();
  const auto mode = sys.initial_mode(0.0, x0.data());
  using D = Dual<1>;
  const double rn = std::sqrt(x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2]);
  std::array<D, 7> x{}, dx{};
  for (int i = 0; i < 7; ++i) x[i] = D(x0[i]);
  for (int i = 0; i < 3; ++i) x[i].d[0] = x0[i] / rn;
  sys.rhs(D(0.0), x.data(), dx.data(), mode);
  double radial = 0;
  for (int i = 0; i < 3; ++i) radial += dx[3 + i].d[0] * x0[i] / rn;
  const double expected = 2 * mu / (rn * rn * rn) + 101325.0 / 7200.0 * 1.5 / x0[6];
  EXPECT_NEAR(radial, expected, 1e-9 * expected);
  EXPECT_NEAR(rn, radius, 1e-6);
}

TEST(Nozzle, TaylorIntegrationTracesTheBackPressure) {
  const auto tsi = fly(load(vacuum(1.5), {"integrator.method=tsi", "integrator.tolerance=1e-12", "aerodynamics.model=none"}));
  const auto rk_nodrag = fly(load(vacuum(1.5), {"integrator.tolerance=1e-12", "aerodynamics.model=none"}));
  ASSERT_TRUE(tsi.success() && rk_nodrag.success()) << tsi.message;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(tsi.final_x[i], rk_nodrag.final_x[i], 1e-3) << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(tsi.final_x[i], rk_nodrag.final_x[i], 1e-6) << i;
  EXPECT_NEAR(tsi.final_x[6], rk_nodrag.final_x[6], 1e-8);
}

}  // namespace
}  // namespace trajopt
