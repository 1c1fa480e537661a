// Verification cases V1 (mav_open_loop) and V2 (mav_two_stage_gravity_turn), loaded from
// the real scenario files and propagated through the same mission layer as `trajopt propagate`:
//   * every adaptive method agrees with every other at tolerance 1e-12 (< 1 m, < 1 mm/s);
//   * RK4 converges at 4th order as the step halves (error ratio ≈ 16 against DOPRI8(7) 1e-13);
//   * Boost.odeint's runge_kutta_fehlberg78 — an independent integrator that knows nothing of
//     our events: it selects the model sections from the state at every RHS call and simply
//     steps across the kinks under its own error control — lands on the same final state;
//   * the mass follows the rocket equation exactly (constant thrust, known burn times);
//   * RKF4(5), RKF7(8), DOPRI8(7) and TSI agree far tighter than 1 m at rtol 1e-13 (limits from
//     the measured spread, see LIMIT_*);
//   * every altitude_section / mach_section event lies on its switching surface (boundary
//     altitude to 1e-6 m, C_D-knot Mach to 1e-9 relative, recomputed from the state), for RK and
//     TSI, and the expected crossings all happen;
//   * V2 ends in a closed orbit below 320 km, having raised the 5.04/35.53/75.07/170.05 km events;
//   * final states and event times match tests/reference/independent_ascent.py, an independent
//     pure-Python implementation of the model (docs/verification.md §3).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include "support/boost_odeint.hpp"
#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

using State = Eigen::Matrix<double, 7, 1>;

scenario::Scenario load(const std::string& name, std::vector<std::string> sets = {}) {
  return scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + name + ".yaml", sets);
}

struct Final {
  State x;
  mission::PropagationReport rep;
};

Final propagate(const scenario::Scenario& s) {
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const State x0 = mission::to_state<7>(sys.initial_state());
  Final f;
  f.rep = mission::run_propagation(sys, s.integrator, 0.0, x0, sys.config().end.end_time_s, 0.0, false);
  EXPECT_TRUE(f.rep.success()) << f.rep.message;
  for (int i = 0; i < 7; ++i) f.x[i] = f.rep.final_x[static_cast<std::size_t>(i)];
  return f;
}

double position_diff(const State& a, const State& b) { return (a.head<3>() - b.head<3>()).norm(); }
double velocity_diff(const State& a, const State& b) { return (a.segment<3>(3) - b.segment<3>(3)).norm(); }

// The output grid only samples the solution: the steps, the events, the RHS count of the
// solution and the final state are bit for bit the same at sample_step_s 1 and 600 (V2, each
// method); the samples' own RHS calls are counted apart.
TEST(AscentSampling, OutputGridDoesNotTouchTheSolution) {
  for (const char* method : {"rkf78", "dopri87", "rkf45", "tsi"}) {
    mission::PropagationReport rep[2];
    const double grid[2] = {1.0, 600.0};
    for (int k = 0; k < 2; ++k) {
      const auto s = load("mav_two_stage_gravity_turn", {std::string("integrator.method=") + method, "integrator.tolerance=1e-10"});
      const ode::AscentSystem sys(mission::ascent_config_explicit(s));
      rep[k] = mission::run_propagation(sys, s.integrator, 0.0, mission::to_state<7>(sys.initial_state()),
                                        sys.config().end.end_time_s, grid[k], true, {}, true);
      ASSERT_TRUE(rep[k].success()) << method << ": " << rep[k].message;
    }
    EXPECT_GT(rep[0].trajectory.size(), rep[1].trajectory.size() + 500) << method;
    EXPECT_EQ(rep[0].final_x, rep[1].final_x) << method << ": final state differs by "
                                               << rep[0].final_x[0] - rep[1].final_x[0] << " m in x";
    EXPECT_EQ(rep[0].counters.steps, rep[1].counters.steps) << method;
    EXPECT_EQ(rep[0].counters.rhs_evaluations, rep[1].counters.rhs_evaluations) << method;
    ASSERT_EQ(rep[0].steps.size(), rep[1].steps.size()) << method;
    for (std::size_t i = 0; i < rep[0].steps.size(); ++i)
      EXPECT_EQ(rep[0].steps[i].t_s, rep[1].steps[i].t_s) << method << " step " << i;
    ASSERT_EQ(rep[0].events.size(), rep[1].events.size()) << method;
    for (std::size_t i = 0; i < rep[0].events.size(); ++i) EXPECT_EQ(rep[0].events[i].t_s, rep[1].events[i].t_s) << method;
  }
}

