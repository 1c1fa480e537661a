// Tape reuse across propagations (taylor_system.hpp, "Reuse across systems"): after unbind(), a
// rebuilt system with the same content gets its kept tape back (no new TaylorTape), a system with
// different parameters gets a tape whose coefficients equal an independent fresh recording (its
// kept tape with the new constants when only folded constants differ, else a new recording),
// and the thread's cache is lent to one stepper at a time (nested steppers keep their own).
#include <gtest/gtest.h>

#include <cmath>

#include "integrators/taylor/taylor_stepper.hpp"
#include "taylor/test_systems.hpp"

namespace trajopt::taylor {
namespace {

using namespace trajopt::taylor::testing;
using integrators::StepStatus;

constexpr double kX0[6] = {1.0, 0.1, -0.2, 0.05, 0.9, 0.3};

// Coefficients of every state of an expansion at (t, kX0) by a TaylorTape built from scratch.
std::vector<double> fresh_coefficients(const Kepler& sys, int order, double t) {
  TaylorTape tt(record_tape(sys, Kepler::Mode{}), 6, order);
  EXPECT_EQ(tt.expand(t, kX0), TaylorStatus::ok);
  std::vector<double> c;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k <= order; ++k) c.push_back(tt.state_series(i)[k]);
  return c;
}
std::vector<double> coefficients(TaylorTape& tt, int order, double t) {
  EXPECT_EQ(tt.expand(t, kX0), TaylorStatus::ok);
  std::vector<double> c;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k <= order; ++k) c.push_back(tt.state_series(i)[k]);
  return c;
}

TEST(TapeCache, SameContentIsReusedDifferentContentIsRebuilt) {
  TaylorSystem<Kepler> ts(18);
  {
    const Kepler a;  // mu = 1
    TaylorTape& ta = ts.tape_for(a, {});
    EXPECT_EQ(ts.num_recordings(), 1u);
    EXPECT_EQ(&ts.tape_for(a, {}), &ta);  // bound: no re-recording
  }
  ts.unbind();
  const Kepler b;  // a rebuilt object with the same parameter
  TaylorTape& tb = ts.tape_for(b, {});
  EXPECT_EQ(ts.num_recordings(), 1u);
  EXPECT_EQ(ts.num_reuses(), 1u);
  EXPECT_EQ(coefficients(tb, 18, 0.3), fresh_coefficients(b, 18, 0.3));  // bit for bit

  ts.unbind();
  Kepler c;
  c.mu = 2.0;  // a folded constant changes: must not get mu = 1's tape
  TaylorTape& tc = ts.tape_for(c, {});
  EXPECT_EQ(ts.num_recordings(), 2u);
  EXPECT_EQ(ts.num_cached(), 1u);  // replaced in place, the cache does not grow
  const auto cc = coefficients(tc, 18, 0.3);
  EXPECT_EQ(cc, fresh_coefficients(c, 18, 0.3));
  EXPECT_NE(cc, fresh_coefficients(b, 18, 0.3));
}

TEST(TapeCache, ChangedConstantsAreWrittenIntoTheKeptTapeAndMatchAFreshRecording) {
  TaylorSystem<Kepler> ts(18);
  {
    Kepler a;
    a.mu = 2.0;
    (void)ts.tape_for(a, {});
  }
  ASSERT_EQ(ts.num_recordings(), 1u);
  ts.unbind();
  Kepler b;
  b.mu = 3.0;  // same operations, another folded constant: replayed, constants updated
  TaylorTape& tb = ts.tape_for(b, {});
  EXPECT_EQ(ts.num_recordings(), 1u);
  EXPECT_EQ(ts.num_constant_updates(), 1u);
  EXPECT_EQ(ts.num_cached(), 1u);
  EXPECT_EQ(coefficients(tb, 18, 0.3), fresh_coefficients(b, 18, 0.3));  // bit for bit
  EXPECT_TRUE(tb.tape().same_content(record_tape(b, Kepler::Mode{})));
  ts.unbind();
  Kepler c;  // mu = 1: −1·x folds to a negation, another operation sequence: recorded afresh
  TaylorTape& tc = ts.tape_for(c, {});
  EXPECT_EQ(ts.num_recordings(), 2u);
  EXPECT_EQ(ts.num_cached(), 1u);
  EXPECT_EQ(coefficients(tc, 18, 0.3), fresh_coefficients(c, 18, 0.3));
}

