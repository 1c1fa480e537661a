// ORACLE: the hand-derived recurrence set of Petrovic-T for Cartesian case 2
// (eqs. 6.1–6.51, Table D.2) with its errata corrected (docs/model.md §12) —
//   E4  ĵ = (V_G × r)/‖V_G × r‖ (w_{4,16..18} = V_G × r), k̂ = î × ĵ;
//   E5  C_7 = C_2 C_6 − C_3 C_5 (w_{4,14}, not w_{4,16});
//   E6  drag numerator w_{4,35} = w_{27,19}/x_7;
//   E13 every product of series is a Cauchy product, constants enter at order 0 only
//       (w_{27,1}(0) = h = r − R_MOLA, in km, W1);
//   W2  the powers h^n by repeated Cauchy products (no power recurrence at h = 0)
// — coded directly with the elementary Jorba–Zou formulas (Petrovic-T eqs. 6.82–6.88),
// including the seeds' auxiliary equations x_8 = |r|², x_9 = x_8^{3/2} for gravity, must give the
// same Taylor coefficients as the tape traced from the model code, to round-off, up to order 30.
// Case: drag in one fixed C_D section (1.3 ≤ M < 2.5, linear) and temperature section 2 (5.04–
// 35.53 km, quadratic), the density polynomial exp(Σ P_i h^i), thrust with constant gimbal angles
// ε_T = 5°, ψ_T = 10° (the seeds' law relative to V_G), constant thrust and Isp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "integrators/taylor/taylor_system.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

constexpr int K = 30;
using Ser = std::array<double, K + 1>;

// ---- the elementary rules, at order k only (Petrovic-T eqs. 6.82–6.88) ----
double mul(const Ser& f, const Ser& g, int k) {  // eq. 6.83
  double s = 0;
  for (int j = 0; j <= k; ++j) s += f[j] * g[k - j];
  return s;
}
void div(Ser& w, const Ser& f, const Ser& g, int k) {  // eq. 6.84
  double s = f[k];
  for (int j = 1; j <= k; ++j) s -= g[j] * w[k - j];
  w[k] = s / g[0];
}
void sqrt_(Ser& w, const Ser& f, int k) {  // f^{1/2}: eq. 6.85 with α = 1/2
  if (k == 0) {
    w[0] = std::sqrt(f[0]);
    return;
  }
  double s = 0;
  for (int j = 0; j < k; ++j) s += (0.5 * k - j * 1.5) * f[k - j] * w[j];
  w[k] = s / (k * f[0]);
}
void exp_(Ser& w, const Ser& f, int k) {  // eq. 6.86
  if (k == 0) {
    w[0] = std::exp(f[0]);
    return;
  }
  double s = 0;
  for (int j = 0; j < k; ++j) s += (k - j) * w[j] * f[k - j];
  w[k] = s / k;
}

struct Oracle {
  // constants
  double mu, R, omega, S, gamma_r, thrust, mdot, cd0, cd1;
  std::vector<double> P, PT;  // ln ρ and T(h) polynomial coefficients (h in km)
  double cpce, cesp, se;      // cos ψ cos ε, cos ε sin ψ, sin ε
  // series: states X1..X9 and the auxiliary functions
  std::array<Ser, 10> X{};
  Ser w4_1{}, w4_2{}, w4_3{}, w4_9{}, w4_10{}, w4_11{}, w4_12{}, C1{}, C2{}, C3{}, w4_16{}, w4_17{}, w4_18{}, w4_19{},
      w4_20{}, C4{}, C5{}, C6{}, C7{}, C8{}, C9{}, w27_11{}, w27_12{}, w27_13{}, w27_13s{}, w27_14{}, w27_15{}, w27_16{},
      w27_17{}, w27_18{}, w27_19{}, w4_32{}, w4_33{}, w4_34{}, w4_35{}, w4_36{}, w4_37{}, w4_38{}, w4_39{}, w5_1{},
      w6_1{}, w9_0{}, w9_1{}, one{};
  std::array<Ser, 11> hp{};  // w_{27,n} = h^n, n = 1..10
  std::array<Ser, 10> U{};

