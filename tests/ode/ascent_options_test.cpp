#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

#include "core/constants.hpp"
#include "core/test_dual.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "ode/rk4_driver.hpp"
#include "ode/verification_cases.hpp"
#include "scenario/load.hpp"
#include "support/counting_allocator.hpp"

// Counting global allocator for this test binary (tests/support/counting_allocator.hpp): proves the
// RHS and switching functions do not allocate (no heap in the inner loop).

namespace trajopt::ode {
namespace {
using State = std::array<double, 7>;
using testing::Dual;

TEST(AscentOptions, RhsAndSwitchingDoNotAllocate) {
  const AscentSystem sys(verification::mav_two_stage_gravity_turn());
  State x = sys.initial_state();
  x[2] += 30e3;
  x[3] += 500.0;
  const auto m = sys.initial_mode(20.0, x.data());
  State dx{};
  std::array<double, AscentSystem::max_switches> g{};
  trajopt::testing_support::allocation_count = 0;
  trajopt::testing_support::counting_allocations = true;
  double acc = 0;
  for (int i = 0; i < 1000; ++i) {
    sys.rhs(20.0 + 1e-3 * i, x.data(), dx.data(), m);
    sys.switching(20.0, x.data(), m, g.data());
    acc += dx[3] + g[0] + sys.next_time_event(20.0, m) + sys.num_switches(m);
  }
  trajopt::testing_support::counting_allocations = false;
  EXPECT_TRUE(std::isfinite(acc));
  EXPECT_EQ(trajopt::testing_support::allocation_count, 0);
}

TEST(AscentOptions, RestartableStageAndReducedThrustPhase) {
  auto cfg = verification::mav_two_stage_gravity_turn();
  cfg.burns = {{0, 0.0, 70.0}, {1, 480.0, 20.0}, {1, 510.0, 30.0}};  // stage 2 restarts
  cfg.phases[1].thrust_n = 4000.0;  // reduced thrust during the pitch programme (T_T1)
  const AscentSystem sys(cfg);
  const std::vector<double> ev{10.0, 70.0, 480.0, 500.0, 510.0, 530.0, 540.0, 600.0};  // 530: phase start
  EXPECT_EQ(sys.time_events(), ev);
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.02, 1e9);
  ASSERT_TRUE(res.terminated);
  const double c = constants::g0 * 328.6;
  EXPECT_NEAR(res.x[6], 227.0 - (10 * 5300.0 + 60 * 4000.0) / c - 25.0 - 50 * 2700.0 / c, 1e-9);
  int ignitions = 0;
  for (const auto& e : res.events) ignitions += e.name.find("ignition") != std::string::npos;
  EXPECT_EQ(ignitions, 2);  // 480 s and the restart at 510 s (lift-off is the initial mode)
}

TEST(AscentOptions, DelayedDragStartMakesThePadDifferentiable) {
  auto cfg = verification::mav_open_loop();
  cfg.drag_start_s = 1e-3;
  const AscentSystem sys(cfg);
  EXPECT_EQ(sys.time_events().front(), 1e-3);
  const State x = sys.initial_state();
  const auto m = sys.initial_mode(0.0, x.data());
  EXPECT_FALSE(m.drag_on);
  // Dual-number (Taylor-like) evaluation at V_G = 0 is finite when drag is off: the vertical
  // law never touches |V_G|, whose derivative is singular there.
  std::array<Dual, 7> xd, dd;
  for (int i = 0; i < 7; ++i) xd[i] = Dual(x[i], i == 3 ? 1.0 : 0.0);
  sys.rhs(Dual(0.0, 1.0), xd.data(), dd.data(), m);
  for (const auto& d : dd) EXPECT_TRUE(std::isfinite(d.v) && std::isfinite(d.d));
  auto mm = m;
  State y = x;
  const auto act = sys.on_time_event(1e-3, y.data(), mm);
  EXPECT_TRUE(mm.drag_on);
  EXPECT_EQ(event_text(sys, act).name, "drag_on");
}

TEST(AscentOptions, ApoapsisAlreadyPassedAtLastBurnout) {
  auto cfg = verification::mav_open_loop();
  cfg.burns = {{0, 0.0, 3.0}, {0, 25.0, 0.5}};  // a hop; the second pulse fires while descending
  cfg.end.end_time_s = 1e4;
  cfg.end.stop_at_apoapsis = true;
  const AscentSystem sys(cfg);
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.01, 1e9);
  ASSERT_TRUE(res.terminated);
  EXPECT_DOUBLE_EQ(res.t, 25.5);
  EXPECT_NE(res.events.back().name.find("apoapsis"), std::string::npos);
  EXPECT_NE(res.events.back().detail.find("already descending"), std::string::npos);
}