class AscentCase : public ::testing::TestWithParam<std::string> {};

TEST_P(AscentCase, AdaptiveMethodsAgreeAtTightTolerance) {
  const std::vector<std::string> methods{"rkf45", "rkf78", "dopri87"};
  std::vector<State> finals;
  for (const auto& m : methods) {
    const auto s = load(GetParam(), {"integrator.method=" + m, "integrator.tolerance=1e-12"});
    finals.push_back(propagate(s).x);
  }
  for (std::size_t i = 0; i < finals.size(); ++i)
    for (std::size_t j = i + 1; j < finals.size(); ++j) {
      EXPECT_LT(position_diff(finals[i], finals[j]), 1.0) << methods[i] << " vs " << methods[j];
      EXPECT_LT(velocity_diff(finals[i], finals[j]), 1e-3) << methods[i] << " vs " << methods[j];
      EXPECT_NEAR(finals[i][6], finals[j][6], 1e-9);
    }
}

TEST_P(AscentCase, Rk4ConvergesAtFourthOrder) {
  const State ref = propagate(load(GetParam(), {"integrator.method=dopri87", "integrator.tolerance=1e-13"})).x;
  std::vector<double> err;
  for (const char* h : {"3.2", "1.6", "0.8", "0.4"})
    err.push_back(position_diff(propagate(load(GetParam(), {"integrator.method=rk4", std::string("integrator.step_s=") + h})).x, ref));
  std::printf("  %s RK4 position error vs DOPRI8(7)@1e-13, h = 3.2/1.6/0.8/0.4 s: %.3e %.3e %.3e %.3e m\n",
              GetParam().c_str(), err[0], err[1], err[2], err[3]);
  // Halving h divides a 4th-order global error by 16; allow the pre-asymptotic spread.
  for (std::size_t k = 0; k + 1 < err.size(); ++k) {
    const double ratio = err[k] / err[k + 1];
    EXPECT_GT(ratio, 12.0) << "h step " << k << " errors " << err[k] << " " << err[k + 1];
    EXPECT_LT(ratio, 20.0) << "h step " << k << " errors " << err[k] << " " << err[k + 1];
  }
}

