// mission::AscentProblem against hand-computed values: the GLOM bookkeeping of docs/formulation.md §3, the
// insertion burn of Petrovic-LS §6.3.4 (test vector, errata PL-1/PL-2 for eqs. 6.11/6.14), the apoapsis
// equality measured by Kepler's elements from the burnout state, finite failures instead of
// exceptions, forward vs central differences, and SLSQP from the scenario's start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/elements.hpp"
#include "core/vec3.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/ascent_evaluation.hpp"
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

using P = sc::AscentParameter;
using sc::index;

// ---- Petrovic-LS eqs. 6.11–6.15 test vector through the elements::/models:: functions -----
TEST(InsertionBurn, Seed001TestVector) {
  // Inputs of the test vector (μ_M = 4.283e13, R_M = 3389.5 km, g0 = 9.80665, Isp = 328.6 s).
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
  const double t1 = params[index(P::t_1)], t2 = params[index(P::t_2)];
  // Typed from docs/model.md §9 / the scenario: 5300 N and 2700 N at Isp 328.6 s, g0 = 9.80665.
  const double mdot1 = 5300.0 / (9.80665 * 328.6), mdot2 = 2700.0 / (9.80665 * 328.6);
  const double glom = 5.0 + 25.0 + 20.0 + mdot1 * t1 + mdot2 * t2 + 1.75;
  const opt::Evaluation e = p.evaluate(x.data());
  EXPECT_NEAR(e.objective * AscentProblem::objective_scale_kg, glom, 1e-9);
  EXPECT_NEAR(mdot1, 1.6447, 1e-4);  // docs/model.md §9 (derived)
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
  const double rp_target = s.parameter(P::a)->value * (1.0 - s.parameter(P::e)->value);
  const double dv = trajopt::elements::insertion_delta_v(norm(r), norm(v), s.parameter(P::a)->value, s.body.mu_m3ps2);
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
              2 * s.parameter(P::a)->value, 1e-3);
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
  const double t_burnout = params[index(P::t_1)] + params[index(P::t_c1)] + params[index(P::t_2)];
  const trajopt::output::TrajectoryRow* row = nullptr;
  for (const auto& r : ev0.propagation.trajectory)
    if (r.t_s == t_burnout && r.phase == "coast") row = &r;
  ASSERT_NE(row, nullptr) << "no trajectory row at stage-2 burnout";
  ASSERT_GT(row->altitude_m, 330e3);  // above the atmosphere fit: drag is negligible
  const trajopt::Vec3<double> rb{row->x_m, row->y_m, row->z_m}, vb{row->vx_mps, row->vy_mps, row->vz_mps};
  const double r_apo = trajopt::elements::apsides_from_state(rb, vb, s.body.mu_m3ps2).apoapsis_m;
  EXPECT_NEAR(ev0.coast_apoapsis_radius_m, r_apo, 1.0);  // drag above 330 km: < 1 m
  // Then: a target whose periapsis radius is exactly that apoapsis → zero violation.
  const double e = s.parameter(P::e)->value;
  const double a_new = ev0.coast_apoapsis_radius_m / (1.0 - e);
  sc::Scenario s2 = load({"ascent_parameters.a=" + trajopt::output::format_double(a_new)});
  const AscentProblem p2(s2);
  const opt::Evaluation ev = p2.evaluate(x.data());
  ASSERT_TRUE(ev.ok) << ev.reason;
  EXPECT_LT(std::fabs(ev.eq[0]), 1e-9);  // km
}

// ---- the insertion burn is made from the propellant on board --------------------------------
TEST(AscentProblem, SelfConsistentReserveCoversTheInsertionBurn) {
  // reserve < 0 asks evaluate_ascent for the reserve that exactly covers the burn; the burn then
  // leaves exactly the dry mass (payload 5 kg + stage-2 inert 20 kg, the scenario).
  const auto s = load();
  const auto ev = trajopt::mission::evaluate_ascent(s, trajopt::mission::nominal_parameters(s), -1.0, false);
  ASSERT_TRUE(ev.reached_insertion) << ev.failure;
  EXPECT_NEAR(ev.insertion_reserve_kg, ev.insertion_propellant_kg, 1e-9);
  EXPECT_LT(ev.insertion_shortfall_kg, 1e-9);  // round-off of the loaded vs the integrated mass
  EXPECT_NEAR(ev.propagation.final_x.at(6), 25.0, 1e-9);
}

