#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/frames.hpp"
#include "core/test_dual.hpp"
#include "ode/ascent.hpp"
#include "ode/verification_cases.hpp"
#include "ode/rk4_driver.hpp"

namespace trajopt::ode {
namespace {
using constants::deg;
using testing::Dual;
using State = std::array<double, 7>;
constexpr double R = constants::mars::reference_radius;
constexpr double W = constants::mars::rotation_rate;

// A state at altitude h above the launch site with ground velocity of magnitude vg along
// (γ, χ) in the local frame (Mars-fixed = inertial orientation at t = 0).
State flight_state(double h, double vg, double gam_deg, double chi_deg, double mass = 200.0) {
  const auto r = frames::cartesian_from_spherical(21.0 * deg, 74.5 * deg, h);
  const auto f = frames::local_neu(r);
  const double cg = std::cos(gam_deg * deg), sg = std::sin(gam_deg * deg);
  const auto vrel = (f.north * (cg * std::cos(chi_deg * deg)) + f.east * (cg * std::sin(chi_deg * deg)) + f.up * sg) * vg;
  const auto v = vrel + frames::rotation_velocity(r, W);
  return {r.x, r.y, r.z, v.x, v.y, v.z, mass};
}

TEST(Ascent, PadStateHasZeroGroundVelocityAndFiniteRhs) {
  const AscentSystem sys(verification::mav_open_loop());
  const State x = sys.initial_state();
  const auto m = sys.initial_mode(0.0, x.data());
  const Vec3<double> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
  EXPECT_NEAR(norm(frames::ground_velocity(r, v, W)), 0.0, 1e-12);
  EXPECT_NEAR(norm(r), R - 600.0, 1e-6);
  EXPECT_EQ(m.phase, 0);
  EXPECT_EQ(m.burn, 0);
  EXPECT_EQ(m.atmosphere_section, 0);
  EXPECT_EQ(m.cd_segment, 0);
  State dx{};
  sys.rhs(0.0, x.data(), dx.data(), m);
  for (double d : dx) EXPECT_TRUE(std::isfinite(d));
  // ṁ = −T/(g0 Isp); acceleration = T/m along Up minus μ/r² (drag is exactly 0 at V_G = 0).
  EXPECT_NEAR(dx[6], -5300.0 / (constants::g0 * 328.6), 1e-15);
  const auto up = r / norm(r);
  const Vec3<double> a{dx[3], dx[4], dx[5]};
  EXPECT_NEAR(dot(a, up), 5300.0 / 227.0 - constants::mars::mu / squared_norm(r), 1e-12);
  EXPECT_NEAR(norm(a - up * dot(a, up)), 0.0, 1e-12);
  // Diagnostics on the pad.
  const auto d = sys.diagnose(0.0, x.data(), m);
  EXPECT_NEAR(d.altitude_m, -600.0, 1e-6);
  EXPECT_NEAR(d.latitude_deg, 21.0, 1e-12);
  EXPECT_NEAR(d.longitude_deg, 74.5, 1e-12);
  EXPECT_EQ(d.ground_speed_mps, d.ground_speed_mps);
  EXPECT_NEAR(d.ground_speed_mps, 0.0, 1e-12);
  EXPECT_NEAR(d.mach, 0.0, 1e-12);
  EXPECT_NEAR(d.drag_n, 0.0, 1e-12);
  EXPECT_EQ(d.thrust_n, 5300.0);
  EXPECT_EQ(d.phase, "vertical_rise");
  EXPECT_EQ(d.flight_path_angle_deg, 90.0);
}

TEST(Ascent, DiagnosticsInMarsFixedFrame) {
  const AscentSystem sys(verification::mav_open_loop());
  // A point fixed on Mars at t = 1000 s: inertial position rotated by Ω t; longitude unchanged.
  const auto rR = frames::cartesian_from_spherical(21.0 * deg, 74.5 * deg, 5000.0);
  const double t = 1000.0;
  const auto rI = frames::fixed_to_inertial(rR, t, W);
  const auto vI = frames::rotation_velocity(rI, W);
  const State x{rI.x, rI.y, rI.z, vI.x, vI.y, vI.z, 200.0};
  const auto m = sys.initial_mode(t, x.data());
  const auto d = sys.diagnose(t, x.data(), m);
  EXPECT_NEAR(d.longitude_deg, 74.5, 1e-10);
  EXPECT_NEAR(d.latitude_deg, 21.0, 1e-10);
  EXPECT_NEAR(d.altitude_m, 5000.0, 1e-6);
  EXPECT_NEAR(d.ground_speed_mps, 0.0, 1e-9);
  // Moving north-east, climbing at 30°: flight-path angle and heading of V_G.
  const State y = flight_state(20e3, 400.0, 30.0, 49.237);
  const auto my = sys.initial_mode(0.0, y.data());
  const auto dy = sys.diagnose(0.0, y.data(), my);
  EXPECT_NEAR(dy.flight_path_angle_deg, 30.0, 1e-10);
  EXPECT_NEAR(dy.heading_deg, 49.237, 1e-10);
  EXPECT_NEAR(dy.ground_speed_mps, 400.0, 1e-9);
  // q = ½ ρ V², drag = q C_D S with the independent atmosphere and C_D values.
  const models::Atmosphere atm;
  const double rho = atm.density(20e3, 1), a = atm.speed_of_sound(20e3, 1);
  EXPECT_NEAR(dy.mach, 400.0 / a, 1e-9);
  EXPECT_NEAR(dy.dynamic_pressure_pa, 0.5 * rho * 400.0 * 400.0, 1e-6);
  EXPECT_NEAR(dy.drag_n, dy.dynamic_pressure_pa * models::DragCoefficient().value(400.0 / a) * 0.091, 1e-6);
}

// Compare the dual-number derivative of every RHS component along a state direction with a
// central finite difference, in a given mode.
void check_rhs_derivatives(const AscentSystem& sys, double t, const State& x, const AscentMode& m, int comp, double step,
                           double tol) {
  std::array<Dual, 7> xd;
  for (int i = 0; i < 7; ++i) xd[i] = Dual(x[i], i == comp ? 1.0 : 0.0);
  std::array<Dual, 7> dd;
  sys.rhs(Dual(t), xd.data(), dd.data(), m);
  for (int k = 0; k < 7; ++k) {
    auto f = [&](double s) {
      State y = x;
      y[comp] = s;
      State dy{};
      sys.rhs(t, y.data(), dy.data(), m);
      return dy[k];
    };
    const double fd = testing::central_difference(f, x[comp], step);
    EXPECT_NEAR(dd[k].d, fd, tol * std::max(1.0, std::abs(fd))) << "component " << comp << " -> " << k;
    State dv{};
    sys.rhs(t, x.data(), dv.data(), m);
    EXPECT_DOUBLE_EQ(dd[k].v, dv[k]);
  }
}

TEST(Ascent, RhsDualDerivativesMatchFiniteDifferencesInEveryLaw) {
  auto cfg = verification::mav_two_stage_gravity_turn();
  // Add a gimbal phase and a thrust table so that every law and table branch is exercised.
  models::GuidancePhase gim;
  gim.name = "gimbal";
  gim.start_s = 600.0;
  gim.law = models::SteeringLaw::gimbal;
  gim.elevation = {{600.0, 620.0}, {5.0, 0.0}};
  gim.azimuth = models::AngleProgram::constant(3.0);
  cfg.phases.push_back(gim);
  cfg.end.end_time_s = 1000.0;
  const AscentSystem sys(cfg);
  const State x = flight_state(40e3, 300.0, 40.0, 45.0);  // Mach ≈ 1.2: linear C_D segment, T section 2
  const double times[] = {5.0, 20.0, 500.0, 610.0};         // vertical, angles, along V_G, gimbal
  for (double t : times) {
    auto m = sys.initial_mode(t, x.data());
    if (t == 610.0) m.burn = 1, m.stage = 1;  // force a burn in the gimbal phase
    EXPECT_EQ(m.atmosphere_section, 2);
    EXPECT_FALSE(sys.drag_coefficient().is_constant(m.cd_segment));
    for (int comp = 0; comp < 7; ++comp) {
      const double step = comp < 3 ? 1.0 : (comp < 6 ? 1e-3 : 1e-4);
      check_rhs_derivatives(sys, t, x, m, comp, step, 1e-6);
    }
    // Time derivative (guidance programmes are functions of t).
    std::array<Dual, 7> xd;
    for (int i = 0; i < 7; ++i) xd[i] = Dual(x[i]);
    std::array<Dual, 7> dd;
    sys.rhs(Dual(t, 1.0), xd.data(), dd.data(), m);
    auto f = [&](double s) {
      State dy{};
      sys.rhs(s, x.data(), dy.data(), m);
      return dy[3];
    };
    EXPECT_NEAR(dd[3].d, testing::central_difference(f, t, 1e-3), 1e-8) << t;
  }
}

TEST(Ascent, AltitudeSectionSelectionAtEveryBoundaryBothDirections) {
  const AscentSystem sys(verification::mav_open_loop());
  const auto& atm = sys.atmosphere();
  const auto b = atm.boundaries_m();
  for (std::size_t k = 0; k < b.size(); ++k) {
    // Just below boundary k, rising: section k, the upper switch is negative then positive.
    const State below = flight_state(b[k] - 1.0, 100.0, 80.0, 0.0);
    const State above = flight_state(b[k] + 1.0, 100.0, 80.0, 0.0);
    auto m = sys.initial_mode(5.0, below.data());
    EXPECT_EQ(m.atmosphere_section, static_cast<int>(k));
    std::array<AscentSwitch, AscentSystem::max_switches> kinds{};
    const int n = sys.switch_layout(m, kinds.data());
    int up = -1;
    for (int i = 0; i < n; ++i)
      if (kinds[i] == AscentSwitch::altitude_upper) up = i;
    ASSERT_GE(up, 0);
    std::array<double, AscentSystem::max_switches> g0{}, g1{};
    sys.switching(5.0, below.data(), m, g0.data());
    sys.switching(5.0, above.data(), m, g1.data());
    EXPECT_NEAR(g0[up], -1e-3, 1e-9);
    EXPECT_NEAR(g1[up], 1e-3, 1e-9);
    State xa = above;
    auto act = sys.on_switch(up, +1, 5.0, xa.data(), m);
    EXPECT_EQ(m.atmosphere_section, static_cast<int>(k) + 1);
    EXPECT_EQ(event_text(sys, act).name, "altitude_section");
    EXPECT_FALSE(act.terminate);
    EXPECT_EQ(m.atmosphere_section, atm.section_at(b[k] + 1.0));
    // Falling back: in section k+1 the lower switch crosses downward.
    const int n2 = sys.switch_layout(m, kinds.data());
    int lo = -1;
    for (int i = 0; i < n2; ++i)
      if (kinds[i] == AscentSwitch::altitude_lower) lo = i;
    ASSERT_GE(lo, 0);
    sys.switching(5.0, above.data(), m, g0.data());
    sys.switching(5.0, below.data(), m, g1.data());
    EXPECT_GT(g0[lo], 0.0);
    EXPECT_LT(g1[lo], 0.0);
    State xb = below;
    sys.on_switch(lo, -1, 5.0, xb.data(), m);
    EXPECT_EQ(m.atmosphere_section, static_cast<int>(k));
    // A wrong-way crossing changes nothing and is not recorded.
    const auto before = m.atmosphere_section;
    const int n3 = sys.switch_layout(m, kinds.data());
    for (int i = 0; i < n3; ++i) {
      if (kinds[i] == AscentSwitch::altitude_upper) {
        const auto a2 = sys.on_switch(i, -1, 5.0, xb.data(), m);
        EXPECT_FALSE(a2.record);
      }
    }
    EXPECT_EQ(m.atmosphere_section, before);
  }
}

TEST(Ascent, MachIsReevaluatedWithTheNewTemperatureAfterAnAltitudeEvent) {
  // At 35.53 km T jumps 153.682 → 153.058 K (docs/model.md §4.1), so a_new < a_old. Choose V_G with
  // M_old < 1.3 < M_new: crossing the boundary upward must move C_D to the [1.3, 2.5) segment.
  const AscentSystem sys(verification::mav_open_loop());
  const auto& atm = sys.atmosphere();
  const double hb = 35530.0;
  const double a_old = atm.speed_of_sound(hb, 1), a_new = atm.speed_of_sound(hb, 2);
  ASSERT_LT(a_new, a_old);
  const double vg = 1.3 * 0.5 * (a_old + a_new);
  State x = flight_state(hb, vg, 89.0, 0.0);
  AscentMode m = sys.initial_mode(5.0, x.data());
  m.atmosphere_section = 1;
  m.cd_segment = sys.drag_coefficient().segment_at(vg / a_old);
  EXPECT_EQ(m.cd_segment, 2);  // [1.0, 1.3)
  std::array<AscentSwitch, AscentSystem::max_switches> kinds{};
  const int n = sys.switch_layout(m, kinds.data());
  for (int i = 0; i < n; ++i)
    if (kinds[i] == AscentSwitch::altitude_upper) sys.on_switch(i, +1, 5.0, x.data(), m);
  EXPECT_EQ(m.atmosphere_section, 2);
  EXPECT_EQ(m.cd_segment, 3);  // [1.3, 2.5)
}

TEST(Ascent, MachSegmentSwitchingBothDirections) {
  const AscentSystem sys(verification::mav_open_loop());
  const auto& atm = sys.atmosphere();
  const double h = 10e3;
  const double a = atm.speed_of_sound(h, 1);
  const auto knots = sys.drag_coefficient().knots();
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const State lo = flight_state(h, (knots[k] - 1e-4) * a, 60.0, 45.0);
    const State hi = flight_state(h, (knots[k] + 1e-4) * a, 60.0, 45.0);
    auto m = sys.initial_mode(5.0, lo.data());
    EXPECT_EQ(m.cd_segment, static_cast<int>(k));
    std::array<AscentSwitch, AscentSystem::max_switches> kinds{};
    int n = sys.switch_layout(m, kinds.data());
    int up = -1;
    for (int i = 0; i < n; ++i)
      if (kinds[i] == AscentSwitch::mach_upper) up = i;
    ASSERT_GE(up, 0);
    std::array<double, AscentSystem::max_switches> g0{}, g1{};
    sys.switching(5.0, lo.data(), m, g0.data());
    sys.switching(5.0, hi.data(), m, g1.data());
    EXPECT_LT(g0[up], 0.0);
    EXPECT_GT(g1[up], 0.0);
    // g = M² − M_k² exactly.
    EXPECT_NEAR(g1[up], (knots[k] + 1e-4) * (knots[k] + 1e-4) - knots[k] * knots[k], 1e-9);
    State x = hi;
    const auto act = sys.on_switch(up, +1, 5.0, x.data(), m);
    EXPECT_EQ(event_text(sys, act).name, "mach_section");
    EXPECT_EQ(m.cd_segment, static_cast<int>(k) + 1);
    n = sys.switch_layout(m, kinds.data());
    for (int i = 0; i < n; ++i)
      if (kinds[i] == AscentSwitch::mach_lower) sys.on_switch(i, -1, 5.0, x.data(), m);
    EXPECT_EQ(m.cd_segment, static_cast<int>(k));
  }
}

TEST(Ascent, TimeEventsAndStagingOfV2) {
  const AscentSystem sys(verification::mav_two_stage_gravity_turn());
  const std::vector<double> expected{10.0, 70.0, 480.0, 530.0, 600.0};
  EXPECT_EQ(sys.time_events(), expected);
  State x = sys.initial_state();
  auto m = sys.initial_mode(0.0, x.data());
  EXPECT_EQ(sys.next_time_event(0.0, m), 10.0);
  sys.on_time_event(10.0, x.data(), m);
  EXPECT_EQ(m.phase, 1);
  // Handled once: the next event is 70 s even if the clock is a few ulps before 10 s.
  EXPECT_EQ(sys.next_time_event(10.0 - 1e-14, m), 70.0);
  m = sys.initial_mode(69.0, x.data());
  EXPECT_EQ(sys.next_time_event(69.0, m), 70.0);
  x[6] = 111.0;
  auto act = sys.on_time_event(70.0, x.data(), m);
  EXPECT_DOUBLE_EQ(x[6], 86.0);  // instantaneous drop of the 25 kg stage-1 inert mass
  EXPECT_EQ(m.burn, -1);
  EXPECT_EQ(m.phase, 2);
  EXPECT_NE(event_text(sys, act).name.find("staging"), std::string::npos);
  EXPECT_NE(event_text(sys, act).name.find("burnout"), std::string::npos);
  EXPECT_NE(event_text(sys, act).name.find("phase"), std::string::npos);
  State dx{};
  sys.rhs(75.0, x.data(), dx.data(), m);
  EXPECT_EQ(dx[6], 0.0);  // coast
  act = sys.on_time_event(480.0, x.data(), m);
  EXPECT_EQ(m.burn, 1);
  EXPECT_EQ(m.stage, 1);
  EXPECT_EQ(sys.phase_name(m), "gravity_turn");
  EXPECT_NE(event_text(sys, act).name.find("ignition"), std::string::npos);
  act = sys.on_time_event(530.0, x.data(), m);
  EXPECT_EQ(m.burn, -1);
  EXPECT_FALSE(act.terminate);
  EXPECT_EQ(sys.next_time_event(530.0, m), 600.0);
  act = sys.on_time_event(600.0, x.data(), m);
  EXPECT_TRUE(act.terminate);
  EXPECT_EQ(sys.next_time_event(600.0, m), never);
}

TEST(Ascent, ThrustTableKnotsAreTimeEventsAndMassFollowsTheIntegral) {
  auto cfg = verification::mav_open_loop();
  cfg.stages[0].table = {{0.0, 5.0, 20.0, 40.0}, {6000.0, 5300.0, 5300.0, 4000.0}, {}};
  cfg.burns = {{0, 0.0, 40.0}};
  cfg.end.end_time_s = 45.0;
  const AscentSystem sys(cfg);
  const std::vector<double> expected{5.0, 10.0, 20.0, 30.0, 40.0, 45.0};
  EXPECT_EQ(sys.time_events(), expected);
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.05, 100.0);
  EXPECT_TRUE(res.terminated);
  EXPECT_DOUBLE_EQ(res.t, 45.0);
  // ∫T dt of the piecewise-linear table (trapezoids) / (g0 Isp): RK4 integrates ṁ(t) exactly.
  const double impulse = 0.5 * (6000 + 5300) * 5 + 5300 * 15 + 0.5 * (5300 + 4000) * 20;
  EXPECT_NEAR(res.x[6], 227.0 - impulse / (constants::g0 * 328.6), 1e-9);
}

