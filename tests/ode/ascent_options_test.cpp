#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "core/constants.hpp"
#include "core/test_dual.hpp"
#include "ode/ascent.hpp"
#include "ode/rk4_driver.hpp"
#include "ode/verification_cases.hpp"
#include "support/counting_allocator.hpp"

// Counting global allocator for this test binary (tests/support/counting_allocator.hpp): proves the
// RHS and switching functions do not allocate (DESIGN: no heap in the inner loop).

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
  EXPECT_EQ(act.name, "drag_on");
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

}  // namespace
}  // namespace trajopt::ode