TEST(AscentProblem, InsertionBurnUsesOnlyThePropellantOnBoard) {
  // A 0.1 kg reserve where the burn needs more: all of it is burned, ΔV = g0 Isp ln(m/m_dry)
  // along the velocity, the dry mass is left, and the insertion constraint shows the need.
  const AscentProblem p(load());
  std::vector<double> x = p.nominal_point();
  x.back() = 0.1;
  const auto ev = p.ascent(x.data(), false);
  ASSERT_TRUE(ev.reached_insertion) << ev.failure;
  ASSERT_GT(ev.insertion_propellant_kg, 0.1);
  EXPECT_NEAR(ev.insertion_shortfall_kg, ev.insertion_propellant_kg - 0.1, 1e-12);
  const auto& before = ev.propagation.pre_event_x;
  const auto& after = ev.propagation.final_x;
  EXPECT_NEAR(before.at(6), 25.1, 1e-9);
  EXPECT_EQ(after.at(6), 25.0);
  const double dv = 9.80665 * 328.6 * std::log(before[6] / 25.0);
  const double v0 = std::hypot(before[3], before[4], before[5]), v1 = std::hypot(after[3], after[4], after[5]);
  EXPECT_NEAR(v1 - v0, dv, 1e-9);
  EXPECT_LT(dv, ev.insertion_delta_v_mps);  // short of the ΔV the target needs
  const opt::Evaluation e = p.evaluate(x.data());
  EXPECT_NEAR(e.ineq[0], ev.insertion_propellant_kg - 0.1, 1e-12);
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

TEST(AscentProblem, UnreachableTargetGivesTheApoapsisMissAndAContinuedBurn) {
  // Too much energy: the coast apoapsis r lies beyond 2·a_target, where vis-viva has no speed
  // for the target orbit (2/r − 1/a_target < 0). The evaluation is not a failure: the miss and
  // a burn continued beyond stopping the vehicle, |ΔV| = |v| + sqrt(μ (1/a − 2/r)), show the
  // solver the way back; it is infeasible by the miss alone.
  const AscentProblem p(load({"ascent_parameters.t_v.value=5", "ascent_parameters.t_1.value=55",
                              "ascent_parameters.t_c1.value=300", "ascent_parameters.t_2.value=28"}));
  const std::vector<double> x = p.nominal_point();
  const auto ev = p.ascent(x.data(), false);
  ASSERT_FALSE(ev.reached_insertion);
  EXPECT_TRUE(ev.unreachable);
  EXPECT_NE(ev.failure.find("unreachable"), std::string::npos) << ev.failure;
  const double a_target = p.scenario().parameter(P::a)->value, mu = p.scenario().body.mu_m3ps2;
  ASSERT_GT(ev.coast_apoapsis_radius_m, 2.0 * a_target);
  const opt::Evaluation e = p.evaluate(x.data());
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_NEAR(e.eq[0], (ev.coast_apoapsis_radius_m - ev.target_periapsis_radius_m) / 1000.0, 1e-9);  // the miss, km
  EXPECT_GT(e.eq[0], a_target * (1.0 + p.scenario().parameter(P::e)->value) / 1000.0);
  // The continued burn, by hand from the state at the apoapsis (docs/formulation.md §3; Isp 328.6 s).
  const auto& xa = ev.propagation.pre_event_x;
  ASSERT_EQ(xa.size(), 7u);
  const double r = std::hypot(xa[0], xa[1], xa[2]), v = std::hypot(xa[3], xa[4], xa[5]);
  const double dv = v + std::sqrt(mu * (1.0 / a_target - 2.0 / r));
  const double propellant = xa[6] * (1.0 - std::exp(-dv / (9.80665 * 328.6)));
  EXPECT_NEAR(ev.insertion_delta_v_mps, dv, 1e-9 * dv);
  EXPECT_NEAR(e.ineq[0], propellant - x.back(), 1e-9 * propellant);
  EXPECT_FALSE(opt::assess(e, 1e-3).feasible);
  for (double val : e.ineq) EXPECT_TRUE(std::isfinite(val));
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

// ---- a last burnout that is already descending: inserted there, and the descent is a violation
TEST(AscentProblem, InsertionAtADescendingBurnoutIsEvaluatedWithItsDescentRate) {
  // Stage 2 fires 700 s after staging, long after the coast apoapsis (≈ 1660 s with 500 s):
  // the ODE burns at burnout ("burnout+…+apoapsis+insertion", ode/ascent.hpp), and ineq[4]
  // (−r̂·v at the burn) must say by how much the vehicle was falling.
  const AscentProblem p(load({"ascent_parameters.t_c1.value=700"}));
  const std::vector<double> x = p.nominal_point();
  const auto ev = p.ascent(x.data(), true);
  ASSERT_FALSE(ev.propagation.events.empty());
  const std::string last = ev.propagation.events.back().event;
  ASSERT_EQ(last.rfind("burnout", 0), 0u) << last;
  ASSERT_TRUE(ev.outcome.at_insertion() && ev.outcome.descending) << last;
  const opt::Evaluation e = p.evaluate(x.data());
  ASSERT_TRUE(e.ok) << e.reason;
  // The descent rate from the trajectory row at burnout before the burn (the heavier of the
  // two rows at that instant): r̂·v < 0.
  const double t_b = ev.propagation.final_time_s;
  const trajopt::output::TrajectoryRow* before = nullptr;
  for (const auto& r : ev.propagation.trajectory)
    if (r.t_s == t_b && (!before || r.mass_kg > before->mass_kg)) before = &r;
  ASSERT_NE(before, nullptr);
  const trajopt::Vec3<double> rb{before->x_m, before->y_m, before->z_m};
  const trajopt::Vec3<double> vb{before->vx_mps, before->vy_mps, before->vz_mps};
  const double descent = -dot(rb, vb) / norm(rb);
  ASSERT_GT(descent, 1.0);  // m/s: clearly falling
  EXPECT_NEAR(e.ineq[4], descent, 1e-9 * std::fabs(descent));
  EXPECT_FALSE(opt::assess(e, 1e-3).feasible);
  EXPECT_FALSE(opt::assess(e, 1e-3).failed);
}

// ---- an apoapsis beyond the end time: predicted from the two-body orbit, never feasible ----
TEST(AscentProblem, ApoapsisBeyondTheEndTimeIsPredictedFromTheTwoBodyOrbit) {
  // Reference: the nominal ascent propagated to its coast apoapsis (≈ 1660 s, ≈ 532 km).
  const AscentProblem full(load());
  const std::vector<double> x = full.nominal_point();
  const auto ev_full = full.ascent(x.data(), false);
  ASSERT_TRUE(ev_full.reached_insertion) << ev_full.failure;
  const double t_apo = ev_full.propagation.final_time_s;
  // The same ascent stopped 250 s before it, above the atmosphere fit (drag there changes the
  // apoapsis by far less than 1 m) and with J2 off (the scenario default): the conic's apoapsis
  // is the propagated one.
  const AscentProblem cut(load({"propagation.max_time_s=" + trajopt::output::format_double(t_apo - 250.0)}));
  ASSERT_EQ(cut.scenario().body.j2, 0.0);
  const auto ev = cut.ascent(x.data(), false);
  ASSERT_FALSE(ev.reached_insertion);
  ASSERT_TRUE(ev.predicted) << ev.failure;
  ASSERT_GT(ev.propagation.final_state.altitude_m, 330e3);
  EXPECT_NEAR(ev.coast_apoapsis_radius_m, ev_full.coast_apoapsis_radius_m, 1.0);
  EXPECT_NEAR(ev.insertion_delta_v_mps, ev_full.insertion_delta_v_mps, 1e-3);
  EXPECT_NEAR(ev.insertion_propellant_kg, ev_full.insertion_propellant_kg, 1e-5);
  EXPECT_NEAR(ev.final_inclination_deg, ev_full.final_inclination_deg, 1e-6);
  // The evaluation is informative (not a failure) and agrees with the full one.
  const opt::Evaluation e = cut.evaluate(x.data()), e_full = full.evaluate(x.data());
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_NEAR(e.eq[0], e_full.eq[0], 1e-3);  // km
  for (std::size_t j = 0; j < e.ineq.size(); ++j) EXPECT_NEAR(e.ineq[j], e_full.ineq[j], 1e-4) << "ineq " << j;
  // An unbound orbit at the end has no apoapsis: a failure, as before.
  const AscentProblem escape(load({"ascent_parameters.t_c1.value=100", "ascent_parameters.t_2.value=100",
                                   "ascent_parameters.t_1.value=100", "ascent_parameters.t_v.value=10"}));
  const std::vector<double> xe = escape.nominal_point();
  const auto ev_e = escape.ascent(xe.data(), false);
  ASSERT_EQ(ev_e.propagation.events.back().event, "end");
  const auto& fx = ev_e.propagation.final_x;
  const trajopt::Vec3<double> re{fx[0], fx[1], fx[2]}, ve{fx[3], fx[4], fx[5]};
  ASSERT_GT(0.5 * dot(ve, ve) - escape.scenario().body.mu_m3ps2 / norm(re), 0.0);  // hyperbolic
  EXPECT_FALSE(ev_e.predicted);
  EXPECT_FALSE(escape.evaluate(xe.data()).ok);
}

// Starts the old evaluation gave up on (every constraint a flat penalty, zero finite
// differences, the solve ending after one gradient): a last burnout already descending, and an
// apoapsis beyond the end time. From both SLSQP now has a direction.
opt::NloptSlsqp slsqp_of(const sc::Scenario& s) {
  opt::LocalOptions lo;
  lo.constraint_tolerance = s.optimiser.constraint_tolerance;
  lo.xtol_rel = s.optimiser.xtol_rel;
  lo.ftol_rel = s.optimiser.ftol_rel;
  lo.max_evaluations = 2000;
  lo.gradient = opt::GradientMode::forward;
  return opt::NloptSlsqp(lo);
}

// SLSQP from x0 and up to three restarts from where it stopped (SLSQP can stall at the
// problem's discontinuities, see SlsqpFromTheNominalStartIsFeasible; MBH restarts it from
// perturbed points anyway).
opt::LocalResult solve_with_restarts(const sc::Scenario& s, const AscentProblem& p, const std::vector<double>& x0) {
  const opt::NloptSlsqp slsqp = slsqp_of(s);
  auto r = slsqp.solve(p, x0);
  for (int k = 0; k < 3 && !r.feasible; ++k) r = slsqp.solve(p, r.x);
  return r;
}

TEST(AscentProblem, SlsqpFromADescendingLastBurnoutGetsFeasible) {
  const auto s = load({"ascent_parameters.t_c1.value=700"});
  const AscentProblem p(s);
  const std::vector<double> x0 = p.nominal_point();
  const auto ev0 = p.ascent(x0.data(), true);  // recorded: with the event details
  ASSERT_NE(ev0.propagation.events.back().detail.find("already descending"), std::string::npos);
  const opt::Evaluation e0 = p.evaluate(x0.data());
  ASSERT_TRUE(e0.ok) << e0.reason;
  ASSERT_GT(e0.ineq[4], 0.0);
  const auto r = solve_with_restarts(s, p, x0);
  ASSERT_TRUE(r.feasible) << opt::to_string(r.status) << ": " << r.message << " violation " << r.violation;
  const auto ev = p.ascent(r.x.data(), false);
  ASSERT_TRUE(ev.reached_insertion);
  EXPECT_NEAR(ev.final_periapsis_altitude_m, 460e3, 1e3);
  EXPECT_NEAR(ev.final_apoapsis_altitude_m, 580e3, 1e3);
}

TEST(AscentProblem, SlsqpFromAnApoapsisBeyondTheEndTimeClosesOnTheTarget) {
  // The nominal ascent with the end time cut to 1400 s, before its apoapsis (≈ 1660 s): the
  // predicted apoapsis misses the target periapsis radius by 72 km. Feasible points must reach
  // their apoapsis by 1400 s, a boundary SLSQP meets from the predicted side, where it may stall
  // (how close it gets depends on its path: 1 m to 0.5 km measured); a flat penalty would leave it
  // at the start, failed. So: no failure, and the miss cut by more than an order of magnitude.
  const auto s = load({"propagation.max_time_s=1400"});
  const AscentProblem p(s);
  const std::vector<double> x0 = AscentProblem(load()).nominal_point();
  const auto ev0 = p.ascent(x0.data(), false);
  ASSERT_TRUE(ev0.predicted) << ev0.failure;
  const opt::Evaluation e0 = p.evaluate(x0.data());
  ASSERT_TRUE(e0.ok) << e0.reason;
  ASSERT_GT(opt::constraint_violation(e0), 50.0);
  const auto r = solve_with_restarts(s, p, x0);
  EXPECT_FALSE(r.failed) << r.message;
  EXPECT_LT(r.violation, 5.0) << opt::to_string(r.status) << ": " << r.message;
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
  ASSERT_EQ(rows.size(), sc::ascent_parameter_count + 1);
  EXPECT_EQ(rows[index(P::eps_T1)].upper, 30.0);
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
  const AscentProblem pc(load({"optimiser.gradients=central"}));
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
// With forward differences (the analysis above). With exact gradients (the preset's) a solve from
// the nominal start stops 0.05 from the apoapsis equality at that discontinuity, and restarts from
// the same point repeat it (no noise to move it): MBH's perturbed restarts get it feasible (the
// golden case mav_baseline_run_slsqp, 8 hops).
TEST(AscentProblem, SlsqpFromTheNominalStartIsFeasible) {
  const auto s = load({"optimiser.gradients=forward"});
  const AscentProblem p(s);
  const opt::NloptSlsqp slsqp = slsqp_of(s);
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
  // The same feasible ascent stopped before its apoapsis: the prediction would be feasible, but
  // only a propagation that inserts may be (a failure, with the reason, and the apoapsis miss).
  const AscentProblem cut(load({"propagation.max_time_s=" +
                                trajopt::output::format_double(ev.propagation.final_time_s - 100.0)}));
  const auto ev_cut = cut.ascent(r.x.data(), false);
  ASSERT_TRUE(ev_cut.predicted) << ev_cut.failure;
  const opt::Evaluation e_cut = cut.evaluate(r.x.data());
  EXPECT_FALSE(e_cut.ok);
  EXPECT_NE(e_cut.reason.find("max_time_s"), std::string::npos) << e_cut.reason;
  EXPECT_LE(std::fabs(e_cut.eq[0]), 1e-3);
}


}  // namespace