TEST_P(AscentCase, IndependentOdeintRkf78AgreesWithoutEventHandling) {
  const auto s = load(GetParam(), {"integrator.method=dopri87", "integrator.tolerance=1e-13"});
  const State ref = propagate(s).x;
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  using Arr = std::array<double, 7>;
  namespace oi = boost::numeric::odeint;
  // odeint integrates each interval between the scenario's scheduled instants (burn start/end,
  // phase starts, guidance nodes, staging — inputs, not located by us). Within an interval the
  // schedule-dependent part of the model is that of the interval; the state-dependent sections
  // (altitude, Mach) are chosen from the state at every call, and odeint's own error control
  // steps across those kinks, as a hand-rolled script would.
  std::vector<double> cuts = sys.time_events();
  cuts.push_back(sys.config().end.end_time_s);
  std::sort(cuts.begin(), cuts.end());
  Arr x = sys.initial_state();
  double t = 0.0;
  for (double tc : cuts) {
    if (!(tc > t) || tc > sys.config().end.end_time_s) continue;
    const double t_mid = 0.5 * (t + tc);
    auto rhs = [&](const Arr& xs, Arr& dx, double ts) {
      auto mode = sys.initial_mode(t_mid, xs.data());
      const auto here = sys.initial_mode(ts, xs.data());
      mode.atmosphere_section = here.atmosphere_section;
      mode.cd_segment = here.cd_segment;
      sys.rhs(ts, xs.data(), dx.data(), mode);
    };
    oi::integrate_adaptive(oi::make_controlled<oi::runge_kutta_fehlberg78<Arr>>(1e-12, 1e-12), rhs, x, t, tc,
                           1e-3);
    t = tc;
    for (const auto& sep : sys.config().separations)
      if (sep.time_s == tc) x[6] -= sys.config().stages[static_cast<std::size_t>(sep.stage)].inert_mass_kg;
  }
  State xo;
  for (int i = 0; i < 7; ++i) xo[i] = x[static_cast<std::size_t>(i)];
  EXPECT_LT(position_diff(xo, ref), 1.0);
  EXPECT_LT(velocity_diff(xo, ref), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Spec7, AscentCase, ::testing::Values("mav_open_loop", "mav_two_stage_gravity_turn"));

double mass_flow(double thrust, double isp) { return thrust / (constants::g0 * isp); }

TEST(MavOpenLoop, MassFollowsTheRocketEquation) {
  const State x = propagate(load("mav_open_loop")).x;
  EXPECT_NEAR(x[6], 227.0 - 60.0 * mass_flow(5300.0, 328.6), 1e-9);
}

TEST(MavTwoStage, MassFollowsTheRocketEquationAndStaging) {
  const State x = propagate(load("mav_two_stage_gravity_turn")).x;
  EXPECT_NEAR(x[6], 227.0 - 70.0 * mass_flow(5300.0, 328.6) - 25.0 - 50.0 * mass_flow(2700.0, 328.6), 1e-9);
}

TEST(MavTwoStage, EndsInAClosedOrbitHavingStayedBelow320Km) {
  const auto f = propagate(load("mav_two_stage_gravity_turn"));
  const Vec3<double> r{f.x[0], f.x[1], f.x[2]}, v{f.x[3], f.x[4], f.x[5]};
  const double mu = constants::mars::mu;
  EXPECT_LT(0.5 * squared_norm(v) - mu / norm(r), 0.0);  // bound
  const double a = 1.0 / (2.0 / norm(r) - squared_norm(v) / mu);
  const double e = std::sqrt(1.0 - squared_norm(cross(r, v)) / (mu * a));
  EXPECT_GT(a * (1.0 - e) - constants::mars::reference_radius, 0.0);  // periapsis above ground
  for (const auto& ev : f.rep.events) EXPECT_EQ(ev.detail.find("h=320"), std::string::npos) << ev.detail;
}


// ---- Independent physics helpers (typed from the published model, docs/model.md, not read
// from lib/): Mars constants, the Mars-GRAM 2005 temperature fit (§4.1), R* and γ (§4.5). --------
namespace spec {
constexpr double mu = 4.2828314e13;      // docs/model.md §3 [m^3/s^2]
constexpr double radius = 3396.0e3;      // docs/model.md §3, MOLA sphere [m]
constexpr double omega = 7.088e-5;       // docs/model.md §3 [rad/s] about +z
constexpr double gamma = 1.35;           // docs/model.md §4.5
constexpr double r_star = 8.3144598 / 0.04334;  // docs/model.md §4.5 [J/(kg K)]
// Temperature-section boundaries [km MOLA], Petrovic-T Table 7.1, and the 320 km validity limit of
// the density fit (docs/model.md §4.1), above which trajopt switches to the exponential tail (an event).
constexpr std::array<double, 4> t_boundaries_km{5.04, 35.53, 75.07, 170.05};
constexpr double fit_limit_km = 320.0;
// C_D knots (docs/model.md §5).
constexpr std::array<double, 5> cd_knots{0.5, 1.0, 1.3, 2.5, 4.0};

double temperature(double h_m) {  // docs/model.md §4.1 full-precision coefficients, p0, p1, ...
  static const std::vector<std::vector<double>> tc{
      {1.941652034325321e2, 3.415126502921027},
      {2.220519114287426e2, -2.129543575042308, 5.776725906697e-3},
      {-1.166700024356974e4, 1.407033824881397e3, -68.293490289773885, 1.732604336852450, -2.4282109172326e-2,
       1.785414835183911e-4, -5.388211105876920e-7},
      {2.235938205082397e5, -1.522453634203182e4, 4.473778178802255e2, -7.404992496139436, 7.5523662530184e-2,
       -4.862260819979541e-4, 1.930903736685301e-6, -4.327597099336157e-9, 4.194150230099975e-12},
      {136.5}};
  const double hk = h_m * 1e-3;
  std::size_t s = 0;
  while (s < t_boundaries_km.size() && hk >= t_boundaries_km[s]) ++s;
  double T = 0.0, p = 1.0;
  for (double c : tc[s]) {
    T += c * p;
    p *= hk;
  }
  return T;
}

double altitude(const double* x) { return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - radius; }

double mach(const double* x) {  // |V − Ω×r| / sqrt(γ R* T(h)), docs/model.md §4.5
  const double gx = x[3] + omega * x[1], gy = x[4] - omega * x[0], gz = x[5];
  return std::sqrt(gx * gx + gy * gy + gz * gz) / std::sqrt(gamma * r_star * temperature(altitude(x)));
}
}  // namespace spec

// Same propagation as propagate(), but with the trajectory rows (every event instant is a row).
mission::PropagationReport propagate_rows(const scenario::Scenario& s) {
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const State x0 = mission::to_state<7>(sys.initial_state());
  auto rep = mission::run_propagation(sys, s.integrator, 0.0, x0, sys.config().end.end_time_s, 0.0, true);
  EXPECT_TRUE(rep.success()) << rep.message;
  return rep;
}

// The trajectory row written at an event instant (the last one: after the event's mode change).
const output::TrajectoryRow* row_at(const mission::PropagationReport& rep, double t) {
  const output::TrajectoryRow* found = nullptr;
  for (const auto& r : rep.trajectory)
    if (std::abs(r.t_s - t) <= 1e-12 * std::max(1.0, std::abs(t))) found = &r;
  return found;
}

// Settings under which every method is exercised by the event / orbit checks below.
const std::vector<std::vector<std::string>>& all_methods() {
  static const std::vector<std::vector<std::string>> m{
      {"integrator.method=rk4", "integrator.step_s=0.1"},
      {"integrator.method=rkf45", "integrator.tolerance=1e-11"},
      {"integrator.method=rkf78", "integrator.tolerance=1e-12"},
      {"integrator.method=dopri87", "integrator.tolerance=1e-12"},
      {"integrator.method=tsi", "integrator.order=20", "integrator.tolerance=1e-13"},
      {"integrator.method=tsi", "integrator.order=auto", "integrator.tolerance=1e-10"}};
  return m;
}

std::string label(const std::vector<std::string>& sets) {
  std::string l;
  for (const auto& x : sets) l += x + " ";
  return l;
}

// docs/model.md §8: a state event must be stopped on exactly, never stepped across. At every
// altitude_section event the altitude equals the section boundary; at every mach_section event
// the Mach number equals the C_D knot — both recomputed here from the row's Cartesian state with
// the published constants, not taken from trajopt's derived columns alone. The sequence of
// crossings is also the expected one (rising through every boundary the ascent reaches, in order),
// so a run that raised no events at all cannot pass.
TEST_P(AscentCase, StateEventsLieOnTheirSwitchingSurfaces) {
  const bool v2 = GetParam() == "mav_two_stage_gravity_turn";
  // V1 ends at 39.6 km (only 5.04 and 35.53 km crossed); V2 climbs to ~302 km by 600 s.
  const std::vector<double> expected_alt_km =
      v2 ? std::vector<double>{5.04, 35.53, 75.07, 170.05} : std::vector<double>{5.04, 35.53};
  double worst_dh = 0.0, worst_dm = 0.0, worst_dm_col = 0.0;
  for (const auto& sets : all_methods()) {
    const auto rep = propagate_rows(load(GetParam(), sets));
    std::vector<double> alt_km, mach_knots;
    for (const auto& ev : rep.events) {
      if (ev.event != "altitude_section" && ev.event != "mach_section") continue;
      const auto* row = row_at(rep, ev.t_s);
      ASSERT_NE(row, nullptr) << label(sets) << ev.event << " at " << ev.t_s << " has no trajectory row";
      const double x[7] = {row->x_m, row->y_m, row->z_m, row->vx_mps, row->vy_mps, row->vz_mps, row->mass_kg};
      if (ev.event == "altitude_section") {
        // the nearest fit boundary (or the 320 km limit) is the surface it must lie on
        double b = spec::fit_limit_km;
        for (double bk : spec::t_boundaries_km)
          if (std::abs(spec::altitude(x) - bk * 1e3) < std::abs(spec::altitude(x) - b * 1e3)) b = bk;
        const double dh = std::abs(spec::altitude(x) - b * 1e3);
        worst_dh = std::max(worst_dh, dh);
        EXPECT_LT(dh, 1e-6) << label(sets) << ev.detail << " at t = " << ev.t_s;
        EXPECT_LT(std::abs(row->altitude_m - b * 1e3), 1e-6) << label(sets) << ev.detail;
        alt_km.push_back(b);
      } else {
        // Mach at the event, from the state: the knot it lies on is the nearest one
        const double m = spec::mach(x);
        double k = spec::cd_knots[0];
        for (double kk : spec::cd_knots)
          if (std::abs(m - kk) < std::abs(m - k)) k = kk;
        worst_dm = std::max(worst_dm, std::abs(m - k) / k);
        worst_dm_col = std::max(worst_dm_col, std::abs(row->mach - k) / k);
        EXPECT_LT(std::abs(m - k) / k, 1e-9) << label(sets) << ev.detail << " at t = " << ev.t_s << ": M = " << m;
        EXPECT_LT(std::abs(row->mach - k) / k, 1e-9) << label(sets) << ev.detail << ": mach column " << row->mach;
        mach_knots.push_back(k);
      }
    }
    EXPECT_EQ(alt_km, expected_alt_km) << label(sets);
    // Mach rises monotonically through every knot in both cases (stage 1 alone reaches Mach > 7).
    EXPECT_EQ(mach_knots, std::vector<double>(spec::cd_knots.begin(), spec::cd_knots.end())) << label(sets);
  }
  std::printf("  %s worst |h - boundary| %.3e m, worst |M - knot|/knot %.3e (from state), %.3e (mach column)\n",
              GetParam().c_str(), worst_dh, worst_dm, worst_dm_col);
}

// V2 "ends in a closed orbit below 320 km" (docs/model.md §9), for every method: energy < 0 at 600 s,
// periapsis above the surface, altitude at 600 s below 320 km, and the altitude events at the
// fit's section boundaries (5.04, 35.53, 75.07, 170.05 km) DID occur, each once and
// rising, so "no event at 320 km" means the ascent really stayed below the fit's limit.
TEST(MavTwoStage, ClosedOrbitBelow320KmWithEveryAltitudeEventRaised) {
  for (const auto& sets : all_methods()) {
    const auto rep = propagate_rows(load("mav_two_stage_gravity_turn", sets));
    ASSERT_EQ(rep.final_x.size(), 7u);
    const double* x = rep.final_x.data();
    EXPECT_DOUBLE_EQ(rep.final_time_s, 600.0) << label(sets);
    const double rn = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    const double v2 = x[3] * x[3] + x[4] * x[4] + x[5] * x[5];
    const double energy = 0.5 * v2 - spec::mu / rn;
    EXPECT_LT(energy, 0.0) << label(sets);  // closed
    const double a = 1.0 / (2.0 / rn - v2 / spec::mu);
    const double hx = x[1] * x[5] - x[2] * x[4], hy = x[2] * x[3] - x[0] * x[5], hz = x[0] * x[4] - x[1] * x[3];
    const double e = std::sqrt(std::max(0.0, 1.0 - (hx * hx + hy * hy + hz * hz) / (spec::mu * a)));
    EXPECT_GT(a * (1.0 - e) - spec::radius, 0.0) << label(sets);  // periapsis above the surface
    EXPECT_LT(rn - spec::radius, spec::fit_limit_km * 1e3) << label(sets);
    EXPECT_GT(rn - spec::radius, spec::t_boundaries_km.back() * 1e3) << label(sets);  // but above the last T boundary
    std::vector<std::string> alt_events;
    for (const auto& ev : rep.events)
      if (ev.event == "altitude_section") alt_events.push_back(ev.detail);
    ASSERT_EQ(alt_events.size(), spec::t_boundaries_km.size()) << label(sets);
    for (std::size_t i = 0; i < alt_events.size(); ++i) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "h=%g km rising", spec::t_boundaries_km[i]);
      EXPECT_NE(alt_events[i].find(buf), std::string::npos) << label(sets) << alt_events[i] << " expected " << buf;
      EXPECT_EQ(alt_events[i].find("h=320"), std::string::npos) << label(sets) << alt_events[i];
    }
    std::printf("  %s: h(600 s) = %.6f km, periapsis %.6f km, energy %.6e J/kg\n", label(sets).c_str(),
                (rn - spec::radius) * 1e-3, (a * (1.0 - e) - spec::radius) * 1e-3, energy);
  }
}