TEST(AscentOptions, ExponentialAtmosphereAndJ2) {
  auto cfg = verification::mav_open_loop();
  cfg.atmosphere.kind = models::AtmosphereKind::exponential;
  cfg.body.gravity.use_j2 = true;
  const AscentSystem sys(cfg);
  EXPECT_EQ(sys.atmosphere().num_sections(), 1);
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.02, 1e9);
  ASSERT_TRUE(res.terminated);
  for (const auto& e : res.events) EXPECT_NE(e.name, "altitude_section");
  EXPECT_GT(sys.altitude(res.x.data()), 10e3);
}

TEST(AscentOptions, SwitchingFunctionDerivativesMatchFiniteDifferences) {
  auto cfg = verification::mav_two_stage_gravity_turn();
  cfg.end.stop_at_apoapsis = true;
  const AscentSystem sys(cfg);
  const auto base = sys.initial_state();
  State x = base;
  for (int i = 0; i < 3; ++i) x[i] *= (constants::mars::reference_radius + 20e3) / (constants::mars::reference_radius - 600.0);
  x[3] += 300.0;
  x[4] -= 200.0;
  auto m = sys.initial_mode(550.0, x.data());  // final coast: apoapsis switch present
  ASSERT_TRUE(m.coast_to_apoapsis);
  const int n = sys.num_switches(m);
  // Two altitude boundaries (20 km: section 1), two C_D knots (1.3 < M < 2.5), impact, apoapsis.
  EXPECT_EQ(m.atmosphere_section, 1);
  EXPECT_EQ(m.cd_segment, 3);
  EXPECT_EQ(n, 6);
  for (int comp = 0; comp < 6; ++comp) {
    std::array<Dual, 7> xd;
    for (int i = 0; i < 7; ++i) xd[i] = Dual(x[i], i == comp ? 1.0 : 0.0);
    std::array<Dual, AscentSystem::max_switches> gd;
    sys.switching(Dual(550.0), xd.data(), m, gd.data());
    for (int k = 0; k < n; ++k) {
      auto f = [&](double s) {
        State y = x;
        y[comp] = s;
        std::array<double, AscentSystem::max_switches> g{};
        sys.switching(550.0, y.data(), m, g.data());
        return g[k];
      };
      const double h = comp < 3 ? 1.0 : 1e-3;
      const double fd = testing::central_difference(f, x[comp], h);
      EXPECT_NEAR(gd[k].d, fd, 1e-7 * std::max(1.0, std::abs(fd))) << comp << " " << k;
    }
  }
}

TEST(AscentOptions, TapeKeyIgnoresTimeEventBookkeeping) {
  const AscentSystem sys(verification::mav_two_stage_gravity_turn());
  const auto x = sys.initial_state();
  auto a = sys.initial_mode(0.0, x.data());
  auto b = a;
  b.next_event = 3;
  EXPECT_EQ(sys.tape_key(a), sys.tape_key(b));
  b.cd_segment = 2;
  EXPECT_NE(sys.tape_key(a), sys.tape_key(b));
  EXPECT_FALSE(sys.above_fit_limit(a));
  a.atmosphere_section = 5;
  EXPECT_TRUE(sys.above_fit_limit(a));
}

// ---- propagations checked against formulas typed from docs/model.md -----------------------

// docs/model.md §4.1, full precision P0 … P10 of ln ρ = Σ P_i h^i (h in km MOLA, ρ in kg/m³).
constexpr long double kLogDensityP[11] = {-4.172119763435839L,     -0.096179484326282L,     1.413771036602e-3L,
                                          -9.603504536940288e-5L,  2.272923177465556e-6L,   -2.883775814622154e-8L,
                                          2.145912177247706e-10L,  -9.620258504409526e-13L, 2.558809216119519e-15L,
                                          -3.724118893425651e-18L, 2.287447109373264e-21L};
