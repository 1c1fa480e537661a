// Environment models against closed forms: the exponential atmosphere and a constant C_D in the
// ascent ODE (drag in a known state; a vertical fall against the exact solution of its energy
// equation), the per-stage drag reference area, and the body presets against published values.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"

namespace trajopt {
namespace {

const std::string src = TRAJOPT_SOURCE_DIR;

// Earth-sized point mass with Betts' exponential atmosphere, C_D constant, no thrust.
ode::AscentConfig unpowered(double rotation_radps, double launch_altitude_m, double mass_kg, double cd, double area_m2) {
  ode::AscentConfig c;
  c.body.gravity.mu = 3.986012e14;
  c.body.gravity.reference_radius_m = 6378145.0;
  c.body.reference_radius_m = 6378145.0;
  c.body.rotation_rate_radps = rotation_radps;
  c.atmosphere.kind = models::AtmosphereKind::exponential;
  c.atmosphere.exponential = {1.225, 7200.0, 0.0, 0.0};  // no temperature: no Mach needed
  c.aerodynamics.drag_coefficient = models::DragCoefficientTable::constant(cd);
  c.aerodynamics.reference_area_m2 = area_m2;
  c.launch = {28.5, 0.0, launch_altitude_m};
  c.phases.push_back({"fall", 0.0, models::SteeringLaw::vertical, models::AngleProgram::constant(90),
                      models::AngleProgram::constant(0), std::nullopt});
  c.initial_mass_kg = mass_kg;
  c.end.stop_at_impact = false;
  c.end.end_time_s = 1e9;
  return c;
}

TEST(Environment, ExponentialDensityAndConstantCdInTheOdeMatchClosedForm) {
  const double m = 1500.0, cd = 0.5, S = 4 * constants::pi, w = 7.29211585e-5;
  const ode::AscentSystem sys(unpowered(w, 0.0, m, cd, S));
  // A known state: 12.3 km up at 28.5° N, moving at 800 m/s inertial in a skewed direction.
  const double R = 6378145.0, h = 12.3e3, lat = 28.5 * constants::deg;
  const std::array<double, 7> x{(R + h) * std::cos(lat), 0.0, (R + h) * std::sin(lat), 300.0, 650.0, 370.0, m};
  const auto mode = sys.initial_mode(0.0, x.data());
  EXPECT_FALSE(sys.atmosphere().has_speed_of_sound());
  EXPECT_EQ(sys.num_switches(mode), 0);  // one atmosphere section, one C_D segment, no impact
  std::array<double, 7> dx{};
  sys.rhs(0.0, x.data(), dx.data(), mode);
  // Closed form: a = −μ r/r³ − ½ ρ0 e^(−h/H) C_D S |v_r| v_r / m, v_r = v − ω × r.
  const double r = R + h, rho = 1.225 * std::exp(-h / 7200.0);
  const double vr[3] = {x[3] + w * x[1], x[4] - w * x[0], x[5]};
  const double vrn = std::sqrt(vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2]);
  for (int i = 0; i < 3; ++i) {
    const double expected = -3.986012e14 * x[i] / (r * r * r) - 0.5 * rho * cd * S * vrn * vr[i] / m;
    EXPECT_NEAR(dx[3 + i], expected, 1e-13 * std::abs(expected) + 1e-15) << i;
  }
  EXPECT_EQ(dx[6], 0.0);
  // Diagnostics: q = ½ ρ |v_r|², drag = q C_D S, Mach undefined → 0.
  const auto d = sys.diagnose(0.0, x.data(), mode);
  EXPECT_NEAR(d.dynamic_pressure_pa, 0.5 * rho * vrn * vrn, 1e-9 * d.dynamic_pressure_pa);
  EXPECT_NEAR(d.drag_n, 0.5 * rho * vrn * vrn * cd * S, 1e-9 * d.drag_n);
  EXPECT_EQ(d.mach, 0.0);
}

// Composite 5-point Gauss–Legendre quadrature of f over [a, b].
template <class F>
double gauss_legendre(F f, double a, double b, int panels) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  static const double wt[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  double s = 0;
  const double h = (b - a) / panels;
  for (int p = 0; p < panels; ++p) {
    const double c = a + (p + 0.5) * h;
    for (int i = 0; i < 5; ++i) s += wt[i] * f(c + 0.5 * h * x[i]);
  }
  return s * 0.5 * h;
}

TEST(Environment, VerticalFallInAnExponentialAtmosphereMatchesTheExactEnergySolution) {
  // Non-rotating body, dropped from rest at h0 = 40 km: the motion is radial, and u = v² obeys
  // the LINEAR equation du/dh = −2 g(h) + 2 k ρ(h) u (g = μ/(R+h)², k = C_D S/(2m)), whose
  // solution is u(h) = e^{P(h)} [∫_h^{h0} 2 g(s) e^{−P(s)} ds] with P(h) = −2 k ρ0 H e^{−h/H}:
  // one quadrature, independent of any ODE integrator.
  const double m = 100.0, cd = 1.0, S = 0.5, h0 = 40e3, mu = 3.986012e14, R = 6378145.0;
  const ode::AscentSystem sys(unpowered(0.0, h0, m, cd, S));
  const double k = cd * S / (2 * m), H = 7200.0, rho0 = 1.225;
  auto P = [&](double h) { return -2 * k * rho0 * H * std::exp(-h / H); };
  for (double t_end : {40.0, 90.0, 200.0}) {
    scenario::Integrator in;  // RKF7(8) at 1e-10
    in.rtol = 1e-12;
    const auto rep = mission::run_propagation(sys, in, 0.0, mission::to_state<ode::AscentSystem::N>(sys.initial_state()), t_end, 0.0, false);
    ASSERT_TRUE(rep.success()) << rep.message;
    const auto& x = rep.final_x;
    const double r = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), h = r - R;
    const double v = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]);
    const double radial = (x[0] * x[3] + x[1] * x[4] + x[2] * x[5]) / r;
    EXPECT_NEAR(radial, -v, 1e-9 * v);  // straight down
    const double integral =
        gauss_legendre([&](double s) { return 2 * mu / ((R + s) * (R + s)) * std::exp(-P(s)); }, h, h0, 4000);
    const double v_exact = std::sqrt(std::exp(P(h)) * integral);
    EXPECT_NEAR(v, v_exact, 1e-8 * v_exact) << "t=" << t_end << " h=" << h;
    if (t_end == 200.0) {
      // Closed-form limit: low down the fall is quasi-steady at the local terminal speed, which
      // decreases as ρ grows: dv/dt ≈ −v²/(2H), so k ρ v² = g + v²/(2H) and
      // v = sqrt(g / (k ρ(h) − 1/(2H))) (2 % above sqrt(g/(kρ)) here).
      const double g = mu / (r * r), v_qs = std::sqrt(g / (k * rho0 * std::exp(-h / H) - 0.5 / H));
      EXPECT_NEAR(v / v_qs, 1.0, 2e-3) << "h=" << h;
    }
  }
}