// A stage with loaded propellant burns until it is used up: constant thrust burns it at
// ṁ = T/(g0 Isp), so it runs dry at t = m_p g0 Isp / T (closed form), the burn ends there
// (a burnout event saying why) and the mass never goes below the dry mass.
TEST(Ascent, BurnEndsWhenTheStagePropellantIsUsedUp) {
  auto cfg = verification::mav_two_stage_gravity_turn();
  const double mdot1 = 5300.0 / (constants::g0 * 328.6), mdot2 = 2700.0 / (constants::g0 * 328.6);
  cfg.stages[0].propellant_kg = 100.0;  // the 70 s burn would use 115.1 kg
  cfg.stages[1].propellant_kg = 10.0;   // the 50 s burn would use 41.9 kg
  const AscentSystem sys(cfg);
  const double t1 = 100.0 / mdot1, t2 = 480.0 + 10.0 / mdot2;
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.01, 1e9);
  ASSERT_TRUE(res.terminated);
  std::vector<double> burnouts;
  for (const auto& e : res.events)
    if (e.name.find("burnout") != std::string::npos) {
      burnouts.push_back(e.t);
      EXPECT_NE(e.detail.find("propellant exhausted"), std::string::npos) << e.detail;
    }
  ASSERT_EQ(burnouts.size(), 2u);
  EXPECT_NEAR(burnouts[0], t1, 1e-9);
  EXPECT_NEAR(burnouts[1], t2, 1e-9);
  // payload 0 + stage-2 inert 0 + what is left: 227 − 100 − 25 (staging at 70 s) − 10.
  EXPECT_NEAR(res.x[6], 227.0 - 100.0 - 25.0 - 10.0, 1e-9);
  // Enough propellant: the burns run as scheduled, no "exhausted" note.
  cfg.stages[0].propellant_kg = 70.0 * mdot1 + 1e-6;
  cfg.stages[1].propellant_kg.reset();
  const AscentSystem full(cfg);
  const auto f = testing::propagate_rk4(full, full.initial_state(), 0.01, 1e9);
  for (const auto& e : f.events) EXPECT_EQ(e.detail.find("exhausted"), std::string::npos) << e.detail;
  EXPECT_NEAR(f.x[6], 227.0 - 70.0 * mdot1 - 25.0 - 50.0 * mdot2, 1e-9);
  // No propellant at all in stage 2: its burn never ignites.
  cfg.stages[1].propellant_kg = 0.0;
  const AscentSystem none(cfg);
  EXPECT_EQ(none.config().burns.size(), 1u);
}