long double log_density_poly10(long double h_km) {
  long double s = 0;
  for (int i = 10; i >= 0; --i) s = s * h_km + kLogDensityP[i];
  return s;
}
long double abs_log_density_terms(long double h_km) {  // Σ|P_i h^i|
  long double s = 0, hp = 1;
  for (int i = 0; i <= 10; ++i, hp *= h_km) s += std::abs(kLogDensityP[i] * hp);
  return s;
}

TEST(AscentPropagation, BaselineNominalAbove320kmUsesTheExponentialContinuation) {
  // scenarios/mav_baseline.yaml at its nominal parameters coasts to an apoapsis of ~430 km
  // (measured 429.6 km, 686 one-second rows above 320 km), through the end of the density fit.
  // docs/model.md §4.1: above 320 km (an altitude event) ρ = ρ(320 km)·exp(−(h − 320 km)/25 km), T = 136.5 K. Catches: no section change at 320 km (the raw fit gives ~1e108 kg/m³ at
  // 400 km), a boundary crossed inside a step or at the wrong altitude, a wrong scale height, a
  // ρ(320 km) not continuous with the fit, a temperature other than 136.5 K above the fit.
  const auto s = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml");
  const auto ev = mission::evaluate_ascent(s, mission::nominal_parameters(s), 2.0, true);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  const auto& rep = ev.propagation;
  constexpr double R = 3396.0e3;  // MOLA sphere (docs/model.md §3)
  auto alt = [&](const output::TrajectoryRow& r) { return std::sqrt(r.x_m * r.x_m + r.y_m * r.y_m + r.z_m * r.z_m) - R; };

  // Exactly one rising crossing of 320 km, located on the boundary (altitude recomputed from x, y, z).
  int crossings = 0;
  double t320 = -1;
  for (const auto& e : rep.events) {
    if (e.event == "altitude_section" && e.detail.find("h=320 km rising") != std::string::npos) {
      ++crossings;
      t320 = e.t_s;
    }
  }
  ASSERT_EQ(crossings, 1);
  int rows_at_event = 0;
  for (const auto& r : rep.trajectory) {
    if (r.t_s != t320) continue;
    ++rows_at_event;
    EXPECT_NEAR(alt(r), 320e3, 1e-6) << "row at the 320 km event, t = " << t320;  // measured 0 m
  }
  EXPECT_GE(rows_at_event, 1);

  // ρ(320 km) from the published polynomial (long double Horner, independent of lib's coefficients).
  const double ln320 = static_cast<double>(log_density_poly10(320.0L));
  const double rho320 = std::exp(ln320);
  EXPECT_NEAR(rho320, 2.66e-15, 0.005e-15);  // sanity value of docs/model.md §4.5
  // A double evaluation of ln ρ(320 km) carries rounding up to Higham's Horner bound
  // γ_2n Σ|P_i h^i| (n = 11; the terms reach 1e5 and cancel to −33.6): 2.7e-9 here. Measured for
  // lib's ρ(320 km): 4.6e-11 relative (a double Horner of the same coefficients), so the absolute
  // check is held to that bound, and the scale height is checked tightly on ratios to the row at
  // the 320 km event (which carries lib's own ρ(320 km)).
  const double rho_tol = 2.0 * 11.0 * 1.1102230246251565e-16 * static_cast<double>(abs_log_density_terms(320.0L)) + 1e-13;
  double rho_event_row = 0, h_event_row = 0;
  for (const auto& r : rep.trajectory)
    if (r.t_s == t320 && r.ground_speed_mps > 0) {  // the last row at the event: after it (section 5)
      rho_event_row = 2.0 * r.dynamic_pressure_pa / (r.ground_speed_mps * r.ground_speed_mps);
      h_event_row = alt(r);
    }
  ASSERT_GT(rho_event_row, 0.0);
  EXPECT_NEAR(rho_event_row / rho320, 1.0, rho_tol);
  const double Rstar = 8.3144598 / 0.04334, gamma = 1.35;
  int above = 0;
  double h_max = 0;
  for (const auto& r : rep.trajectory) {
    const double h = alt(r);
    if (!(h > 320e3)) continue;
    ++above;
    h_max = std::max(h_max, h);
    const double vg = r.ground_speed_mps;
    ASSERT_GT(vg, 100.0);
    const double rho_row = 2.0 * r.dynamic_pressure_pa / (vg * vg);
    const double rho_exp = rho320 * std::exp(-(h - 320e3) / 25e3);
    EXPECT_NEAR(rho_row / rho_exp, 1.0, rho_tol) << "t = " << r.t_s << " h = " << h;
    // Scale height 25 km, tightly: ρ(h)/ρ(320 km) = exp(−(h − 320 km)/25 km) (measured 4e-14; a
    // relative error 1e-12·25 km in H would show as 3e-12 at 400 km).
    const double ratio = rho_row / rho_event_row, ratio_exp = std::exp(-(h - h_event_row) / 25e3);
    EXPECT_NEAR(ratio / ratio_exp, 1.0, 1e-12) << "t = " << r.t_s;
    // T from the Mach column: M = V_G / sqrt(γ R* T).
    const double a = vg / r.mach;
    const double T = a * a / (gamma * Rstar);
    EXPECT_NEAR(T, 136.5, 1e-9) << "t = " << r.t_s;  // measured ≤ 5.7e-14 K
    // Mach ≈ 16 here: C_D = 0.3 (constant above M = 4, docs/model.md §5), S = 0.091 m².
    ASSERT_GT(r.mach, 4.0);
    EXPECT_NEAR(r.drag_n, r.dynamic_pressure_pa * 0.3 * 0.091, 1e-12 * r.drag_n);
  }
  EXPECT_GT(above, 100);      // the scenario really flies there (rows every 1 s)
  EXPECT_GT(h_max, 400e3);    // apoapsis ~430 km: where the raw fit would give ρ ≈ 1e108 kg/m³
}

