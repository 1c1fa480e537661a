// mission::AscentProblem against hand-computed values: the GLOM bookkeeping of SPEC §6, the
// insertion burn of seed-001 §2.5 (test vector, errata for eqs. 6.11/6.14), the apoapsis
// equality measured by Kepler's elements from the burnout state, finite failures instead of
// exceptions, forward vs central differences, and SLSQP from the scenario's start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/elements.hpp"
#include "core/vec3.hpp"
#include "mission/ascent_problem.hpp"
#include "models/propulsion.hpp"
#include "optimise/gradients.hpp"
#include "optimise/nlopt_slsqp.hpp"
#include "output/csv.hpp"
#include "scenario/load.hpp"

namespace {

using trajopt::mission::AscentProblem;
namespace sc = trajopt::scenario;
namespace opt = trajopt::optimise;

const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";

sc::Scenario load(std::vector<std::string> sets = {}) { return sc::load_scenario(baseline, sets); }

std::size_t seed_index(const std::string& name) {
  const auto& n = sc::ascent_parameter_names();
  return static_cast<std::size_t>(std::find(n.begin(), n.end(), name) - n.begin());
}

// ---- seed-001 digest §2.5 test vector through the elements::/models:: functions -----------
TEST(InsertionBurn, Seed001TestVector) {
  // Inputs of the digest (μ_M = 4.283e13, R_M = 3389.5 km, g0 = 9.80665, Isp = 328.6 s).
  const double mu = 4.283e13, R = 3389.5e3, r = R + 100e3, V = 3300.0, gamma = 10.0 * M_PI / 180.0;
  const double a_target = 3909.5e3, m2 = 100.0, isp = 328.6;
  const auto ap = trajopt::elements::apsides_from_flight_state(r, V, gamma, mu);
  EXPECT_NEAR((ap.periapsis_m - R) / 1e3, -899.96, 0.01);  // sub-orbital before the burn
  EXPECT_NEAR((ap.apoapsis_m - R) / 1e3, 392.77, 0.01);
  const double Va = trajopt::elements::speed_at_radius(r, V, ap.apoapsis_m, mu);
  EXPECT_NEAR(Va, 2998.31, 0.01);
  EXPECT_NEAR(trajopt::elements::vis_viva_speed(ap.apoapsis_m, a_target, mu), 3419.42, 0.01);
  const double dv = trajopt::elements::insertion_delta_v(ap.apoapsis_m, Va, a_target, mu);
  EXPECT_NEAR(dv, 421.11, 0.01);  // positive: the corrected eq. 6.14 raises the speed
  EXPECT_NEAR(trajopt::models::propellant_for_delta_v(m2, dv, isp), 12.250, 0.001);
}

// ---- objective: GLOM = payload + inerts + ṁ1 t_1 + ṁ2 t_2 + reserve (constant thrust) -----
TEST(AscentProblem, GlomIsPayloadInertsBurnedPropellantAndReserve) {
  const AscentProblem p(load());
  std::vector<double> x = p.nominal_point();
  x.back() = 1.75;  // any reserve inside its bounds
  const auto params = p.parameters(x.data());
  const double t1 = params[seed_index("t_1")], t2 = params[seed_index("t_2")];
  // Typed from SPEC §6 / the scenario: 5300 N and 2700 N at Isp 328.6 s, g0 = 9.80665.
  const double mdot1 = 5300.0 / (9.80665 * 328.6), mdot2 = 2700.0 / (9.80665 * 328.6);
  const double glom = 5.0 + 25.0 + 20.0 + mdot1 * t1 + mdot2 * t2 + 1.75;
  const opt::Evaluation e = p.evaluate(x.data());
  EXPECT_NEAR(e.objective * AscentProblem::objective_scale_kg, glom, 1e-9);
  EXPECT_NEAR(mdot1, 1.6447, 1e-4);  // seed-001 digest §1.1 [DERIVED]
  EXPECT_NEAR(mdot2, 0.8379, 1e-4);
  const auto ev = p.ascent(x.data(), false);
  EXPECT_NEAR(ev.stage_propellant_kg[0], mdot1 * t1, 1e-9);
  EXPECT_NEAR(ev.stage_propellant_kg[1], mdot2 * t2, 1e-9);
}

// ---- constraints at the insertion state, recomputed with elements::/models:: ---------------
TEST(AscentProblem, InsertionConstraintsMatchTheRocketEquationAtTheApoapsisState) {
  const AscentProblem p(load());
  std::vector<double> x = p.nominal_point();
  x.back() = 2.0;
  const auto ev = p.ascent(x.data(), false);
  ASSERT_TRUE(ev.reached_insertion) << ev.failure;
  const auto& s = p.scenario();
  const auto& xa = ev.propagation.pre_event_x;
  ASSERT_EQ(xa.size(), 7u);
  const trajopt::Vec3<double> r{xa[0], xa[1], xa[2]}, v{xa[3], xa[4], xa[5]};
  // At the coast apoapsis the mass is payload + stage-2 inert + reserve (everything else burned).
  EXPECT_NEAR(xa[6], 5.0 + 20.0 + 2.0, 1e-9);
  const double rp_target = s.parameter("a")->value * (1.0 - s.parameter("e")->value);
  const double dv = trajopt::elements::insertion_delta_v(norm(r), norm(v), s.parameter("a")->value, s.body.mu_m3ps2);
  const double dm = trajopt::models::propellant_for_delta_v(27.0, dv, 328.6);
  const opt::Evaluation e = p.evaluate(x.data());
  ASSERT_TRUE(e.ok) << e.reason;
  ASSERT_EQ(e.eq.size(), 1u);
  ASSERT_EQ(e.ineq.size(), 5u);
  EXPECT_NEAR(e.eq[0], (norm(r) - rp_target) / 1000.0, 1e-9);
  EXPECT_NEAR(e.ineq[0], dm - 2.0, 1e-9);
  const double i = ev.final_inclination_deg;
  EXPECT_NEAR(e.ineq[1], (i - 45.0) - 0.2, 1e-12);
  EXPECT_NEAR(e.ineq[2], (45.0 - i) - 0.2, 1e-12);
  EXPECT_NEAR(e.ineq[3], 35.0 - 35.0, 1e-12);  // nominal eps_T1 = 35 deg, the launch limit
  EXPECT_NEAR(e.ineq[4], 0.0, 1e-6);           // a true apoapsis: no radial velocity
  // The burn leaves the vehicle on the target orbit: a(1 − e) × a(1 + e) when the coast
  // apoapsis is at the target periapsis radius (here within the nominal's miss).
  EXPECT_NEAR(ev.final_apoapsis_altitude_m + ev.final_periapsis_altitude_m + 2 * s.body.radius_m,
              2 * s.parameter("a")->value, 1e-3);
}

// ---- the equality measures the coast apoapsis: Kepler from the burnout state --------------
TEST(AscentProblem, CoastAtTheTargetApoapsisGivesZeroEqualityViolation) {
  // First: the apoapsis of the osculating orbit at stage-2 burnout (no thrust, no drag above
  // the fit's 320 km, no J2) — independent of the event location in the propagation.
  sc::Scenario s = load();
  const AscentProblem p0(s);
  std::vector<double> x = p0.nominal_point();
  const auto ev0 = p0.ascent(x.data(), true);
  ASSERT_TRUE(ev0.reached_insertion) << ev0.failure;
  const auto params = p0.parameters(x.data());
  const double t_burnout = params[seed_index("t_1")] + params[seed_index("t_c1")] + params[seed_index("t_2")];
  const trajopt::output::TrajectoryRow* row = nullptr;
  for (const auto& r : ev0.propagation.trajectory)
    if (r.t_s == t_burnout && r.phase == "coast") row = &r;
  ASSERT_NE(row, nullptr) << "no trajectory row at stage-2 burnout";
  ASSERT_GT(row->altitude_m, 330e3);  // above the atmosphere fit: drag is negligible
  const trajopt::Vec3<double> rb{row->x_m, row->y_m, row->z_m}, vb{row->vx_mps, row->vy_mps, row->vz_mps};
  const double r_apo = trajopt::elements::apsides_from_state(rb, vb, s.body.mu_m3ps2).apoapsis_m;
  EXPECT_NEAR(ev0.coast_apoapsis_radius_m, r_apo, 1.0);  // drag above 330 km: < 1 m
  // Then: a target whose periapsis radius is exactly that apoapsis → zero violation.
  const double e = s.parameter("e")->value;
  const double a_new = ev0.coast_apoapsis_radius_m / (1.0 - e);
  sc::Scenario s2 = load({"ascent_parameters.a=" + trajopt::output::format_double(a_new)});
  const AscentProblem p2(s2);
  const opt::Evaluation ev = p2.evaluate(x.data());
  ASSERT_TRUE(ev.ok) << ev.reason;
  EXPECT_LT(std::fabs(ev.eq[0]), 1e-9);  // km
}

// ---- failures are finite evaluations, never exceptions ------------------------------------
TEST(AscentProblem, FailedPropagationGivesAFiniteFailure) {
  const AscentProblem p(load({"integrator.max_steps=5"}));
  const std::vector<double> x = p.nominal_point();
  opt::Evaluation e;
  ASSERT_NO_THROW(e = p.evaluate(x.data()));
  EXPECT_FALSE(e.ok);
  EXPECT_FALSE(e.reason.empty());
  EXPECT_TRUE(std::isfinite(e.objective));
  for (double v : e.eq) EXPECT_TRUE(std::isfinite(v));
  for (double v : e.ineq) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(opt::assess(e, 1e-3).failed);
}

TEST(AscentProblem, UnreachableTargetGivesAFiniteFailureWithTheApoapsisMiss) {
  // Too much energy: the coast apoapsis r lies beyond 2·a_target, where vis-viva has no speed
  // for the target orbit (2/r − 1/a_target < 0).
  const AscentProblem p(load({"ascent_parameters.t_v.value=5", "ascent_parameters.t_1.value=55",
                              "ascent_parameters.t_c1.value=300", "ascent_parameters.t_2.value=28"}));
  const std::vector<double> x = p.nominal_point();
  const opt::Evaluation e = p.evaluate(x.data());
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("unreachable"), std::string::npos) << e.reason;
  EXPECT_TRUE(std::isfinite(e.objective));
  const auto ev = p.ascent(x.data(), false);
  const double a_target = p.scenario().parameter("a")->value;
  EXPECT_GT(ev.coast_apoapsis_radius_m, 2.0 * a_target);
  EXPECT_NEAR(e.eq[0], (ev.coast_apoapsis_radius_m - ev.target_periapsis_radius_m) / 1000.0, 1e-9);  // the miss, km
  for (double v : e.ineq) EXPECT_TRUE(std::isfinite(v));
}

