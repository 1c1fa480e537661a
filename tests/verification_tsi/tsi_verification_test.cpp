// TSI verification from the real scenario files, through the same mission layer as
// `trajopt propagate`:
//   * kepler / kepler_100: energy and the analytic Kepler solution after 1 and 100 periods;
//   * V1 (mav_open_loop) and V2 (mav_two_stage_gravity_turn): TSI of orders 10…30 agrees with
//     DOPRI8(7) at 1e-13 to < 1 m / < 1 mm/s, with and without drag; the start from rest is exact
//     (no RK4 start-up step) and its first steps grow roughly geometrically;
//   * the final error decreases monotonically as the tolerance tightens;
//   * events cost no Taylor evaluations: located on the step's own polynomial (counters).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "mission/simple_systems.hpp"
#include "mission/stepper_factory.hpp"
#include "ode/ascent.hpp"
#include "ode/two_body.hpp"
#include "scenario/load.hpp"

namespace trajopt {
namespace {

using State7 = Eigen::Matrix<double, 7, 1>;

scenario::Scenario load(const std::string& name, std::vector<std::string> sets = {}) {
  return scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/" + name + ".yaml", sets);
}

std::vector<std::string> tsi(int order, double tol, std::vector<std::string> extra = {}) {
  extra.push_back("integrator.method=tsi");
  extra.push_back("integrator.order=" + std::to_string(order));
  char buf[64];
  std::snprintf(buf, sizeof buf, "integrator.tolerance=%.3g", tol);
  extra.emplace_back(buf);
  return extra;
}

struct Final {
  State7 x;
  mission::PropagationReport rep;
};

Final propagate_ascent(const scenario::Scenario& s) {
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const auto a = sys.initial_state();
  const State7 x0(a.data());
  Final f;
  f.rep = mission::run_propagation(sys, s.integrator, 0.0, x0, sys.config().end.end_time_s, 0.0, false);
  EXPECT_TRUE(f.rep.success()) << f.rep.message;
  for (int i = 0; i < 7; ++i) f.x[i] = f.rep.final_x[static_cast<std::size_t>(i)];
  return f;
}

double position_diff(const State7& a, const State7& b) { return (a.head<3>() - b.head<3>()).norm(); }
double velocity_diff(const State7& a, const State7& b) { return (a.segment<3>(3) - b.segment<3>(3)).norm(); }

// ---- orders near 100 ----------------------------------------------------------------------------

// The baseline's normalised coefficients fall below the smallest double near order 100 on the
// coast (radius of convergence ≳ 10³ s); zeros there must not read as a series that ends (one
// step to the end time, a diverged state, the apoapsis missed). Orders 97–100 insert where
// order 30 does, as do the RK methods.
TEST(TsiHighOrder, OrdersNear100InsertAtTheApoapsisOfTheLowerOrders) {
  const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";
  auto insertion_time = [&](std::vector<std::string> sets) {
    const auto s = scenario::load_scenario(baseline, sets);
    const auto ev = mission::evaluate_ascent(s, mission::nominal_parameters(s), 0.0, false, nullptr);
    EXPECT_TRUE(ev.propagated) << ev.failure;
    EXPECT_TRUE(ev.reached_insertion) << ev.failure;
    return ev.propagation.final_time_s;
  };
  const double rk = insertion_time({"integrator.method=dopri87", "integrator.tolerance=1e-12"});
  EXPECT_NEAR(insertion_time({"integrator.method=tsi", "integrator.order=30"}), rk, 1e-3);
  for (const char* order : {"97", "100"})
    EXPECT_NEAR(insertion_time({"integrator.method=tsi", std::string("integrator.order=") + order}), rk, 1e-3) << order;
}

// ---- kepler -------------------------------------------------------------------------------------

struct KeplerErrors {
  double energy_rel, position_rel, velocity_rel;
  std::int64_t steps;
};

KeplerErrors kepler_errors(const std::string& file, int order, double tol) {
  // The preset's absolute tolerances (1e-6 m, 1e-9 m/s) would dominate rtol·|x| (4e-9 m at
  // rtol 1e-15): set them below it so the relative tolerance governs.
  const auto s = load(file, tsi(order, tol, {"integrator.atol_position_m=1e-12", "integrator.atol_velocity_mps=1e-15"}));
  const ode::TwoBodySystem sys(mission::two_body_config(s));
  const auto a = sys.initial_state();
  const Eigen::Matrix<double, 6, 1> x0(a.data());
  const auto rep = mission::run_propagation(sys, s.integrator, 0.0, x0, s.propagation.end_time_s, 0.0, false);
  EXPECT_TRUE(rep.success()) << rep.message;
  const double mu = sys.config().gravity.mu;
  auto energy = [mu](const double* x) {
    return 0.5 * (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - mu / std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  };
  const double* xf = rep.final_x.data();
  const double e0 = energy(a.data());
  const auto ref = sys.analytic_state(rep.final_time_s);
  const Vec3<double> r{xf[0], xf[1], xf[2]}, v{xf[3], xf[4], xf[5]};
  EXPECT_NEAR(rep.final_time_s, s.propagation.end_time_s, 1e-9 * s.propagation.end_time_s);
  return {std::fabs(energy(xf) - e0) / std::fabs(e0), norm(r - ref.r) / norm(ref.r), norm(v - ref.v) / norm(ref.v),
          rep.counters.steps};
}

TEST(TsiKepler, OnePeriodAndHundredPeriodsToOneInTenToTheTwelve) {
  // Energy and the analytic solution < 1e-12 relative after 1 and 100 periods at
  // orders 20–25 (rtol 1e-16, so the step size is set by round-off, not by truncation).
  // Measured with the extended low orders (TaylorOptions::extended_low_orders, auto at
  // this tolerance): 100 periods, orders 20/22/25: position 3.4e-13 / 3.8e-13 / 1.5e-15.
  // Without them the order-25 error is 4.5e-12 (energy 7.8e-15): the rounding of the lowest
  // coefficients repeats from orbit to orbit (the same 818 steps taken by hand give the same
  // error, so not the driver; shorter steps shrink it only as ~h³, so not truncation).
  for (const int order : {20, 22, 25}) {
    for (const char* file : {"kepler", "kepler_100"}) {
      const KeplerErrors e = kepler_errors(file, order, 1e-16);
      std::printf("  %-10s order %d: energy %.2e, position %.2e, velocity %.2e (relative), %lld steps\n", file, order,
                  e.energy_rel, e.position_rel, e.velocity_rel, static_cast<long long>(e.steps));
      EXPECT_LT(e.energy_rel, 1e-12) << file << " order " << order;
      EXPECT_LT(e.position_rel, 1e-12) << file << " order " << order;
      EXPECT_LT(e.velocity_rel, 1e-12) << file << " order " << order;
    }
  }
}

// ---- V1, V2 against DOPRI8(7) -------------------------------------------------------------------

class TsiAscent : public ::testing::TestWithParam<std::string> {};

TEST_P(TsiAscent, AgreesWithDopri87AtEveryOrderWithAndWithoutDrag) {
  for (const bool drag : {true, false}) {
    std::vector<std::string> extra;
    if (!drag) extra.emplace_back("atmosphere.model=none");
    auto ref_sets = extra;
    ref_sets.emplace_back("integrator.method=dopri87");
    ref_sets.emplace_back("integrator.tolerance=1e-13");
    const State7 ref = propagate_ascent(load(GetParam(), ref_sets)).x;
    for (const int order : {10, 15, 20, 25, 30}) {
      const Final f = propagate_ascent(load(GetParam(), tsi(order, 1e-13, extra)));
      const double dr = position_diff(f.x, ref), dv = velocity_diff(f.x, ref);
      std::printf("  %s %s order %2d: |dr| %.3e m, |dv| %.3e m/s, %lld steps, %lld Taylor evaluations\n",
                  GetParam().c_str(), drag ? "drag   " : "no drag", order, dr, dv,
                  static_cast<long long>(f.rep.counters.steps), static_cast<long long>(f.rep.counters.rhs_evaluations));
      EXPECT_LT(dr, 1.0) << order;
      EXPECT_LT(dv, 1e-3) << order;
      EXPECT_NEAR(f.x[6], ref[6], 1e-9);
    }
  }
}

TEST_P(TsiAscent, ErrorDecreasesMonotonicallyWithTolerance) {
  const State7 ref = propagate_ascent(load(GetParam(), {"integrator.method=dopri87", "integrator.tolerance=1e-14"})).x;
  for (const int order : {15, 20}) {
    double last = std::numeric_limits<double>::infinity();
    for (const double tol : {1e-6, 1e-8, 1e-10, 1e-12}) {
      const double e = position_diff(propagate_ascent(load(GetParam(), tsi(order, tol))).x, ref);
      std::printf("  %s order %d tol %.0e: |dr| %.3e m\n", GetParam().c_str(), order, tol, e);
      // Never worse with a tighter tolerance, and strictly better while the error is above the
      // reference's own level (DOPRI8(7) at 1e-14 and TSI at 1e-13 agree to ~1e-7 m). Where
      // the steps are limited by events rather than by the tolerance (V1 at order 20: 12
      // steps), two tolerances can give the same steps and the same error.
      EXPECT_LE(e, last * (1 + 1e-12)) << "order " << order << " tol " << tol;
      if (last > 1e-6 && GetParam() == "mav_two_stage_gravity_turn") {
        EXPECT_LT(e, 0.5 * last) << "order " << order << " tol " << tol;
      }
      last = e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Spec7, TsiAscent, ::testing::Values("mav_open_loop", "mav_two_stage_gravity_turn"));

// ---- start from rest and event cost, on the stepper itself -------------------------------------

// Near t = 0 the states carry round-off, so V_G passes ~1e-14 m/s from 0 and √(V_G·V_G) has
// a complex branch-point pair at ≈ t = 0: the series about t0 > 0 has radius ≈ t0. The step
// the stepper proposes from a small t0 must still be accurate: compared with DOPRI8(7) at 1e-13.
TEST(TsiStartFromRest, ExactOneSidedSeriesAndAccurateStepsNearThePad) {
  for (const bool drag : {true, false}) {
    std::vector<std::string> extra;
    if (!drag) extra.emplace_back("atmosphere.model=none");
    const auto s = load("mav_open_loop", tsi(20, 1e-13, extra));
    auto sd = extra;
    sd.emplace_back("integrator.method=dopri87");
    sd.emplace_back("integrator.tolerance=1e-13");
    const auto s_ref = load("mav_open_loop", sd);
    const ode::AscentSystem sys(mission::ascent_config_explicit(s));
    const auto a = sys.initial_state();
    const State7 x0(a.data());
    const auto m = sys.initial_mode(0.0, x0.data());
    ASSERT_TRUE(m.drag_on == drag);
    auto make_tsi = [&] {
      return taylor::TaylorStepper<ode::AscentSystem>(s.integrator,
                                                      s.integrator, mission::taylor_options(s.integrator));
    };
    auto reference_at = [&](double t1) {
      integrators::rk::DOPRI87Stepper<ode::AscentSystem> rk(s_ref.integrator,
                                                            s_ref.integrator);
      integrators::PropagateOptions opt;
      opt.t_end = t1;
      opt.initial_step_s = std::min(1e-3, t1);
      return integrators::propagate(sys, rk, 0.0, x0, opt).x;
    };
    // the first step from the pad: the exact one-sided series, no start-up step
    auto st = make_tsi();
    st.reset(0.0, x0, 0.0);
    State7 xn;
    double h = 0.0;
    const double h_cap = 5.5;  // before the first state event (Mach 0.5 at 5.56 s)
    ASSERT_EQ(st.step(sys, m, 0.0, x0, h_cap, h, xn), integrators::StepStatus::ok);
    EXPECT_EQ(st.startup_steps(), 0);
    EXPECT_EQ(st.last_expansion()->num_lagged(), drag ? 1 : 0);
    const State7 r0 = reference_at(h);
    std::printf("  %s: step from t = 0: %.4g s (%d sweeps), |dr| %.2e m, |dv| %.2e m/s vs DOPRI8(7)\n",
                drag ? "drag   " : "no drag", h, st.last_expansion()->last_sweeps(), position_diff(xn, r0), velocity_diff(xn, r0));
    EXPECT_GT(h, 1.0);  // not limited by the kink at t = 0
    EXPECT_LT(position_diff(xn, r0), 1e-6);
    EXPECT_LT(velocity_diff(xn, r0), 1e-8);
    // steps proposed from small t0 > 0, each checked against DOPRI8(7)
    for (const double t0 : {1e-4, 1e-3, 1e-2, 1e-1, 1.0}) {
      auto s0 = make_tsi();
      State7 xt = x0;
      s0.reset(0.0, x0, 0.0);
      ASSERT_EQ(s0.step(sys, m, 0.0, x0, t0, h, xt), integrators::StepStatus::ok);  // exact series, h = t0
      auto s1 = make_tsi();
      s1.reset(t0, xt, 0.0);
      ASSERT_EQ(s1.step(sys, m, t0, xt, h_cap - t0, h, xn), integrators::StepStatus::ok);
      const State7 r1 = reference_at(t0 + h);
      std::printf("  %s: from t0 = %.0e s the step is %.4g s (%.3g t0): |dr| %.2e m, |dv| %.2e m/s\n", drag ? "drag   " : "no drag",
                  t0, h, h / t0, position_diff(xn, r1), velocity_diff(xn, r1));
      EXPECT_LT(position_diff(xn, r1), 1e-6) << t0;
      EXPECT_LT(velocity_diff(xn, r1), 1e-8) << t0;
    }
  }
}

TEST(TsiEvents, LocatedOnTheStepPolynomialWithoutExtraTaylorEvaluations) {
  for (const char* file : {"mav_open_loop", "mav_two_stage_gravity_turn"}) {
    const auto s = load(file, tsi(20, 1e-12));
    const ode::AscentSystem sys(mission::ascent_config_explicit(s));
    const auto a = sys.initial_state();
    const State7 x0(a.data());
    taylor::TaylorStepper<ode::AscentSystem> st(s.integrator, s.integrator,
                                                mission::taylor_options(s.integrator));
    integrators::PropagateOptions opt;
    opt.t_end = sys.config().end.end_time_s;
    const auto res = integrators::propagate(sys, st, 0.0, x0, opt);
    ASSERT_TRUE(res.success()) << res.message;
    // The only evaluations beyond one per step are the extra sweeps of the exact start at t = 0.
    std::int64_t start_extra = 0;
    {
      taylor::TaylorStepper<ode::AscentSystem> s0(s.integrator, s.integrator,
                                                  mission::taylor_options(s.integrator));
      State7 xn = x0;
      double h = 0;
      ASSERT_EQ(s0.step(sys, sys.initial_mode(0.0, x0.data()), 0.0, x0, 1.0, h, xn), integrators::StepStatus::ok);
      start_extra = s0.counters().rhs_evaluations - 1;
    }
    std::printf("  %s: %lld steps, %lld Taylor evaluations (%lld for the exact start), %lld state + %lld time events, %zu tapes\n",
                file, static_cast<long long>(res.counters.steps), static_cast<long long>(res.counters.rhs_evaluations),
                static_cast<long long>(start_extra), static_cast<long long>(res.state_events),
                static_cast<long long>(res.time_events), st.taylor_system().num_recordings());
    EXPECT_GT(res.state_events, 3);
    EXPECT_EQ(res.counters.rhs_evaluations, res.counters.steps + start_extra);
    EXPECT_EQ(st.startup_steps(), 0);
  }
}

}  // namespace
}  // namespace trajopt