TEST(Ascent, OpenLoopV1MassAndConvergence) {
  const AscentSystem sys(verification::mav_open_loop());
  const auto a = testing::propagate_rk4(sys, sys.initial_state(), 0.02, 1e9);
  const auto b = testing::propagate_rk4(sys, sys.initial_state(), 0.01, 1e9);
  ASSERT_TRUE(a.terminated);
  EXPECT_DOUBLE_EQ(a.t, 60.0);
  // Rocket equation / constant mass flow: m(60) = 227 − 60 T/(g0 Isp), to rounding.
  EXPECT_NEAR(b.x[6], 227.0 - 60.0 * 5300.0 / (constants::g0 * 328.6), 1e-10);
  // RK4 converges: halving the step changes the final position by far less than a metre.
  double dr = 0;
  for (int i = 0; i < 3; ++i) dr += (a.x[i] - b.x[i]) * (a.x[i] - b.x[i]);
  EXPECT_LT(std::sqrt(dr), 1e-3);
  // The ascent crossed the 5.04 km temperature boundary and Mach 0.5 and recorded them.
  bool alt = false, mach = false;
  for (const auto& e : b.events) {
    alt = alt || e.name == "altitude_section";
    mach = mach || e.name == "mach_section";
  }
  EXPECT_TRUE(alt);
  EXPECT_TRUE(mach);
  // Ψ = 45°: the ground track heads north-east.
  const auto d = sys.diagnose(b.t, b.x.data(), b.mode);
  EXPECT_GT(d.latitude_deg, 21.0);
  EXPECT_GT(d.longitude_deg, 74.5);
  EXPECT_GT(d.altitude_m, 10e3);
}