TEST(AscentProblem, ImpactIsAFailureNotAnException) {
  // Barely any stage-1 burn: the vehicle falls back onto Mars during the coast.
  const AscentProblem p(load({"ascent_parameters.t_1.value=1", "ascent_parameters.t_1.lower=1",
                              "ascent_parameters.t_v.value=0.5", "ascent_parameters.t_v.lower=0"}));
  const std::vector<double> x = p.nominal_point();
  const opt::Evaluation e = p.evaluate(x.data());
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reason.find("impact"), std::string::npos) << e.reason;
}

// ---- bounds: the launch constraint caps eps_T1; the reserve has finite bounds --------------
TEST(AscentProblem, LaunchAngleBoundAndVariables) {
  const AscentProblem p(load({"ascent_parameters.eps_T1.upper=60", "target.max_launch_angle_from_vertical_deg=30"}));
  const auto names = p.variable_names();
  ASSERT_EQ(names.size(), 8u);
  EXPECT_EQ(names.front(), "t_v");
  EXPECT_EQ(names.back(), "insertion_reserve_kg");
  EXPECT_EQ(names[2], "eps_T1");
  EXPECT_EQ(p.upper()[2], 30.0);
  EXPECT_EQ(p.lower().back(), 0.0);
  EXPECT_EQ(p.upper().back(), 25.0);  // payload + stage-2 inert
  EXPECT_EQ(p.constraint_names().size(), p.n_constraints());
  // parameters.csv shows the effective bounds.
  const auto x = p.nominal_point();
  const auto rows = p.parameter_rows(x.data());
  ASSERT_EQ(rows.size(), 15u);
  EXPECT_EQ(rows[seed_index("eps_T1")].upper, 30.0);
  EXPECT_EQ(rows.back().name, "insertion_reserve_kg");
  EXPECT_TRUE(rows.back().active);
}