TEST(Environment, DragAreaIsTheLowestAttachedStagesAfterSeparation) {
  ode::AscentConfig c = unpowered(0.0, 0.0, 300.0, 0.5, 2.0);
  models::Stage s1, s2;
  s1.name = "s1";
  s1.isp_s = 300;
  s1.inert_mass_kg = 100;
  s1.reference_area_m2 = 3.0;
  s2.name = "s2";
  s2.isp_s = 300;
  s2.inert_mass_kg = 50;  // no own area: the vehicle's 2 m² once stage 1 is gone
  c.stages = {s1, s2};
  c.separations = {{0, 10.0}};
  const ode::AscentSystem sys(c);
  const std::array<double, 7> x{6378145.0 + 5e3, 0, 0, 0, 400, 0, 300.0};
  const auto before = sys.initial_mode(5.0, x.data());
  const auto after = sys.initial_mode(15.0, x.data());
  EXPECT_EQ(sys.reference_area_m2(before), 3.0);
  EXPECT_EQ(sys.reference_area_m2(after), 2.0);
  EXPECT_NE(sys.tape_key(before), sys.tape_key(after));
  std::array<double, 7> d1{}, d2{};
  sys.rhs(5.0, x.data(), d1.data(), before);
  sys.rhs(15.0, x.data(), d2.data(), after);
  const double g = -3.986012e14 / std::pow(6378145.0 + 5e3, 2);
  EXPECT_NEAR((d1[4]) / (d2[4]), 3.0 / 2.0, 1e-12);  // drag along −y only, ∝ area
  EXPECT_NEAR(d1[3], g, 1e-12 * std::abs(g));
}