// Absolute tolerances below rtol·|x| (1e-13 × 3.4e6 m = 3.4e-7 m, 1e-13 × 3e3 m/s = 3e-10 m/s), so
// the relative tolerance governs every method (the presets' 1e-6 m would dominate otherwise).
const std::vector<std::string>& tight_atol() {
  static const std::vector<std::string> a{"integrator.atol_position_m=1e-9", "integrator.atol_velocity_mps=1e-12",
                                          "integrator.atol_mass_kg=1e-12"};
  return a;
}
// Cross-integrator limits, ~20x the spread measured (Release -O2) with the settings of
// AllIntegratorsAgreeTightlyOnTheFinalState (rtol 1e-13, tight_atol()):
//   V1 all four: 1.0e-8 m, 6.6e-10 m/s (RKF7(8) is the outlier); DOPRI8(7) vs TSI: 7.8e-10 m, 3.6e-12 m/s
//   V2 all four: 2.4e-6 m, 9.0e-9 m/s (RKF7(8) again; the other three within 3.5e-7 m);
//      DOPRI8(7) vs TSI: 3.0e-9 m, 7.1e-12 m/s
constexpr double LIMIT_R_V1 = 2e-7, LIMIT_V_V1 = 1e-8, LIMIT_R_V2 = 5e-5, LIMIT_V_V2 = 2e-7;
constexpr double PAIR_R_V1 = 2e-8, PAIR_V_V1 = 1e-10, PAIR_R_V2 = 5e-8, PAIR_V_V2 = 2e-10;
// Independent-reference limits, ~20x the script's own change when its RK4 step is halved from
// 0.01 to 0.005 s (V1: 1.9e-9 m, 1.2e-12 m/s; V2: 4.5e-9 m, 1.1e-11 m/s; from 0.02 to 0.01 s the
// change is smaller still, 2.6e-10 / 1.5e-9 m: the script is at its rounding floor, truncation
// error is below it). Trajopt's own error at the settings used there is ~1e-9 m.
constexpr double REF_R_V1 = 4e-8, REF_V_V1 = 3e-11, REF_R_V2 = 1e-7, REF_V_V2 = 2e-10;