TEST(AscentPropagation, ThrustTableWithLinearThrustAndIspBurnsTheClosedFormPropellant) {
  // No gravity (μ = 0), no drag: only the mass equation ṁ = −T(τ)/(g0 Isp(τ)) matters, with T and
  // Isp both piecewise linear in τ (docs/model.md §6, thrust table with Isp column). On a segment of length
  // L with T = T0 + a u, Isp = I0 + b u (u ∈ [0, s]):
  //   ∫ T/Isp du = (a/b) s + (T0 − a I0/b)/b · ln((I0 + b s)/I0)   (b ≠ 0)
  //              = (T0 s + a s²/2)/I0                              (b = 0).
  // Catches: the Isp column ignored (stage isp_s used), Isp taken from the wrong row or held at
  // the segment start, the thrust/Isp interval not switched at a knot, thrust continuing past the
  // table end, staging mass missing or at the wrong time.
  const double g0 = 9.80665;
  const double tk[] = {0.0, 10.0, 25.0, 40.0}, Tk[] = {3000.0, 6000.0, 6000.0, 1500.0}, Ik[] = {300.0, 320.0, 335.0, 335.0};
  // segments: T and Isp both vary; T constant, Isp varies; T varies, Isp constant
  auto burned = [&](double tau) {  // propellant [kg] burned from ignition to tau
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double L = tk[k + 1] - tk[k];
      const double sseg = std::clamp(tau - tk[k], 0.0, L);
      if (sseg <= 0) continue;
      const double a = (Tk[k + 1] - Tk[k]) / L, b = (Ik[k + 1] - Ik[k]) / L, T0 = Tk[k], I0 = Ik[k];
      const double integral = b != 0.0 ? (a / b) * sseg + (T0 - a * I0 / b) / b * std::log((I0 + b * sseg) / I0)
                                       : (T0 * sseg + 0.5 * a * sseg * sseg) / I0;
      sum += integral / g0;
    }
    return sum;
  };
  auto thrust = [&](double tau) {
    for (int k = 0; k < 3; ++k)
      if (tau >= tk[k] && tau < tk[k + 1]) return Tk[k] + (Tk[k + 1] - Tk[k]) * (tau - tk[k]) / (tk[k + 1] - tk[k]);
    return 0.0;
  };
  AscentConfig c;
  c.name = "thrust_table_isp";
  c.body.gravity.mu = 0.0;
  c.drag_enabled = false;
  models::Stage st;
  st.name = "srm";
  st.inert_mass_kg = 20.0;
  st.table = {{tk[0], tk[1], tk[2], tk[3]}, {Tk[0], Tk[1], Tk[2], Tk[3]}, {Ik[0], Ik[1], Ik[2], Ik[3]}};
  c.stages = {st};
  c.burns = {{0, 0.0, 45.0}};       // the burn outlasts the table: thrust must stop at τ = 40 s
  c.separations = {{0, 48.0}};
  models::GuidancePhase rise;
  rise.name = "vertical_rise";
  rise.law = models::SteeringLaw::vertical;
  c.phases = {rise};
  const double m0 = 150.0;
  c.initial_mass_kg = m0;
  c.end.end_time_s = 55.0;
  const AscentSystem sys(c);
  scenario::Integrator integ;
  integ.method = scenario::Method::rkf78;
  integ.rtol = 1e-12;
  integ.atol_mass_kg = 1e-12;
  const auto rep = mission::run_propagation(sys, integ, 0.0, mission::to_state<7>(sys.initial_state()), 55.0, 1.0);
  ASSERT_TRUE(rep.success()) << rep.message;
  const double total = burned(40.0);
  EXPECT_GT(total, 50.0);  // a substantial burn (59.904 kg)
  int rows = 0;
  for (const auto& r : rep.trajectory) {
    const double t = r.t_s;
    const bool staged = t > 48.0 || (t == 48.0 && r.mass_kg < m0 - total - 10.0);  // the after-row at 48 s
    const double m_exp = m0 - burned(t) - (staged ? 20.0 : 0.0);
    EXPECT_NEAR(r.mass_kg, m_exp, 1e-9 * m_exp) << "t = " << t;  // measured ≤ 1.6e-15 relative
    if (t < 39.999 || t > 40.001) {
      EXPECT_NEAR(r.thrust_n, thrust(t), 1e-9) << "t = " << t;  // measured 0 N
    }
    ++rows;
  }
  EXPECT_GE(rows, 55);
  EXPECT_NEAR(rep.final_x[6], m0 - total - 20.0, 1e-9 * m0);
  // The lift-off mass of parameter mode comes from mission::propellant_burned_kg: the same
  // closed form (a trapezoid between the rows, as it once was, is 0.086 kg short here).
  EXPECT_NEAR(mission::propellant_burned_kg(c)[0], total, 1e-12 * total);
  // Thrust ends with the table (burnout event at τ = 40 s, none at the burn's nominal end 45 s);
  // staging at 48 s.
  int burnouts = 0, stagings = 0;
  for (const auto& e : rep.events) {
    if (e.event.find("burnout") != std::string::npos) {
      ++burnouts;
      EXPECT_NEAR(e.t_s, 40.0, 1e-9);
    }
    if (e.event.find("staging") != std::string::npos) {
      ++stagings;
      EXPECT_NEAR(e.t_s, 48.0, 1e-9);
    }
  }
  EXPECT_EQ(burnouts, 1);
  EXPECT_EQ(stagings, 1);
}