TEST(Environment, CdMachTableNeedsASpeedOfSound) {
  ode::AscentConfig c = unpowered(0.0, 0.0, 300.0, 0.5, 2.0);
  c.aerodynamics.drag_coefficient = {};  // the default C_D(M) table
  EXPECT_THROW(ode::AscentSystem{c}, std::invalid_argument);
  c.atmosphere.exponential.temperature_k = 250.0;
  EXPECT_NO_THROW(ode::AscentSystem{c});
}

// ---- body presets -----------------------------------------------------------------------------

scenario::Body preset(const std::string& name) {
  scenario::testing::TempDir dir;
  const std::string f = dir.write("b.yaml", "name: b\nkind: falling_body\ninclude: " + src + "/configs/bodies/" + name +
                                                ".yaml\npropagation:\n  end_time_s: 1\n  falling_body: {g_mps2: 1}\n");
  return scenario::load_scenario(f).body;
}

TEST(Bodies, PresetsHoldThePublishedConstants) {
  // Earth: IERS Conventions (2010) TN 36 Tables 1.1/1.2, WGS 84.
  const auto e = preset("earth");
  EXPECT_EQ(e.name, "earth");
  EXPECT_EQ(e.mu_m3ps2, 3.986004418e14);
  EXPECT_EQ(e.radius_m, 6378137.0);
  EXPECT_EQ(e.rotation_rate_radps, 7.292115e-5);
  EXPECT_EQ(e.j2, 1.0826359e-3);
  EXPECT_NEAR(e.rotation_rate_radps, 2 * constants::pi / 86164.0905, 1e-11);  // sidereal day
  // Moon: DE430 GM, IAU mean radius, sidereal month 27.321661 d, fact-sheet J2.
  const auto m = preset("moon");
  EXPECT_EQ(m.mu_m3ps2, 4.902800066e12);
  EXPECT_EQ(m.radius_m, 1737.4e3);
  EXPECT_NEAR(m.rotation_rate_radps, 2 * constants::pi / (27.321661 * 86400), 1e-13);
  EXPECT_EQ(m.j2, 202.7e-6);
  // Mars: MRO110B2 GM, MOLA sphere, IAU W-dot 350.89198226 deg/day, fact-sheet J2.
  const auto a = preset("mars");
  EXPECT_EQ(a.mu_m3ps2, 4.28283744e13);
  EXPECT_EQ(a.radius_m, 3396.0e3);
  EXPECT_NEAR(a.rotation_rate_radps, 350.89198226 * constants::deg / 86400, 1e-12);
  EXPECT_EQ(a.j2, 1960.45e-6);
  // Surface gravity μ/R² against the fact sheets' values (Earth 9.798 m/s² at the equator
  // without rotation, Moon 1.62, Mars 3.71 at the reference sphere).
  EXPECT_NEAR(e.mu_m3ps2 / (e.radius_m * e.radius_m), 9.798, 0.001);
  EXPECT_NEAR(m.mu_m3ps2 / (m.radius_m * m.radius_m), 1.62, 0.005);
  EXPECT_NEAR(a.mu_m3ps2 / (a.radius_m * a.radius_m), 3.71, 0.005);
}

}  // namespace
}  // namespace trajopt