TEST(Ascent, TwoStageV2EndsInAClosedOrbitBelow320km) {
  const AscentSystem sys(verification::mav_two_stage_gravity_turn());
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.02, 1e9);
  ASSERT_TRUE(res.terminated);
  EXPECT_DOUBLE_EQ(res.t, 600.0);
  const double mdot1 = 5300.0 / (constants::g0 * 328.6), mdot2 = 2700.0 / (constants::g0 * 328.6);
  EXPECT_NEAR(res.x[6], 227.0 - 70.0 * mdot1 - 25.0 - 50.0 * mdot2, 1e-9);
  const Vec3<double> r{res.x[0], res.x[1], res.x[2]}, v{res.x[3], res.x[4], res.x[5]};
  const double energy = 0.5 * squared_norm(v) - constants::mars::mu / norm(r);
  EXPECT_LT(energy, 0.0);  // closed
  const auto ap = elements::apsides_from_state(r, v, constants::mars::mu);
  EXPECT_GT(ap.periapsis_m - R, 0.0);  // an orbit, not a suborbital arc
  // docs/model.md §9: it stays below 320 km, inside the validity of the density fit.
  EXPECT_LT(sys.altitude(res.x.data()), 320e3);
  for (const auto& e : res.events) EXPECT_EQ(e.detail.find("h=320 km"), std::string::npos) << e.detail;
  EXPECT_LT(res.mode.atmosphere_section, 5);
}