TEST(AscentProblem, RejectsExplicitModeScenarios) {
  const auto s = sc::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_open_loop.yaml");
  EXPECT_THROW(AscentProblem{s}, std::invalid_argument);
}

// ---- gradients: forward and central differences agree ------------------------------------
TEST(AscentProblem, ForwardAndCentralDifferencesAgree) {
  const AscentProblem pf(load());
  const AscentProblem pc(load({"optimiser.gradient=central"}));
  const std::vector<double> x = pf.nominal_point();
  opt::Gradient gf, gc;
  const auto st_f = opt::finite_difference_gradient(pf, x.data(), pf.evaluate(x.data()), opt::FdScheme::forward, gf);
  const auto st_c = opt::finite_difference_gradient(pc, x.data(), pc.evaluate(x.data()), opt::FdScheme::central, gc);
  ASSERT_TRUE(st_f.ok) << st_f.reason;
  ASSERT_TRUE(st_c.ok) << st_c.reason;
  const std::size_t n = pf.dimension(), m = pf.n_constraints();
  double worst = 0;
  for (std::size_t row = 0; row <= m; ++row) {
    double row_norm = 0;  // entries are compared relative to their row's largest entry
    for (std::size_t i = 0; i < n; ++i)
      row_norm = std::max(row_norm, std::fabs(row == 0 ? gc.objective[i] : gc.jacobian[(row - 1) * n + i]));
    if (row_norm < 1e-6) continue;  // rows that are ~0 everywhere (radial velocity at apoapsis)
    for (std::size_t i = 0; i < n; ++i) {
      const double f = row == 0 ? gf.objective[i] : gf.jacobian[(row - 1) * n + i];
      const double c = row == 0 ? gc.objective[i] : gc.jacobian[(row - 1) * n + i];
      worst = std::max(worst, std::fabs(f - c) / row_norm);
    }
  }
  RecordProperty("max_forward_central_disagreement", std::to_string(worst));
  // Forward differences are first order: h ≈ 1e-5·scale gives a truncation error ~1e-5·|f''|
  // relative; 1e-3 leaves room for curvature, far below what would mislead SLSQP.
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(pf.fd_noise_factor(), 100.0);  // steps sized for tolerance 1e-10, not machine ε
}