TEST(AscentPropagation, J2CoastConservesEnergyAndPolarAngularMomentum) {
  // Coast (no burns, no drag) with J2 on, from an inclined 400 × ~700 km orbit, 3 revolutions.
  // J2 is a conservative, axisymmetric (about +z), time-independent field in frame I, so
  //   E = ½v² − μ/r + (μ J2 R²/(2 r³))(3z²/r² − 1)   and   h_z = x v_y − y v_x
  // are constants of motion. Constants typed from docs/model.md §3.
  // Catches: a J2 acceleration that is not the gradient of this potential (wrong sign, factor,
  // axis, power of r, R or J2 value), and a non-conservative integration of the coast. Teeth:
  // the point-mass energy and |h| (the J2 force is not central) are NOT conserved.
  const double mu = 4.2828314e13, R = 3396.0e3, J2 = 1960.45e-6;
  AscentConfig c;
  c.name = "j2_coast";
  c.drag_enabled = false;
  c.body.gravity.use_j2 = true;
  models::GuidancePhase coast;
  coast.name = "coast";
  coast.law = models::SteeringLaw::vertical;
  c.phases = {coast};
  c.initial_mass_kg = 100.0;
  const double rp = R + 400e3, a_orb = R + 550e3, inc = 60.0 * constants::deg, u = 40.0 * constants::deg;
  const double vp = std::sqrt(mu * (2.0 / rp - 1.0 / a_orb));
  const double period = 2.0 * M_PI * std::sqrt(a_orb * a_orb * a_orb / mu);
  c.end.end_time_s = 3.0 * period;
  const AscentSystem sys(c);
  Eigen::Matrix<double, 7, 1> x0;
  x0 << rp * std::cos(u), rp * std::sin(u) * std::cos(inc), rp * std::sin(u) * std::sin(inc), -vp * std::sin(u),
      vp * std::cos(u) * std::cos(inc), vp * std::cos(u) * std::sin(inc), 100.0;
  scenario::Integrator integ;
  integ.method = scenario::Method::rkf78;
  integ.rtol = 1e-13;
  integ.atol_position_m = 1e-8;
  integ.atol_velocity_mps = 1e-11;
  const auto rep = mission::run_propagation(sys, integ, 0.0, x0, c.end.end_time_s, 20.0);
  ASSERT_TRUE(rep.success()) << rep.message;
  ASSERT_NEAR(rep.final_time_s, 3.0 * period, 1e-6);
  auto energy = [&](const output::TrajectoryRow& r, bool with_j2) {
    const double r2 = r.x_m * r.x_m + r.y_m * r.y_m + r.z_m * r.z_m, rn = std::sqrt(r2);
    const double v2 = r.vx_mps * r.vx_mps + r.vy_mps * r.vy_mps + r.vz_mps * r.vz_mps;
    double e = 0.5 * v2 - mu / rn;
    if (with_j2) e += mu * J2 * R * R / (2.0 * r2 * rn) * (3.0 * r.z_m * r.z_m / r2 - 1.0);
    return e;
  };
  auto hz = [](const output::TrajectoryRow& r) { return r.x_m * r.vy_mps - r.y_m * r.vx_mps; };
  auto hnorm = [](const output::TrajectoryRow& r) {
    const Vec3<double> p{r.x_m, r.y_m, r.z_m}, v{r.vx_mps, r.vy_mps, r.vz_mps};
    return norm(cross(p, v));
  };
  const auto& first = rep.trajectory.front();
  const double E0 = energy(first, true), E0pm = energy(first, false), H0 = hz(first), N0 = hnorm(first);
  double dE = 0, dEpm = 0, dH = 0, dN = 0, zmin = 0, zmax = 0;
  for (const auto& r : rep.trajectory) {
    dE = std::max(dE, std::abs(energy(r, true) / E0 - 1.0));
    dEpm = std::max(dEpm, std::abs(energy(r, false) / E0pm - 1.0));
    dH = std::max(dH, std::abs(hz(r) / H0 - 1.0));
    dN = std::max(dN, std::abs(hnorm(r) / N0 - 1.0));
    zmin = std::min(zmin, r.z_m);
    zmax = std::max(zmax, r.z_m);
  }
  EXPECT_GT(rep.trajectory.size(), 1000u);
  EXPECT_LT(zmin, -2e6);  // the orbit sweeps both hemispheres: 3z²/r² − 1 varies over [−1, 1.25]
  EXPECT_GT(zmax, 2e6);
  EXPECT_LT(dE, 1e-10);  // measured 5.3e-14 (RKF7(8), rtol 1e-13)
  EXPECT_LT(dH, 1e-10);  // measured 2.2e-14
  EXPECT_GT(dEpm, 1e-4);  // without the J2 term the "energy" varies: measured 2.1e-3
  EXPECT_GT(dN, 1e-5);    // |h| is not conserved under J2 (only h_z is): measured 1.0e-3
}

}  // namespace
TEST(AscentPropagation, PropellantBurnedFollowsThrottleAndPhaseThrustAsTheOdeDoes) {
  // mission::propellant_burned_kg (the loaded propellant of parameter mode) must burn what the
  // ODE burns: a burn's throttle scales the stage's thrust, a phase's own thrust replaces it
  // (absolute, throttle not applied), the Isp stays the stage's — for a constant-thrust stage and
  // for a table stage. Expected: by hand, ṁ piecewise constant/linear; and the ODE's mass drop.
  const double g0 = 9.80665;
  models::GuidancePhase rise, boost;
  rise.name = "vertical_rise";
  rise.law = models::SteeringLaw::vertical;
  boost = rise;
  boost.name = "boost";
  boost.start_s = 12.0;
  boost.thrust_n = 4000.0;
  AscentConfig c;
  c.body.gravity.mu = 0.0;
  c.drag_enabled = false;
  c.phases = {rise, boost};
  c.initial_mass_kg = 300.0;
  c.end.end_time_s = 30.0;
  scenario::Integrator integ;
  integ.method = scenario::Method::rkf78;
  integ.rtol = 1e-12;
  integ.atol_mass_kg = 1e-12;
  auto ode_burned = [&](const AscentConfig& cfg) {
    const AscentSystem sys(cfg);
    const auto rep = mission::run_propagation(sys, integ, 0.0, mission::to_state<7>(sys.initial_state()), 30.0, 0.0, false);
    EXPECT_TRUE(rep.success()) << rep.message;
    return cfg.initial_mass_kg - rep.final_x[6];
  };
  // Constant 5000 N at Isp 320 s, throttle 0.6, burning 0–20 s; the boost phase from 12 s sets 4000 N.
  models::Stage st;
  st.name = "s";
  st.thrust_n = 5000.0;
  st.isp_s = 320.0;
  c.stages = {st};
  c.burns = {{0, 0.0, 20.0, 0.6}};
  const double by_hand = (0.6 * 5000.0 * 12.0 + 4000.0 * 8.0) / (g0 * 320.0);
  EXPECT_NEAR(mission::propellant_burned_kg(c)[0], by_hand, 1e-12 * by_hand);
  EXPECT_NEAR(ode_burned(c), by_hand, 1e-9 * by_hand);
  // A table stage (thrust 6000 → 3000 N, Isp 300 → 330 s over 0–20 s), throttle 0.5: before 12 s
  // 0.5·T(τ)/Isp(τ), after it 4000 N over the table's Isp.
  st.table = {{0.0, 20.0}, {6000.0, 3000.0}, {300.0, 330.0}};
  c.stages = {st};
  c.burns = {{0, 0.0, 20.0, 0.5}};
  const double a = -150.0, b = 1.5;  // dT/dτ, dIsp/dτ
  const double first = 0.5 * ((a / b) * 12.0 + (6000.0 - a * 300.0 / b) / b * std::log((300.0 + b * 12.0) / 300.0));
  const double second = 4000.0 / b * std::log((300.0 + b * 20.0) / (300.0 + b * 12.0));
  const double table_by_hand = (first + second) / g0;
  EXPECT_NEAR(mission::propellant_burned_kg(c)[0], table_by_hand, 1e-12 * table_by_hand);
  EXPECT_NEAR(ode_burned(c), table_by_hand, 1e-9 * table_by_hand);
}