// Tight cross-integrator agreement (beside the 1 m / 1 mm/s requirement above): three RK
// pairs and TSI, each at a tight tolerance, on the final state. LIMIT_R / LIMIT_V are set ~10-30×
// above the measured spread (see the printout and the comment on the constants).
TEST_P(AscentCase, AllIntegratorsAgreeTightlyOnTheFinalState) {
  const std::vector<std::vector<std::string>> methods{
      {"integrator.method=rkf45", "integrator.tolerance=1e-13"},
      {"integrator.method=rkf78", "integrator.tolerance=1e-13"},
      {"integrator.method=dopri87", "integrator.tolerance=1e-13"},
      {"integrator.method=tsi", "integrator.order=20", "integrator.tolerance=1e-13"}};
  std::vector<State> finals;
  for (auto m : methods) {
    for (const auto& a : tight_atol()) m.push_back(a);
    finals.push_back(propagate(load(GetParam(), m)).x);
  }
  double dr_max = 0.0, dv_max = 0.0, dm_max = 0.0;
  for (std::size_t i = 0; i < finals.size(); ++i)
    for (std::size_t j = i + 1; j < finals.size(); ++j) {
      const double dr = position_diff(finals[i], finals[j]), dv = velocity_diff(finals[i], finals[j]);
      std::printf("  %s %-28s vs %-28s |dr| %.3e m |dv| %.3e m/s |dm| %.3e kg\n", GetParam().c_str(),
                  methods[i][0].c_str() + 18, methods[j][0].c_str() + 18, dr, dv, std::abs(finals[i][6] - finals[j][6]));
      dr_max = std::max(dr_max, dr);
      dv_max = std::max(dv_max, dv);
      dm_max = std::max(dm_max, std::abs(finals[i][6] - finals[j][6]));
    }
  std::printf("  %s spread: |dr| %.3e m, |dv| %.3e m/s, |dm| %.3e kg\n", GetParam().c_str(), dr_max, dv_max, dm_max);
  const bool v2 = GetParam() == "mav_two_stage_gravity_turn";
  const double limit_r = v2 ? LIMIT_R_V2 : LIMIT_R_V1, limit_v = v2 ? LIMIT_V_V2 : LIMIT_V_V1;
  EXPECT_LT(dr_max, limit_r);
  EXPECT_LT(dv_max, limit_v);
  EXPECT_LT(dm_max, 1e-11);
  // The two high-order methods (DOPRI8(7), TSI order 20) agree far more closely still.
  EXPECT_LT(position_diff(finals[2], finals[3]), v2 ? PAIR_R_V2 : PAIR_R_V1);
  EXPECT_LT(velocity_diff(finals[2], finals[3]), v2 ? PAIR_V_V2 : PAIR_V_V1);
}

