// Path limits on the solution (docs/formulation.md §10): the running extrema of the dynamic
// pressure, the sensed acceleration and the altitude after the vertical rise are located on the
// propagated solution, never on output rows, and constrain both problems.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/program_problem.hpp"
#include "ode/path_extrema.hpp"
#include "optimise/problem.hpp"
#include "scenario/load.hpp"
#include "scenario/scenario_test_util.hpp"
#include "support/bad_input.hpp"

namespace trajopt {
namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string baseline = src + "/scenarios/mav_baseline.yaml";

const mission::ConstraintRecord& record(const std::vector<mission::ConstraintRecord>& c, const std::string& name) {
  for (const auto& r : c)
    if (r.name == name) return r;
  ADD_FAILURE() << "no constraint " << name;
  return c.front();
}

// ---- the location itself, against closed forms ------------------------------------------------
TEST(PathExtrema, AQuadraticMaximumBetweenTwoPointsIsExactOnTheHermiteCubic) {
  // f = 2 − (t − 1.3)² on [1, 2]: the cubic Hermite through (f, ḟ) at both ends is f itself.
  ode::RunningExtremum mx(+1.0);
  auto p = [](double t) { return ode::PathSample{2.0 - (t - 1.3) * (t - 1.3), -2.0 * (t - 1.3)}; };
  EXPECT_TRUE(ode::offer_hermite_interior(1.0, p(1.0), 2.0, p(2.0), &mx));
  EXPECT_NEAR(mx.extremum().value, 2.0, 1e-15);
  EXPECT_NEAR(mx.extremum().t_s, 1.3, 1e-14);
  // a monotone piece has none
  EXPECT_FALSE(ode::offer_hermite_interior(2.0, p(2.0), 3.0, p(3.0), nullptr));
}

TEST(PathExtrema, AnOscillatorsMaximumInsideOneLongStepIsLocatedByTheRefinement) {
  // ẍ = −x from x = 0, ẋ = 1 over one "accepted step" [0, 3]: x = sin t, its maximum 1 at π/2.
  // The Hermite cubic of the two ends alone is 6 % off (its maximum 1.058); the refinement's 64
  // RK4 steps (h = 3/64) reach the closed form to the RK4 error, ≤ t·h⁴/120 ≈ 1.2e-7.
  using S = std::array<ode::PathSample, 1>;
  auto rhs = [](double, const double* x, double* dx) {
    dx[0] = x[1];
    dx[1] = -x[0];
  };
  auto sample = [](double, const double* x) { return S{ode::PathSample{x[0], x[1]}}; };
  const std::array<double, 2> x0{0.0, 1.0};
  const S p0{ode::PathSample{0.0, 1.0}}, p1{ode::PathSample{std::sin(3.0), std::cos(3.0)}};
  ode::RunningExtremum coarse(+1.0), mx(+1.0);
  ode::offer_hermite_interior(0.0, p0[0], 3.0, p1[0], &coarse);
  EXPECT_GT(std::abs(coarse.extremum().value - 1.0), 0.01);
  ode::locate_interior_extrema<2, 1>(0.0, x0, p0, 3.0, p1, {&mx}, rhs, sample);
  EXPECT_NEAR(mx.extremum().value, 1.0, 1.2e-7);
  EXPECT_NEAR(mx.extremum().t_s, M_PI / 2, 1e-4);
}

// ---- parameter mode ------------------------------------------------------------------------------
scenario::Scenario mav(std::vector<std::string> sets) {
  return scenario::load_scenario(baseline, sets);
}

TEST(PathLimits, DynamicPressureConstraintDoesNotDependOnTheOutputSampling) {
  // The same ascent with output rows every 0.25 s and every 40 s: the problem is the same.
  const mission::AscentProblem fine(mav({"target.max_dynamic_pressure_pa=1000", "output.sample_step_s=0.25"}));
  const mission::AscentProblem coarse(mav({"target.max_dynamic_pressure_pa=1000", "output.sample_step_s=40"}));
  const std::vector<double> x = fine.nominal_point();
  const auto cf = fine.constraint_records(x.data(), fine.ascent(x.data(), false));
  const auto cc = coarse.constraint_records(x.data(), coarse.ascent(x.data(), false));
  const double qf = record(cf, "max_dynamic_pressure").value, qc = record(cc, "max_dynamic_pressure").value;
  EXPECT_GT(qf, 100.0);  // a real maximum (the baseline reaches a few kPa)
  EXPECT_EQ(qf, qc);
  // and with trajectory rows recorded too (what `run` writes): the same number again
  const auto cr = coarse.constraint_records(x.data(), coarse.ascent(x.data(), true));
  EXPECT_EQ(record(cr, "max_dynamic_pressure").value, qf);
}

// Brute force: rows every 1 ms around the located instant, on a second propagation with a fixed
// RK4 step of 1 ms (its own trajectory, not the adaptive one): the largest row value.
double brute_force_max(const std::string& column, double t0, double t1, const std::vector<std::string>& extra,
                       bool maximum) {
  std::vector<std::string> sets{"integrator.method=rk4", "integrator.step_s=0.001", "output.sample_step_s=0.001",
                                "propagation.max_time_s=" + std::to_string(t1 + 1.0)};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const scenario::Scenario s = mav(sets);
  const auto ev = mission::evaluate_ascent(s, mission::nominal_parameters(s), 5.0, true);
  double best = maximum ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  for (const auto& r : ev.propagation.trajectory) {
    if (r.t_s < t0 || r.t_s > t1) continue;
    const double v = column == "q" ? r.dynamic_pressure_pa : r.altitude_m;
    best = maximum ? std::max(best, v) : std::min(best, v);
  }
  return best;
}

TEST(PathLimits, LocatedMaximumDynamicPressureMatchesABruteForceFineEvaluation) {
  const scenario::Scenario s = mav({"target.max_dynamic_pressure_pa=1000"});
  const auto ev = mission::evaluate_ascent(s, mission::nominal_parameters(s), 5.0, false);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  const auto& q = ev.outcome.max_dynamic_pressure_pa.extremum();
  ASSERT_TRUE(q.known());
  EXPECT_EQ(q.value, ev.path.max_dynamic_pressure_pa);
  const double brute = brute_force_max("q", q.t_s - 1.0, q.t_s + 1.0, {}, true);
  EXPECT_NEAR(q.value, brute, 1e-6 * brute) << "t_max = " << q.t_s;
}

// ---- program mode: a lunar ascent that skims the surface ---------------------------------------
const std::string lunar = src + "/scenarios/moon/lunar_ascent.yaml";

// The lunar ascent pitched below the horizon after its vertical rise (tan θ = −0.45 + 0.06/s τ):
// it sinks from the top of the rise (85 m at 10 s), skims the surface at about 40 m near 38 s
// and climbs away.
std::vector<std::string> skim(std::vector<std::string> extra) {
  std::vector<std::string> sets{"guidance.phases.2.tan_a=-0.45", "guidance.phases.2.tan_b_per_s=0.06",
                                "design.variables.2.value=-0.45", "design.variables.3.value=0.06",
                                "design.variables.3.upper=0.1"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

TEST(PathLimits, ASkimmingAscentIsInfeasibleUnderAMinimumAltitude) {
  const mission::ProgramProblem p(scenario::load_scenario(lunar, skim({"target.min_altitude_m=60"})));
  const std::vector<double> x = p.nominal_point();
  const mission::ProgramEvaluation ev = p.program(x.data(), false);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  const auto& lo = ev.outcome.min_altitude_after_rise_m.extremum();
  ASSERT_TRUE(lo.known());
  // an interior minimum, well after the rise (10 s), below 60 m but above the surface
  EXPECT_GT(lo.t_s, 12.0);
  EXPECT_LT(lo.value, 60.0);
  EXPECT_GT(lo.value, 0.0);
  // against the rows of a 1-ms RK4 propagation of the same ascent
  const scenario::Scenario fine = scenario::load_scenario(
      lunar, skim({"integrator.method=rk4", "integrator.step_s=0.001", "output.sample_step_s=0.001"}));
  const auto fe = mission::evaluate_program(fine, x.data(), true);
  ASSERT_TRUE(fe.propagated) << fe.failure;
  double brute = std::numeric_limits<double>::infinity();
  for (const auto& r : fe.propagation.trajectory)
    if (r.t_s >= 10.0) brute = std::min(brute, r.altitude_m);
  EXPECT_NEAR(lo.value, brute, 1e-3);
  // the constraint: violated by (60 m − h_min), so the point is infeasible
  const auto c = p.constraint_records(ev);
  const auto& r = record(c, "min_altitude");
  EXPECT_EQ(r.relation, mission::ConstraintRecord::Relation::at_least);
  EXPECT_NEAR(r.violation(), 60.0 - lo.value, 1e-9);
  EXPECT_FALSE(r.satisfied());
  const optimise::Evaluation e = p.evaluation_of(ev);
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_GT(optimise::constraint_violation(e), p.scenario().optimiser.constraint_tolerance);
  // the lunar ascent as shipped climbs monotonically from its rise: h_min is the top of the rise
  // (85 m), above the limit
  const mission::ProgramProblem ok(scenario::load_scenario(lunar, {"target.min_altitude_m=60"}));
  const std::vector<double> x0 = ok.nominal_point();
  const auto ev0 = ok.program(x0.data(), false);
  EXPECT_NEAR(ev0.outcome.min_altitude_after_rise_m.extremum().t_s, 10.0, 1e-9);
  EXPECT_TRUE(record(ok.constraint_records(ev0), "min_altitude").satisfied());
}

TEST(PathLimits, SensedAccelerationIsThrustOverMassInVacuum) {
  // Vacuum, constant thrust: |a − g| = T/m, largest at cutoff, m = m0 − ṁ t (closed form).
  const mission::ProgramProblem p(scenario::load_scenario(lunar, {"target.max_acceleration_mps2=5"}));
  const std::vector<double> x = p.nominal_point();
  const auto ev = p.program(x.data(), false);
  ASSERT_TRUE(ev.propagated) << ev.failure;
  const double t_end = ev.end_time_s, mdot = 15600.0 / (9.80665 * 311.0);
  const auto& a = ev.outcome.max_sensed_acceleration_mps2.extremum();
  EXPECT_NEAR(a.t_s, t_end, 1e-9);
  EXPECT_NEAR(a.value, 15600.0 / (4700.0 - mdot * t_end), 1e-9);
  const auto records = p.constraint_records(ev);  // record() returns a reference into it
  const auto& r = record(records, "max_acceleration");
  EXPECT_EQ(r.value, a.value);
  EXPECT_EQ(r.satisfied(), a.value <= 5.0);
}

// ---- bad input for the new keys: exit 2, file, line, key; check and run agree; nothing written -
TEST(PathLimits, BadLimitsAreRejectedWithFileLineAndKeyByCheckAndRun) {
  struct Bad {
    std::string include, body, key, message;
    int line;
  };
  const std::vector<Bad> table{
      {baseline, "target:\n  max_acceleration_mps2: -3\n", "target.max_acceleration_mps2", "must be > 0, found -3", 3},
      {baseline, "target:\n  max_acceleration_mps2: 0\n", "target.max_acceleration_mps2", "must be > 0, found 0", 3},
      {baseline, "target:\n  min_altitude_m: .nan\n", "target.min_altitude_m", "expected a number, found '.nan'", 3},
      {lunar, "target:\n  min_altitude_m: .inf\n", "target.min_altitude_m", "must be finite, found '.inf'", 3},
      {lunar, "target:\n  max_dynamic_pressure_pa: -1\n", "target.max_dynamic_pressure_pa", "must be > 0, found -1", 3},
  };
  for (const auto& b : table) testing::expect_check_and_run_reject(b.include, b.body, b.line, b.key, b.message);
}

}  // namespace
}  // namespace trajopt