TEST(AscentPropagation, CoastToApoapsisStartsWhenTheThrustTableEnds) {
  // A burn nominally 200 s long on a stage whose thrust table ends at 10 s: the vehicle coasts
  // from 10 s and its apoapsis comes long before 200 s (≈ 60 s). The apoapsis stop must find it there
  // (radial speed 0), not declare it at the nominal burn end "already descending".
  AscentConfig c = verification::mav_open_loop();
  c.drag_enabled = false;
  models::GuidancePhase rise;
  rise.name = "vertical_rise";
  rise.law = models::SteeringLaw::vertical;
  c.phases = {rise};
  models::Stage st = c.stages.at(0);
  st.table = {{0.0, 10.0}, {5300.0, 5300.0}, {}};
  c.stages = {st};
  c.burns = {{0, 0.0, 200.0}};
  c.separations.clear();
  c.end.end_time_s = 1000.0;
  c.end.stop_at_apoapsis = true;
  const AscentSystem sys(c);
  scenario::Integrator integ;
  integ.method = scenario::Method::rkf78;
  integ.rtol = 1e-12;
  const auto rep = mission::run_propagation(sys, integ, 0.0, mission::to_state<7>(sys.initial_state()), 1000.0, 0.0, false);
  ASSERT_TRUE(rep.success()) << rep.message;
  ASSERT_FALSE(rep.events.empty());
  const auto& last = rep.events.back();
  EXPECT_EQ(last.event, "apoapsis") << last.detail;
  EXPECT_EQ(last.detail.find("already descending"), std::string::npos) << last.detail;
  EXPECT_GT(rep.final_time_s, 10.0);
  EXPECT_LT(rep.final_time_s, 200.0);
  const auto& x = rep.final_x;
  const double rn = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  EXPECT_LT(std::abs((x[0] * x[3] + x[1] * x[4] + x[2] * x[5]) / rn), 1e-6);  // r̂·v = 0 at the apoapsis
}

}  // namespace trajopt::ode
