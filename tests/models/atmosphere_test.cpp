#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/test_dual.hpp"
#include "models/atmosphere.hpp"

namespace trajopt::models {
namespace {
using testing::Dual;

const Atmosphere& fit() {
  static const Atmosphere a;
  return a;
}
double T_at(double h_km) { return fit().temperature(h_km * 1e3, fit().section_at(h_km * 1e3)); }
double rho_at(double h_km) { return fit().density(h_km * 1e3, fit().section_at(h_km * 1e3)); }

TEST(MarsGramFit, SectionsAndBoundaries) {
  EXPECT_EQ(fit().num_sections(), 6);
  const auto b = fit().boundaries_m();
  ASSERT_EQ(b.size(), 5u);
  EXPECT_DOUBLE_EQ(b[0], 5040.0);
  EXPECT_DOUBLE_EQ(b[1], 35530.0);
  EXPECT_DOUBLE_EQ(b[2], 75070.0);
  EXPECT_DOUBLE_EQ(b[3], 170050.0);
  EXPECT_DOUBLE_EQ(b[4], 320000.0);
  EXPECT_EQ(fit().section_at(-600.0), 0);
  EXPECT_EQ(fit().section_at(5039.999), 0);
  EXPECT_EQ(fit().section_at(5040.0), 1);  // [b_k, b_{k+1})
  EXPECT_EQ(fit().section_at(100e3), 3);
  EXPECT_EQ(fit().section_at(320e3), 5);
  EXPECT_EQ(fit().lower_boundary_m(3), 75070.0);
  EXPECT_EQ(fit().upper_boundary_m(3), 170050.0);
  EXPECT_TRUE(std::isinf(fit().lower_boundary_m(0)));
  EXPECT_TRUE(std::isinf(fit().upper_boundary_m(5)));
}

TEST(MarsGramFit, TemperatureBoundaryValuesOfDigestTable) {
  // Boundary values of the full-precision fit (docs/model.md §4.1), each side of every boundary.
  struct Case { int sec; double h_km, T; };
  const Case cases[] = {{0, -0.6, 192.116}, {0, 5.04, 211.377},  {1, 5.04, 211.466},  {1, 35.53, 153.682},
                        {2, 35.53, 153.058}, {2, 75.07, 139.624}, {3, 75.07, 142.731}, {3, 170.05, 136.152},
                        {4, 200.0, 136.5},   {5, 400.0, 136.5}};
  // Tolerance 1e-3 K: the reference prints 3 decimals, and its "153.058" at 35.53 km is a
  // double-rounded 153.0575 (exact rational evaluation of the coefficients: 153.0574867).
  for (const auto& c : cases) EXPECT_NEAR(fit().temperature(c.h_km * 1e3, c.sec), c.T, 1e-3) << c.sec << " " << c.h_km;
  // Second method at tight tolerance: the naive power sum in long double, against Horner in double.
  const auto coeffs = MarsGramFitCoefficients::thesis_fit();
  for (const auto& c : cases) {
    if (c.sec > 3) continue;
    long double sum = 0, hp = 1, abs_sum = 0;
    for (double p : coeffs.temperature_coefficients[c.sec]) {
      sum += static_cast<long double>(p) * hp;
      abs_sum += std::abs(static_cast<long double>(p) * hp);
      hp *= static_cast<long double>(c.h_km);
    }
    // Higham's forward-error bound for Horner: γ_2n Σ|p_i h^i| (large in sections 3–4, whose
    // terms reach 1e5 K and cancel to ~140 K).
    const double n = static_cast<double>(coeffs.temperature_coefficients[c.sec].size());
    const double bound = 2.0 * n * 1.1102230246251565e-16 * static_cast<double>(abs_sum) + 1e-13;
    EXPECT_NEAR(fit().temperature(c.h_km * 1e3, c.sec), static_cast<double>(sum), bound) << c.sec << " " << c.h_km;
  }
  EXPECT_NEAR(fit().temperature(35.53e3, 2), 153.05748673632615, 1e-9);  // exact rational value
}

TEST(MarsGramFit, SanityValuesOfDigest) {
  // docs/model.md §4.5 sanity values, each to half a unit of its last printed digit.
  EXPECT_NEAR(T_at(-0.6), 192.12, 0.005);
  EXPECT_NEAR(T_at(0.0), 194.17, 0.005);
  EXPECT_NEAR(T_at(10.0), 201.33, 0.005);
  EXPECT_NEAR(T_at(50.0), 138.46, 0.005);
  auto a_at = [](double h_km) { return fit().speed_of_sound(h_km * 1e3, fit().section_at(h_km * 1e3)); };
  EXPECT_NEAR(a_at(-0.6), 223.06, 0.005);
  EXPECT_NEAR(a_at(0.0), 224.25, 0.005);
  EXPECT_NEAR(a_at(10.0), 228.35, 0.005);
  EXPECT_NEAR(a_at(50.0), 189.37, 0.005);
  struct Case { double h_km, rho, half_ulp; };
  const Case cases[] = {{-0.6, 1.6344e-2, 0.00005e-2}, {0, 1.5420e-2, 0.00005e-2}, {10, 6.292e-3, 0.0005e-3},
                        {20, 2.443e-3, 0.0005e-3},     {50, 7.030e-5, 0.0005e-5},  {80, 1.387e-6, 0.0005e-6},
                        {100, 8.41e-8, 0.005e-8},      {125, 1.966e-9, 0.0005e-9}, {150, 5.24e-11, 0.005e-11},
                        {200, 3.80e-13, 0.005e-13},    {250, 2.79e-14, 0.005e-14}, {300, 4.32e-15, 0.005e-15},
                        {320, 2.66e-15, 0.005e-15}};
  for (const auto& c : cases) EXPECT_NEAR(rho_at(c.h_km), c.rho, c.half_ulp) << c.h_km;
}

TEST(MarsGramFit, ContinuationAbove320km) {
  // Density continuous at 320 km, then exp(−(h − 320)/25 km) with T = 136.5 K (docs/model.md §4.1).
  const double r320 = fit().density(320e3, 4);
  EXPECT_NEAR(fit().density(320e3, 5), r320, 1e-14 * r320);
  EXPECT_NEAR(fit().density(345e3, 5), r320 * std::exp(-1.0), 1e-14 * r320);
  EXPECT_NEAR(fit().density(420e3, 5), r320 * std::exp(-4.0), 1e-14 * r320);
  EXPECT_DOUBLE_EQ(fit().temperature(500e3, 5), 136.5);
  // The raw fit grows without bound above its minimum at 320.3 km: this is why section 5 exists.
  EXPECT_GT(fit().density(400e3, 4), 1e100);
  EXPECT_LT(fit().density(320.3e3, 4), fit().density(319e3, 4));
  EXPECT_LT(fit().density(320.3e3, 4), fit().density(322e3, 4));
}

TEST(MarsGramFit, DualDerivativesMatchFiniteDifferences) {
  for (int sec = 0; sec < fit().num_sections(); ++sec) {
    const double lo = std::max(fit().lower_boundary_m(sec), -600.0);
    const double hi = std::min(fit().upper_boundary_m(sec), 400e3);
    const double h = 0.5 * (lo + hi);
    const Dual hd(h, 1.0);
    auto T = [&](double x) { return fit().temperature(x, sec); };
    auto L = [&](double x) { return fit().log_density(x, sec); };
    auto A = [&](double x) { return fit().speed_of_sound(x, sec); };
    EXPECT_NEAR(fit().temperature(hd, sec).d, testing::central_difference(T, h, 1.0), 1e-7) << sec;
    EXPECT_NEAR(fit().log_density(hd, sec).d, testing::central_difference(L, h, 1.0), 1e-9) << sec;
    EXPECT_NEAR(fit().speed_of_sound(hd, sec).d, testing::central_difference(A, h, 1.0), 1e-8) << sec;
    const Dual rd = fit().density(hd, sec);
    EXPECT_NEAR(rd.d, rd.v * fit().log_density(hd, sec).d, 1e-14 * std::abs(rd.d));
    EXPECT_DOUBLE_EQ(rd.v, fit().density(h, sec));
  }
}

TEST(ExponentialAtmosphere, ScaleHeight) {
  AtmosphereConfig c;
  c.kind = AtmosphereKind::exponential;
  c.exponential = {0.02, 11.1e3, 100.0, 210.0};
  const Atmosphere a(c);
  EXPECT_EQ(a.num_sections(), 1);
  EXPECT_NEAR(a.density(100.0, 0), 0.02, 1e-17);
  EXPECT_NEAR(a.density(100.0 + 11.1e3, 0), 0.02 / std::exp(1.0), 1e-16);
  EXPECT_NEAR(a.speed_of_sound(5e3, 0), std::sqrt(1.35 * 8.3144598 / 0.04334 * 210.0), 1e-12);
}

TEST(TabulatedAtmosphere, InterpolatesKnotsExactlyAndIsC1) {
  AtmosphereConfig c;
  c.kind = AtmosphereKind::tabulated;
  for (double hk = 6.0; hk <= 35.0; hk += 1.0) {  // inside fit section 2 (smooth quadratic T)
    c.table.altitude_m.push_back(hk * 1e3);
    c.table.temperature_k.push_back(fit().temperature(hk * 1e3, 1));
    c.table.density_kgpm3.push_back(fit().density(hk * 1e3, 1));
  }
  const Atmosphere a(c);
  const auto& t = c.table;
  ASSERT_EQ(a.num_sections(), static_cast<int>(t.altitude_m.size()) + 1);
  for (std::size_t i = 0; i < t.altitude_m.size(); ++i) {
    const double h = t.altitude_m[i];
    const int s = a.section_at(h);
    EXPECT_NEAR(a.temperature(h, s), t.temperature_k[i], 1e-10);
    EXPECT_NEAR(a.density(h, s), t.density_kgpm3[i], 1e-13 * t.density_kgpm3[i]);
    // C1: values and first derivatives agree from both adjacent sections at every knot.
    const Dual hd(h, 1.0);
    EXPECT_NEAR(a.temperature(hd, s - 1).v, a.temperature(hd, s).v, 1e-10);
    EXPECT_NEAR(a.log_density(hd, s - 1).v, a.log_density(hd, s).v, 1e-12);
    EXPECT_NEAR(a.log_density(hd, s - 1).d, a.log_density(hd, s).d, 1e-15);
    if (i > 0 && i + 1 < t.altitude_m.size()) {
      EXPECT_NEAR(a.temperature(hd, s - 1).d, a.temperature(hd, s).d, 1e-14);
    }
  }
  // Between knots it reproduces the smooth underlying fit (independent of the interpolant).
  for (double hk = 6.5; hk < 35.0; hk += 1.0) {
    const double h = hk * 1e3;
    EXPECT_NEAR(a.temperature(h, a.section_at(h)), fit().temperature(h, 1), 1e-3);
    EXPECT_NEAR(a.density(h, a.section_at(h)) / fit().density(h, 1), 1.0, 1e-4);
  }
  // Outside: T held, ln ρ continued linearly (C1 at the first knot for ln ρ).
  EXPECT_NEAR(a.temperature(0.0, 0), t.temperature_k.front(), 1e-12);
  EXPECT_LT(a.density(50e3, a.section_at(50e3)), t.density_kgpm3.back());
}

TEST(TabulatedAtmosphere, MonotoneDataGiveNoOvershoot) {
  AtmosphereConfig c;
  c.kind = AtmosphereKind::tabulated;
  c.table = {{0, 1000, 2000, 3000, 4000}, {200, 200, 150, 150, 140}, {1e-2, 9e-3, 2e-3, 1.9e-3, 1e-3}, {}};
  const Atmosphere a(c);
  for (double h = 0; h <= 4000; h += 10) {
    const double T = a.temperature(h, a.section_at(h));
    EXPECT_LE(T, 200.0 + 1e-12);
    EXPECT_GE(T, 140.0 - 1e-12);
    const double r1 = a.density(h, a.section_at(h)), r2 = a.density(h + 10, a.section_at(h + 10));
    EXPECT_LE(r2, r1 * (1 + 1e-14));
  }
}

TEST(Atmosphere, InvalidInputThrows) {
  AtmosphereConfig c;
  c.kind = AtmosphereKind::tabulated;
  c.table = {{0, 1000, 1000}, {200, 190, 180}, {1e-2, 9e-3, 8e-3}, {}};
  EXPECT_THROW(Atmosphere{c}, std::invalid_argument);
  c.table = {{0, 1000}, {200, -1}, {1e-2, 9e-3}, {}};
  EXPECT_THROW(Atmosphere{c}, std::invalid_argument);
  AtmosphereConfig e;
  e.kind = AtmosphereKind::exponential;
  e.exponential.scale_height_m = 0;
  EXPECT_THROW(Atmosphere{e}, std::invalid_argument);
}

// Ambient pressure of every model (docs/model.md §4.6).
TEST(AtmospherePressure, ExponentialIsTheClosedFormWithTheDensityScaleHeight) {
  AtmosphereConfig c;
  c.kind = AtmosphereKind::exponential;
  c.exponential = {1.225, 7200.0, 100.0, 0.0, 86420.0};
  const Atmosphere a(c);
  ASSERT_TRUE(a.has_pressure());
  for (double h : {100.0, 0.0, 5e3, 30e3, 120e3}) {
    const double closed = 86420.0 * std::exp(-(h - 100.0) / 7200.0);
    EXPECT_NEAR(a.pressure(h, 0), closed, 1e-14 * 86420.0) << h;
    EXPECT_NEAR(a.pressure(h, 0) / a.density(h, 0), 86420.0 / 1.225, 1e-9) << "p/ρ constant (isothermal)";
  }
  // dp/dh = −p/H through the dual path.
  const Dual hd(5e3, 1.0);
  EXPECT_NEAR(a.pressure(hd, 0).d, -a.pressure(5e3, 0) / 7200.0, 1e-12 * a.pressure(5e3, 0));
}

TEST(AtmospherePressure, LibraryDefaultIsHydrostaticOnMars) {
  // ρ0 g H with g = μ/R² = 4.2828314e13 / 3396000² = 3.713613 m/s²: 0.020 · 3.713613 · 11100 = 824.42 Pa.
  const ExponentialAtmosphereParams p;
  EXPECT_NEAR(p.pressure_pa, 824.42, 0.01);
}

TEST(AtmospherePressure, MarsGramFitIsTheIdealGasLaw) {
  // ρ(0) = 1.5420e-2 kg/m³, T(0) = c_0 = 194.1652 K, R* = 8.3144598/0.04334 = 191.842635 J/(kg K):
  // p = 1.5420e-2 · 191.842635 · 194.1652 = 574.4 Pa (Mars-GRAM's mean surface pressure is ~600 Pa).
  ASSERT_TRUE(fit().has_pressure());
  EXPECT_NEAR(fit().pressure(0.0, 0), 574.4, 0.2);
  const double rs = 8.3144598 / 0.04334;
  for (double hk : {-0.6, 3.0, 20.0, 50.0, 100.0, 200.0, 400.0}) {
    const double h = hk * 1e3;
    const int s = fit().section_at(h);
    EXPECT_NEAR(fit().pressure(h, s), rs * T_at(hk) * rho_at(hk), 1e-13 * fit().pressure(h, s)) << hk;
  }
}

TEST(AtmospherePressure, TableColumnIsInterpolatedMonotonelyAndOptional) {
  AtmosphereConfig c;
  c.kind = AtmosphereKind::tabulated;
  c.table = {{0, 1000, 2000, 3000}, {200, 200, 150, 150}, {1e-2, 9e-3, 2e-3, 1.9e-3}, {600, 520, 150, 140}};
  const Atmosphere a(c);
  ASSERT_TRUE(a.has_pressure());
  for (std::size_t i = 0; i < 4; ++i) {
    const double h = c.table.altitude_m[i];
    EXPECT_NEAR(a.pressure(h, a.section_at(h)), c.table.pressure_pa[i], 1e-12 * c.table.pressure_pa[i]);
  }
  for (double h = -500; h <= 4000; h += 10)
    EXPECT_LT(a.pressure(h + 10, a.section_at(h + 10)), a.pressure(h, a.section_at(h))) << h;
  c.table.pressure_pa.clear();
  EXPECT_FALSE(Atmosphere(c).has_pressure());
  EXPECT_THROW((void)Atmosphere(c).pressure(0.0, 1), std::logic_error);
  AtmosphereConfig v;
  v.kind = AtmosphereKind::none;
  const Atmosphere vac(v);
  EXPECT_TRUE(vac.has_pressure());
  EXPECT_EQ(vac.pressure(0.0, 0), 0.0);
}

TEST(Atmosphere, DynamicPressure) { EXPECT_DOUBLE_EQ(dynamic_pressure(0.02, 100.0 * 100.0), 100.0); }

}  // namespace
}  // namespace trajopt::models