  void run(const double* x0) {
    for (int i = 0; i < 7; ++i) X[static_cast<std::size_t>(i + 1)][0] = x0[i];
    X[8][0] = x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2];
    X[9][0] = std::pow(X[8][0], 1.5);
    one[0] = 1.0;
    for (int k = 0; k < K; ++k) {
      const auto c = [k](double v) { return k == 0 ? v : 0.0; };  // a constant's coefficient k (E13)
      // position, eq. 6.9 (w_{4,1..3})
      w4_1[k] = mul(X[1], X[1], k) + mul(X[2], X[2], k);
      w4_2[k] = w4_1[k] + mul(X[3], X[3], k);
      sqrt_(w4_3, w4_2, k);
      // ground velocity, eq. 6.13
      w4_9[k] = X[4][k] + omega * X[2][k];
      w4_10[k] = X[5][k] - omega * X[1][k];
      w4_11[k] = mul(w4_9, w4_9, k) + mul(w4_10, w4_10, k) + mul(X[6], X[6], k);
      sqrt_(w4_12, w4_11, k);
      // î, eq. 6.48
      div(C1, w4_9, w4_12, k);
      div(C2, w4_10, w4_12, k);
      div(C3, X[6], w4_12, k);
      // ĵ ∝ V_G × r (E4), eq. 6.49
      w4_16[k] = mul(w4_10, X[3], k) - mul(X[6], X[2], k);
      w4_17[k] = mul(X[6], X[1], k) - mul(w4_9, X[3], k);
      w4_18[k] = mul(w4_9, X[2], k) - mul(w4_10, X[1], k);
      w4_19[k] = mul(w4_16, w4_16, k) + mul(w4_17, w4_17, k) + mul(w4_18, w4_18, k);
      sqrt_(w4_20, w4_19, k);
      div(C4, w4_16, w4_20, k);
      div(C5, w4_17, w4_20, k);
      div(C6, w4_18, w4_20, k);
      // k̂ = î × ĵ, eq. 6.50 with E5
      C7[k] = mul(C2, C6, k) - mul(C3, C5, k);
      C8[k] = mul(C3, C4, k) - mul(C1, C6, k);
      C9[k] = mul(C1, C5, k) - mul(C2, C4, k);
      // drag group 27 (eq. 6.17 ff.), h in km (W1), powers by Cauchy products (W2)
      hp[1][k] = (w4_3[k] - c(R)) * 1e-3;
      for (int n = 2; n <= 10; ++n) hp[static_cast<std::size_t>(n)][k] = mul(hp[static_cast<std::size_t>(n - 1)], hp[1], k);
      w27_11[k] = c(P[0]);
      for (int n = 1; n < static_cast<int>(P.size()); ++n) w27_11[k] += P[static_cast<std::size_t>(n)] * hp[static_cast<std::size_t>(n)][k];
      exp_(w27_12, w27_11, k);  // ρ
      w27_13[k] = c(PT[0]);
      for (int n = 1; n < static_cast<int>(PT.size()); ++n) w27_13[k] += PT[static_cast<std::size_t>(n)] * hp[static_cast<std::size_t>(n)][k];
      w27_13s[k] = gamma_r * w27_13[k];
      sqrt_(w27_14, w27_13s, k);  // a = sqrt(γ R* T), eq. 6.20
      div(w27_15, w4_12, w27_14, k);  // M
      w27_16[k] = cd1 * w27_15[k] + c(cd0);  // C_D in the fixed section (eq. 6.21)
      w27_17[k] = mul(w4_12, w4_12, k);
      w27_18[k] = mul(w27_17, w27_16, k);
      w27_19[k] = 0.5 * S * mul(w27_18, w27_12, k);  // D
      // thrust, eqs. 6.24–6.29 (constant angles), drag with E6
      div(w4_32, one, X[7], k);
      w4_33[k] = thrust * w4_32[k];
      w4_34[k] = cpce * w4_33[k];
      div(w4_35, w27_19, X[7], k);
      w4_36[k] = w4_34[k] - w4_35[k];
      w4_37[k] = cesp * w4_33[k];
      w4_38[k] = se * w4_33[k];
      // gravity with the auxiliary equations x8, x9 (eqs. 6.6, 6.38)
      Ser mx1{}, mx2{}, mx3{};
      for (int j = 0; j <= k; ++j) {
        mx1[j] = -mu * X[1][j];
        mx2[j] = -mu * X[2][j];
        mx3[j] = -mu * X[3][j];
      }
      div(w4_39, mx1, X[9], k);
      div(w5_1, mx2, X[9], k);
      div(w6_1, mx3, X[9], k);
      // eq. 6.51 (products are Cauchy products, E13)
      U[4][k] = w4_39[k] + mul(w4_36, C1, k) + mul(w4_37, C4, k) - mul(w4_38, C7, k);
      U[5][k] = w5_1[k] + mul(w4_36, C2, k) + mul(w4_37, C5, k) - mul(w4_38, C8, k);
      U[6][k] = w6_1[k] + mul(w4_36, C3, k) + mul(w4_37, C6, k) - mul(w4_38, C9, k);
      U[1][k] = X[4][k];
      U[2][k] = X[5][k];
      U[3][k] = X[6][k];
      U[7][k] = c(-mdot);
      U[8][k] = 2.0 * (mul(X[1], X[4], k) + mul(X[2], X[5], k) + mul(X[3], X[6], k));
      w9_0[k] = mul(X[9], U[8], k);
      div(w9_1, w9_0, X[8], k);
      U[9][k] = 1.5 * w9_1[k];
      for (std::size_t n = 1; n <= 9; ++n) X[n][static_cast<std::size_t>(k + 1)] = U[n][static_cast<std::size_t>(k)] / (k + 1);
    }
  }
};