// Paired and auxiliary-node operations (sin/cos, tan, atan, atan2, asin) with folded parameters.
struct Spinner : SmoothSystem<Spinner> {
  static constexpr int N = 2;
  static constexpr std::array<ode::StateKind, 2> state_kinds{ode::StateKind::other, ode::StateKind::other};
  double p = 0.7, q = 1.3;
  template <class S> void rhs(const S& t, const S* x, S* dx, const Mode&) const {
    dx[0] = p * sm::sin(x[0]) + sm::cos(q * x[1]) * sm::tan(0.1 * t) + sm::cos(x[0]);
    dx[1] = sm::atan(p * x[0]) - sm::atan2(x[1], q + x[0] * x[0]) + 0.1 * sm::asin(0.2 * sm::sin(x[0]));
  }
};

TEST(TapeCache, ReplayCoversTheAuxiliaryNodeBuilders) {
  auto series = [](TaylorTape& tt) {
    const double x0[2] = {0.4, -0.3};
    EXPECT_EQ(tt.expand(0.2, x0), TaylorStatus::ok);
    std::vector<double> c;
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k <= 14; ++k) c.push_back(tt.state_series(i)[k]);
    return c;
  };
  TaylorSystem<Spinner> ts(14);
  {
    const Spinner a;
    (void)ts.tape_for(a, {});
  }
  ts.unbind();
  const Spinner same;
  TaylorTape& t1 = ts.tape_for(same, {});
  EXPECT_EQ(ts.num_reuses(), 1u);
  ts.unbind();
  Spinner other;
  other.p = 0.9;
  other.q = 1.7;
  TaylorTape& t2 = ts.tape_for(other, {});
  EXPECT_EQ(&t1, &t2);
  EXPECT_EQ(ts.num_recordings(), 1u);
  EXPECT_EQ(ts.num_constant_updates(), 1u);
  TaylorTape fresh(record_tape(other, Spinner::Mode{}), 2, 14);
  EXPECT_EQ(series(t2), series(fresh));
  EXPECT_TRUE(t2.tape().same_content(fresh.tape()));
}

TEST(TapeCache, BoundTapesOfTwoLiveSystemsAreKeptApart) {
  // Without unbind(), two distinct live objects never share (the address is part of the key).
  TaylorSystem<Kepler> ts(10);
  Kepler a, b;
  b.mu = 3.0;
  TaylorTape& ta = ts.tape_for(a, {});
  TaylorTape& tb = ts.tape_for(b, {});
  EXPECT_NE(&ta, &tb);
  EXPECT_EQ(coefficients(ta, 10, 0.0), fresh_coefficients(a, 10, 0.0));
  EXPECT_EQ(coefficients(tb, 10, 0.0), fresh_coefficients(b, 10, 0.0));
}

TEST(TapeCache, ThreadLeaseIsExclusiveAndStepsMatchAnOwnSystem) {
  const Kepler sys;
  TaylorStepper<Kepler>::State x, xa, xb;
  for (int i = 0; i < 6; ++i) x[i] = kX0[i];
  double h = 0;
  const std::size_t before = thread_tape_cache<Kepler>().system.num_recordings();
  {
    TaylorStepper<Kepler> a({}, {}, {.order = 16});
    const ThreadTapeLease<Kepler> la(a);
    ASSERT_TRUE(la.attached());
    ASSERT_EQ(a.step(sys, {}, 0.0, x, 0.1, h, xa), StepStatus::ok);
    {
      TaylorStepper<Kepler> nested({}, {}, {.order = 16});
      const ThreadTapeLease<Kepler> ln(nested);
      EXPECT_FALSE(ln.attached());  // the cache is busy: own TaylorSystem
      ASSERT_EQ(nested.step(sys, {}, 0.0, x, 0.1, h, xb), StepStatus::ok);
      EXPECT_EQ(nested.taylor_system().num_recordings(), 1u);
    }
    EXPECT_EQ(xa, xb);
  }
  EXPECT_FALSE(thread_tape_cache<Kepler>().in_use);
  {
    const Kepler rebuilt;
    TaylorStepper<Kepler> c({}, {}, {.order = 16});
    const ThreadTapeLease<Kepler> lc(c);
    ASSERT_TRUE(lc.attached());
    ASSERT_EQ(c.step(rebuilt, {}, 0.0, x, 0.1, h, xb), StepStatus::ok);
    EXPECT_EQ(xa, xb);
  }
  // one tape built for both leased propagations
  EXPECT_EQ(thread_tape_cache<Kepler>().system.num_recordings(), before + 1);
}

}  // namespace
}  // namespace trajopt::taylor