// Final state against an independent pure-Python re-implementation of the model
// (tests/reference/independent_ascent.py: RK4 with its own event location, constants typed from
// the published model, nothing read from trajopt). Numbers below are its output for
//   python3 tests/reference/independent_ascent.py v1 0.005
//   python3 tests/reference/independent_ascent.py v2 0.005
// Trajopt side: DOPRI8(7) at 1e-14 and TSI order 25 at 1e-15, absolute tolerances 1e-10 m,
// 1e-13 m/s (their own error is then ~1e-9 m, well inside the limits).
TEST_P(AscentCase, MatchesTheIndependentPythonReference) {
  const bool v2 = GetParam() == "mav_two_stage_gravity_turn";
  State ref;
  // state events (mach_section / altitude_section, in time order), same script output
  const std::vector<double> ref_events =
      v2 ? std::vector<double>{5.5560760227213, 10.9392821536779, 14.1337247152597, 23.2078176846245, 26.5168083081586,
                               38.8346123219242, 58.8087798928647, 93.4350114468508, 192.393702886964}
         : std::vector<double>{5.5560760227213, 10.9392821536779, 14.1337247152597, 23.2078176846245, 26.5168083081586,
                               38.5596718562121, 57.1144537533478};
  if (v2)
    ref << 68375.593467087761, 3178918.5695654624, 1889146.0430590324, -2878.0660684123409, -975.61639433075788,
        1862.0462653203451, 44.977357344238705;
  else
    ref << 834591.12896379502, 3093561.5805662647, 1239532.7541350534, -359.73209453583701, 1317.7376049598979,
        956.51867356426249, 128.31778584084569;
  const double limit_r = v2 ? REF_R_V2 : REF_R_V1, limit_v = v2 ? REF_V_V2 : REF_V_V1;
  for (auto m : std::vector<std::vector<std::string>>{
           {"integrator.method=dopri87", "integrator.tolerance=1e-14"},
           {"integrator.method=tsi", "integrator.order=25", "integrator.tolerance=1e-15"}}) {
    m.insert(m.end(), {"integrator.atol_position_m=1e-10", "integrator.atol_velocity_mps=1e-13"});
    const auto f = propagate(load(GetParam(), m));
    const State x = f.x;
    // event instants too: the script's event times change by <= 3e-12 s between h = 0.01 and
    // 0.005 s; limit 1e-10 s.
    std::vector<double> got;
    for (const auto& ev : f.rep.events)
      if (ev.event == "altitude_section" || ev.event == "mach_section") got.push_back(ev.t_s);
    ASSERT_EQ(got.size(), ref_events.size()) << m[0];
    double dt_max = 0.0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      dt_max = std::max(dt_max, std::abs(got[i] - ref_events[i]));
      EXPECT_NEAR(got[i], ref_events[i], 1e-10) << m[0] << " state event " << i;
    }
    std::printf("  %s %s state-event times vs independent_ascent.py: max |dt| %.3e s\n", GetParam().c_str(),
                m[0].c_str() + 18, dt_max);
    std::printf("  %s %s vs independent_ascent.py: |dr| %.3e m |dv| %.3e m/s |dm| %.3e kg\n", GetParam().c_str(),
                m[0].c_str() + 18, position_diff(x, ref), velocity_diff(x, ref), std::abs(x[6] - ref[6]));
    EXPECT_LT(position_diff(x, ref), limit_r) << m[0];
    EXPECT_LT(velocity_diff(x, ref), limit_v) << m[0];
    EXPECT_NEAR(x[6], ref[6], 1e-11) << m[0];  // script: 3e-14 kg between step sizes
  }
}
}  // namespace
}  // namespace trajopt