// ---- SLSQP from the scenario's start converges to a feasible point -------------------------
// The property is "the nominal start leads the local optimiser to a feasible insertion", not one
// SLSQP path. With forward differences on an adaptive propagation, where a single SLSQP run
// stops depends on the integrator's truncation pattern at the 1e-10 level: over rkf78/dopri87/
// rkf45 × rtol 1e-9…1e-12 (24 settings) single runs stopped infeasible in 1 setting with the
// bracket_root() event location and in 6 with the predicted-crossing location; with restarts 3
// of the latter (rkf78 5e-10, 5e-11, 1e-11) stay stuck — at a point where the apoapsis equality
// itself jumps (second differences ~10² along four parameters at 1e-7 relative steps, identical
// with both locations at that point): a discontinuity of the problem that SLSQP reaches or not
// by path luck, not integration noise. So: the scenario's integrator, one restart from where
// SLSQP stopped (what MBH does anyway), then the physical checks.
TEST(AscentProblem, SlsqpFromTheNominalStartIsFeasible) {
  const auto s = load();
  const AscentProblem p(s);
  opt::LocalOptions lo;
  lo.constraint_tolerance = s.optimiser.constraint_tolerance;
  lo.xtol_rel = s.optimiser.xtol_rel;
  lo.ftol_rel = s.optimiser.ftol_rel;
  lo.max_evaluations = 2000;
  lo.gradient = opt::GradientMode::forward;
  const opt::NloptSlsqp slsqp(lo);
  const std::vector<double> x0 = p.nominal_point();
  auto r = slsqp.solve(p, x0);
  if (!r.feasible) r = slsqp.solve(p, r.x);  // one restart from where it stopped
  ASSERT_TRUE(r.feasible) << opt::to_string(r.status) << ": " << r.message << " violation " << r.violation;
  const auto ev = p.ascent(r.x.data(), false);
  ASSERT_TRUE(ev.reached_insertion);
  EXPECT_NEAR(ev.final_periapsis_altitude_m, 460e3, 1e3);
  EXPECT_NEAR(ev.final_apoapsis_altitude_m, 580e3, 1e3);
  EXPECT_NEAR(ev.final_inclination_deg, 45.0, 0.2 + 1e-3);
  EXPECT_LE(ev.insertion_propellant_kg, ev.insertion_reserve_kg + 1e-3);
  EXPECT_LT(r.objective, p.evaluate(x0.data()).objective);  // lighter than the start
}

}  // namespace