TEST(Ascent, CoastToApoapsisWithInsertionReachesTheTargetSemiMajorAxis) {
  auto cfg = verification::mav_two_stage_gravity_turn();
  cfg.end.end_time_s = 5000.0;
  cfg.insertion.enabled = true;
  // V2's coast apoapsis is near 1100 km: a 1100 × 1300 km target needs a prograde burn there.
  cfg.insertion.target_periapsis_altitude_m = 1100e3;
  cfg.insertion.target_apoapsis_altitude_m = 1300e3;
  const AscentSystem sys(cfg);
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.05, 1e9);
  ASSERT_TRUE(res.terminated);
  ASSERT_FALSE(res.events.empty());
  EXPECT_EQ(res.events.back().name, "apoapsis+insertion");
  EXPECT_GT(res.t, 530.0);
  EXPECT_LT(res.t, 5000.0);
  const Vec3<double> r{res.x[0], res.x[1], res.x[2]}, v{res.x[3], res.x[4], res.x[5]};
  // At apoapsis the radial velocity vanished (to the event tolerance) ...
  EXPECT_LT(std::abs(dot(r, v)) / (norm(r) * norm(v)), 1e-9);
  // ... and the new orbit has the target semi-major axis (independent: Kepler elements).
  const auto el = elements::kepler_from_cartesian(r, v, constants::mars::mu);
  EXPECT_NEAR(el.semi_major_axis_m, R + 1200e3, 1e-6 * (R + 1200e3));
  // Same ascent stopped at apoapsis without the burn: the state jump must equal the corrected
  // eq. 6.14 ΔV along the velocity and the rocket-equation mass.
  auto cfg2 = cfg;
  cfg2.insertion.enabled = false;
  cfg2.end.stop_at_apoapsis = true;
  const AscentSystem sys2(cfg2);
  const auto pre = testing::propagate_rk4(sys2, sys2.initial_state(), 0.05, 1e9);
  ASSERT_TRUE(pre.terminated);
  EXPECT_EQ(pre.events.back().name, "apoapsis");
  EXPECT_DOUBLE_EQ(pre.t, res.t);
  const Vec3<double> r0{pre.x[0], pre.x[1], pre.x[2]}, v0{pre.x[3], pre.x[4], pre.x[5]};
  const double dv = elements::vis_viva_speed(norm(r0), R + 1200e3, constants::mars::mu) - norm(v0);
  EXPECT_GT(dv, 0.0);
  EXPECT_NEAR(norm(v) - norm(v0), dv, 1e-9);
  EXPECT_NEAR(dot(v, v0) / (norm(v) * norm(v0)), 1.0, 1e-15);  // along the velocity
  EXPECT_NEAR(res.x[6], pre.x[6] * std::exp(-dv / (constants::g0 * 328.6)), 1e-12);
  const auto ins = sys.insertion_at(pre.x.data());
  EXPECT_TRUE(ins.feasible);
  EXPECT_NEAR(ins.delta_v_mps, dv, 1e-12);
  EXPECT_NEAR(ins.propellant_kg, pre.x[6] - res.x[6], 1e-12);
}

