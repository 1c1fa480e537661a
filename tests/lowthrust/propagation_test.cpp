// VandenBroeck verification cases (docs/verification.md) from the real scenario files, through the
// `trajopt propagate` path: thrust without gravity against the analytic solutions (constant mass:
// the seed's Table 6.1 numbers; flowing mass: the rocket equation), zero-thrust Earth and
// Asteroid orbits against Kepler's equation, and the four propagators TSI-USM, TSI-Cartesian,
// RK-USM, RK-Cartesian (DOPRI8(7)) against each other after 10 years in every case.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "lowthrust_test_util.hpp"

namespace {

using namespace trajopt;
using lowthrust_testing::Final;
using lowthrust_testing::run_final;

constexpr double ten_years = 10 * 365.25 * 86400.0;

struct Method {
  const char* label;
  std::vector<std::string> sets;
};

// Every case is run with the four propagators at their scenario tolerance (1e-13).
const std::array<Method, 4> methods{{
    {"TSI-USM", {"integrator.method=tsi", "propagation.lowthrust.state=usm7"}},
    {"TSI-Cart", {"integrator.method=tsi", "propagation.lowthrust.state=cartesian"}},
    {"RK-USM", {"integrator.method=dopri87", "propagation.lowthrust.state=usm7"}},
    {"RK-Cart", {"integrator.method=dopri87", "propagation.lowthrust.state=cartesian"}},
}};

TEST(LowThrustNoGravity, ConstantMassMatchesSeedTable61) {
  // v = v0 + a t, d = v0 t + ½ a t², a = F/m = 0.15/2000 (seed eqs. 6.9/6.10, v0 = 1000 m/s, d0 = 0)
  const double a = 0.15 / 2000.0, t = ten_years;
  const double v_exact = 1000.0 + a * t, d_exact = 1000.0 * t + 0.5 * a * t * t;
  EXPECT_NEAR(v_exact, 24668.2, 1e-9);             // the seed's Table 6.1 values
  EXPECT_NEAR(d_exact, 4050133941600.0, 1e-3);
  for (const char* method : {"tsi", "dopri87"}) {
    SCOPED_TRACE(method);
    const Final f = run_final("lowthrust_no_gravity", {std::string("integrator.method=") + method});
    ASSERT_TRUE(f.ok) << f.message;
    EXPECT_EQ(f.t, t);
    EXPECT_NEAR(norm(f.v), v_exact, 1e-12 * v_exact);
    EXPECT_NEAR(norm(f.r), d_exact, 1e-12 * d_exact);
    EXPECT_NEAR(f.r.y, 0.0, 1e-6);  // the thrust keeps the direction of v0
    EXPECT_EQ(f.mass, 2000.0);
  }
}

TEST(LowThrustNoGravity, FlowingMassMatchesRocketEquation) {
  // ṁ = −F/(g0 Isp) = −q: m = m0 − q t, v = v0 + c ln(m0/m), c = g0 Isp (Tsiolkovsky),
  // d = v0 t + c (t − (m/q) ln(m0/m)) (∫ of v from 0 to t).
  const double c = constants::g0 * 3000.0, q = 0.15 / c, m0 = 2000.0, t = ten_years;
  const double m = m0 - q * t;
  const double v_exact = 1000.0 + c * std::log(m0 / m);
  const double d_exact = 1000.0 * t + c * (t - (m / q) * std::log(m0 / m));
  for (const char* method : {"tsi", "dopri87"}) {
    SCOPED_TRACE(method);
    const Final f = run_final("lowthrust_no_gravity", {std::string("integrator.method=") + method,
                                                       "propagation.lowthrust.spacecraft.constant_mass=false"});
    ASSERT_TRUE(f.ok) << f.message;
    EXPECT_NEAR(f.mass, m, 1e-12 * m0);
    EXPECT_NEAR(norm(f.v), v_exact, 1e-12 * v_exact);
    EXPECT_NEAR(norm(f.r), d_exact, 1e-12 * d_exact);
  }
}

// Kepler's equation at t from the scenario's initial elements (core/elements.hpp).
elements::CartesianState kepler_at(const scenario::Scenario& sc, double t) {
  const auto cfg = mission::lowthrust_config(sc);
  auto el = cfg.initial_elements;
  const double e = el.eccentricity, a = el.semi_major_axis_m;
  const double M0 = elements::mean_from_eccentric_anomaly(elements::eccentric_from_true_anomaly(el.true_anomaly_rad, e), e);
  el.true_anomaly_rad = elements::true_from_eccentric_anomaly(elements::solve_kepler(M0 + std::sqrt(cfg.mu / (a * a * a)) * t, e), e);
  return elements::cartesian_from_kepler(el, cfg.mu);
}

class ZeroThrust : public ::testing::TestWithParam<const char*> {};

TEST_P(ZeroThrust, TenYearsAgainstKepler) {
  const std::string name = GetParam();
  const auto sc = scenario::load_scenario(lowthrust_testing::scenario_path(name));
  const auto ref = kepler_at(sc, ten_years);
  for (const auto& m : methods) {
    SCOPED_TRACE(m.label);
    const Final f = run_final(name, m.sets);
    ASSERT_TRUE(f.ok) << f.message;
    const double dr = norm(f.r - ref.r), dv = norm(f.v - ref.v);
    std::printf("%-24s %-9s |dr| = %10.3e m  |dv| = %10.3e m/s  steps %lld\n", name.c_str(), m.label, dr, dv,
                static_cast<long long>(f.counters.steps));
    RecordProperty(std::string(m.label) + "_dr_m", std::to_string(dr));
    EXPECT_LT(dr, 1000.0);
    EXPECT_LT(dv, 1e-3);
    EXPECT_EQ(f.mass, 2000.0);  // no thrust, no mass flow
  }
}
INSTANTIATE_TEST_SUITE_P(Seed002, ZeroThrust, ::testing::Values("lowthrust_zero_thrust_earth", "lowthrust_zero_thrust_asteroid"));

class Agreement : public ::testing::TestWithParam<const char*> {};

TEST_P(Agreement, FourPropagatorsAgreeAfterTenYears) {
  const std::string name = GetParam();
  std::array<Final, 4> f;
  for (std::size_t i = 0; i < 4; ++i) {
    f[i] = run_final(name, methods[i].sets);
    ASSERT_TRUE(f[i].ok) << methods[i].label << ": " << f[i].message;
    EXPECT_EQ(f[i].t, ten_years);
  }
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = i + 1; j < 4; ++j) {
      const double dr = norm(f[i].r - f[j].r), dv = norm(f[i].v - f[j].v), dm = std::abs(f[i].mass - f[j].mass);
      std::printf("%-28s %-8s vs %-8s |dr| = %10.3e m  |dv| = %10.3e m/s  |dm| = %9.2e kg\n", name.c_str(),
                  methods[i].label, methods[j].label, dr, dv, dm);
      EXPECT_LT(dr, 1000.0) << methods[i].label << " vs " << methods[j].label;
      EXPECT_LT(dv, 1e-3) << methods[i].label << " vs " << methods[j].label;
      EXPECT_LT(dm, 1e-6) << methods[i].label << " vs " << methods[j].label;
    }
  for (std::size_t i = 0; i < 4; ++i)
    std::printf("%-28s %-8s steps %8lld  evaluations %9lld  m_f = %.9f kg\n", name.c_str(), methods[i].label,
                static_cast<long long>(f[i].counters.steps), static_cast<long long>(f[i].counters.rhs_evaluations),
                f[i].mass);
}
INSTANTIATE_TEST_SUITE_P(Seed002, Agreement,
                         ::testing::Values("lowthrust_zero_thrust_earth", "lowthrust_zero_thrust_asteroid",
                                           "lowthrust_tangential_earth", "lowthrust_normal_earth",
                                           "lowthrust_binormal_earth", "lowthrust_tangential_asteroid",
                                           "lowthrust_varying_earth"));

}  // namespace

namespace {
// integrator.atol_other reaches the steppers: at rtol 1e-14 the USM7 quaternion's tolerance
// (scale 1) is its absolute one, so a looser atol_other takes fewer steps, for TSI and DOPRI8(7).
TEST(LowThrustTolerances, AtolOtherGovernsTheUsmQuaternionBlock) {
  for (const char* method : {"tsi", "dopri87"}) {
    const std::vector<std::string> base{std::string("integrator.method=") + method, "integrator.tolerance=1e-14",
                                        "propagation.lowthrust.state=usm7"};
    auto with = [&](const char* atol) {
      auto sets = base;
      sets.push_back(std::string("integrator.atol_other=") + atol);
      return run_final("lowthrust_tangential_asteroid", sets);
    };
    const Final tight = with("1e-12"), loose = with("1e-9");
    ASSERT_TRUE(tight.ok) << tight.message;
    ASSERT_TRUE(loose.ok) << loose.message;
    EXPECT_LT(loose.counters.steps, tight.counters.steps) << method;
  }
}
}  // namespace