TEST(TsiOracle, SeedCartesianCase2RecurrencesGiveTheTapeCoefficients) {
  const auto s = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml");
  ode::AscentConfig cfg = mission::ascent_config_explicit(s);
  const double eps_deg = 5.0, psi_deg = 10.0;
  cfg.phases[1].law = models::SteeringLaw::gimbal;  // from 10 s: V_G ≠ 0 there
  cfg.phases[1].elevation = models::AngleProgram::constant(eps_deg);
  cfg.phases[1].azimuth = models::AngleProgram::constant(psi_deg);
  const ode::AscentSystem sys(cfg);

  // A state at 20 km altitude, |V_G| ≈ 430 m/s (M ≈ 2) at 40° above the horizontal, heading ≈ 45°.
  const double R = cfg.body.reference_radius_m, w = cfg.body.rotation_rate_radps;
  const double lat = 21.3 * constants::deg, lon = 74.8 * constants::deg, r0 = R + 20e3;
  const Vec3<double> up{std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
  const Vec3<double> east{-std::sin(lon), std::cos(lon), 0.0};
  const Vec3<double> north = cross(up, east);
  const double g = 40 * constants::deg, chi = 45 * constants::deg, vg = 430.0;
  const Vec3<double> r = up * r0;
  const Vec3<double> vgv = (north * std::cos(chi) + east * std::sin(chi)) * (vg * std::cos(g)) + up * (vg * std::sin(g));
  const Vec3<double> v = vgv + frames::rotation_velocity(r, w);
  const double x0[7] = {r.x, r.y, r.z, v.x, v.y, v.z, 160.0};
  const double t0 = 30.0;

  ode::AscentMode m = sys.initial_mode(t0, x0);
  ASSERT_EQ(m.phase, 1);
  ASSERT_EQ(m.burn, 0);
  ASSERT_EQ(m.atmosphere_section, 1);  // 5.04–35.53 km, quadratic temperature
  ASSERT_EQ(m.cd_segment, 3);          // 1.3 ≤ M < 2.5, linear C_D
  ASSERT_TRUE(m.drag_on);

  taylor::TaylorTape tape(taylor::record_tape(sys, m), 7, K);
  ASSERT_EQ(tape.expand(t0, x0), taylor::TaylorStatus::ok);

  Oracle o;
  o.mu = cfg.body.gravity.mu;
  o.R = R;
  o.omega = w;
  o.S = cfg.aerodynamics.reference_area_m2;
  o.gamma_r = sys.atmosphere().gamma_r();
  const auto& st = cfg.stages[static_cast<std::size_t>(cfg.burns[0].stage)];
  o.thrust = st.thrust_n;
  o.mdot = st.thrust_n / (constants::g0 * st.isp_s);
  const auto& tab = cfg.aerodynamics.drag_coefficient;
  o.cd1 = (tab.cd[3] - tab.cd[2]) / (tab.mach[3] - tab.mach[2]);
  o.cd0 = tab.cd[2] - o.cd1 * tab.mach[2];
  o.P = cfg.atmosphere.fit.log_density_coefficients;
  o.PT = cfg.atmosphere.fit.temperature_coefficients[1];
  const double e = eps_deg * constants::deg, p = psi_deg * constants::deg;
  o.cpce = std::cos(p) * std::cos(e);
  o.cesp = std::cos(e) * std::sin(p);
  o.se = std::sin(e);
  o.run(x0);

  // (1) per order, relative: a wrong formula shows as an O(1) difference at low order; the
  //     differences here grow smoothly ≈ 1.3× per order from 2e-16 (order 1) to 1.5e-10
  //     (order 30) — round-off of two equivalent but differently ordered computations (power sum
  //     vs Horner for the polynomials, x_9 = x_8^{3/2} vs r²·√r², …), amplified by the
  //     recurrences as usual for high-order coefficients;
  // (2) what a step sees: Σ_k |ΔX_i(k)| h^k for h = 10 s (a typical V2 step at order 20–30 in
  //     the atmosphere) relative to |x_i| + |ẋ_i| h.
  std::vector<double> rel(K + 1, 0.0);
  double worst_step = 0;
  const double h = 10.0;
  for (int i = 0; i < 7; ++i) {
    const double* c = tape.state_series(i);
    const Ser& q = o.X[static_cast<std::size_t>(i + 1)];
    double dstep = 0;
    for (int k = 0; k <= K; ++k) {
      const double d = std::fabs(c[k] - q[static_cast<std::size_t>(k)]);
      if (q[static_cast<std::size_t>(k)] != 0) rel[static_cast<std::size_t>(k)] = std::max(rel[static_cast<std::size_t>(k)], d / std::fabs(q[static_cast<std::size_t>(k)]));
      else EXPECT_EQ(c[k], 0.0) << "state " << i << " order " << k;
      dstep += d * std::pow(h, k);
    }
    worst_step = std::max(worst_step, dstep / (std::fabs(q[0]) + std::fabs(q[1]) * h));
  }
  std::printf("  oracle vs tape, max relative difference per order:");
  for (int k = 0; k <= K; ++k) std::printf("%s %d:%.1e", k % 8 == 0 ? "\n   " : "", k, rel[static_cast<std::size_t>(k)]);
  std::printf("\n  effect on a 10 s step: %.2e of |x| + |x'| h\n", worst_step);
  for (int k = 0; k <= K; ++k) {
    const double bound = k <= 2 ? 1e-14 : (k <= 10 ? 5e-13 : (k <= 20 ? 5e-12 : 5e-10));
    EXPECT_LE(rel[static_cast<std::size_t>(k)], bound) << "order " << k;
  }
  EXPECT_LT(worst_step, 1e-15);
}

}  // namespace
}  // namespace trajopt