TEST(Ascent, ImpactTerminates) {
  auto cfg = verification::mav_open_loop();
  cfg.burns = {{0, 0.0, 3.0}};  // a 3 s hop: it comes back down
  cfg.end.end_time_s = 1e4;
  const AscentSystem sys(cfg);
  const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.01, 1e9);
  ASSERT_TRUE(res.terminated);
  EXPECT_EQ(res.events.back().name, "impact");
  const auto d = sys.diagnose(res.t, res.x.data(), res.mode);
  EXPECT_NEAR(d.altitude_m, -601.0, 1e-6);
}

TEST(Ascent, InvalidConfigurationsThrow) {
  auto c = verification::mav_two_stage_gravity_turn();
  c.phases[0].law = models::SteeringLaw::along_ground_velocity;
  EXPECT_THROW(AscentSystem{c}, std::invalid_argument);
  c = verification::mav_two_stage_gravity_turn();
  c.burns[1].start_s = 60.0;  // overlaps stage 1
  EXPECT_THROW(AscentSystem{c}, std::invalid_argument);
  c = verification::mav_two_stage_gravity_turn();
  c.phases[2].start_s = 5.0;
  EXPECT_THROW(AscentSystem{c}, std::invalid_argument);
  c = verification::mav_two_stage_gravity_turn();
  c.separations = {{1, 500.0}};  // stage 2 separated mid-burn
  EXPECT_THROW(AscentSystem{c}, std::invalid_argument);
  c = verification::mav_two_stage_gravity_turn();
  c.stages[1].isp_s = 0.0;
  EXPECT_THROW(AscentSystem{c}, std::invalid_argument);
}

}  // namespace
}  // namespace trajopt::ode
