// Recording: constant folding, common-subexpression reuse, cheap Var∘double nodes, ADL through
// trajopt::sm, and that a recorded tape reproduces the double evaluation of the same template.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/scalar.hpp"
#include "core/vec3.hpp"
#include "integrators/taylor/taylor_tape.hpp"

namespace trajopt::taylor {
namespace {

int count(const Tape& t, Op op) {
  int n = 0;
  for (const Node& node : t.nodes()) n += node.op == op;
  return n;
}

TEST(TaylorTapeRecording, OperationsOnConstantsAreFoldedAtRecordTime) {
  Tape tape;
  Recording rec(tape);
  const Var t = tape.input();
  const Var c = sm::sqrt(Var(2.0)) * 3.0 + sm::sin(Var(1.0)) - sm::atan2(Var(1.0), Var(2.0)) / 4.0;
  ASSERT_TRUE(c.is_constant());
  EXPECT_EQ(c.constant_value(), std::sqrt(2.0) * 3.0 + std::sin(1.0) - std::atan2(1.0, 2.0) / 4.0);
  EXPECT_EQ(tape.size(), 1u);  // only the input
  // Identities do not create nodes either.
  const Var same = ((t * 1.0 + 0.0) / 1.0 - 0.0) * Var(1.0);
  EXPECT_EQ(same.id(), t.id());
  EXPECT_TRUE((t * 0.0).is_constant());
  EXPECT_EQ(tape.size(), 1u);
  EXPECT_EQ(sm::pow(t, 0.0).constant_value(), 1.0);
  EXPECT_EQ(tape.size(), 1u);
}

TEST(TaylorTapeRecording, CommonSubexpressionsAreShared) {
  Tape tape;
  Recording rec(tape);
  const Var x = tape.input();
  const Var y = tape.input();
  const Var a = sm::sin(x) * sm::cos(x) + sm::exp(x * y);
  const std::size_t n = tape.size();
  const Var b = sm::cos(x) * sm::sin(x) + sm::exp(y * x);  // commuted, same nodes
  EXPECT_EQ(a.id(), b.id());
  EXPECT_EQ(tape.size(), n);
  // input, input, sin, cos (pair), mul, mul, exp, add
  EXPECT_EQ(tape.size(), 8u);
  EXPECT_EQ(count(tape, Op::sin), 1);
  EXPECT_EQ(count(tape, Op::cos), 1);
}

TEST(TaylorTapeRecording, VarDoubleOperationsUseCheapNodes) {
  Tape tape;
  Recording rec(tape);
  const Var x = tape.input();
  const Var e = x * 2.5 + 3.0;
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>(e.id())].op, Op::shift);
  EXPECT_EQ(count(tape, Op::scale), 1);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>((1.0 - x).id())].op, Op::rsub);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>((2.0 / x).id())].op, Op::rdiv);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>((x / 2.0).id())].op, Op::divc);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>((x * x).id())].op, Op::square);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>((x - 4.0).id())].op, Op::shift);
  EXPECT_EQ(count(tape, Op::mul), 0);
  EXPECT_EQ(count(tape, Op::div), 0);
  EXPECT_EQ(count(tape, Op::constant), 0);  // constants live in the nodes, not as series
  EXPECT_EQ((-(-x)).id(), x.id());
}

TEST(TaylorTapeRecording, SmallIntegerPowersBecomeProducts) {
  Tape tape;
  Recording rec(tape);
  const Var x = tape.input();
  (void)sm::pow(x, 2.0);
  (void)sm::pow(x, 3.0);
  (void)sm::pow(x, 4.0);
  (void)sm::pow(x, -2.0);
  EXPECT_EQ(count(tape, Op::pow), 0);
  (void)sm::pow(x, -1.5);
  EXPECT_EQ(count(tape, Op::pow), 1);
  EXPECT_EQ(count(tape, Op::sqrt), 0);
  (void)sm::pow(x, 0.5);
  EXPECT_EQ(count(tape, Op::sqrt), 1);
}

TEST(TaylorTapeRecording, TanAndInverseFunctionsRecordTheirHelpers) {
  Tape tape;
  Recording rec(tape);
  const Var x = tape.input();
  const Var t = sm::tan(x);
  const Node& tn = tape.nodes()[static_cast<std::size_t>(t.id())];
  ASSERT_EQ(tn.op, Op::tan);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>(tn.aux)].op, Op::square);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>(tn.aux)].a, t.id());
  EXPECT_EQ(sm::square(t).id(), tn.aux);  // the user's tan² reuses the helper
  const Var s = sm::asin(x), c = sm::acos(x);
  EXPECT_EQ(tape.nodes()[static_cast<std::size_t>(s.id())].aux, tape.nodes()[static_cast<std::size_t>(c.id())].aux);
  const std::size_t n = tape.size();
  (void)sm::atan2(x, Var(2.0));  // x² + 4: square, shift, atan2 (+ the constant 2 as a node)
  EXPECT_EQ(tape.size(), n + 3);
}

TEST(TaylorTapeRecording, NonConstantOperationOutsideRecordingThrows) {
  Tape tape;
  Var x;
  {
    Recording rec(tape);
    x = tape.input();
  }
  EXPECT_THROW((void)(x + x), std::logic_error);
  EXPECT_NO_THROW((void)(Var(1.0) + Var(2.0)));
}

TEST(TaylorTapeRecording, RecordingsNestAndRestore) {
  Tape outer, inner;
  Recording r1(outer);
  const Var x = outer.input();
  {
    Recording r2(inner);
    const Var y = inner.input();
    (void)sm::exp(y);
    EXPECT_EQ(inner.size(), 2u);
  }
  (void)sm::sin(x);
  EXPECT_EQ(outer.size(), 3u);  // input, sin, cos
  EXPECT_EQ(inner.size(), 2u);
}

// A model written once with trajopt::sm and Vec3, as the real models are.
template <class S>
S model(const S& t, const S* x) {
  const Vec3<S> r{x[0], x[1], x[2]};
  const S rn = norm(r);
  const S h = rn - 3.0;
  const S rho = 1.2 * sm::exp(-h / 0.7);
  const S ang = sm::atan2(r.y, r.x) + sm::asin(r.z / rn) + sm::acos(0.5 * r.z / rn);
  const S p = sm::pow(rn, -1.5) + sm::pow(h, 3.0) + sm::square(sm::tan(0.1 * t));
  return rho * sm::cos(ang) / (1.0 + sm::log(rn)) + sm::sin(ang) * sm::atan(t) - p + 2.0 / rn;
}

TEST(TaylorTapeRecording, SmWrappersResolveToVarByAdlAndTheTapeReproducesTheDoubleModel) {
  // x(t) = (3 + 0.5t, 0.2 + t, 0.4 − 0.3t): the model as a function of t alone.
  Tape tape;
  {
    Recording rec(tape);
    const Var t = tape.input();
    const Var x[3] = {3.0 + 0.5 * t, 0.2 + t, 0.4 - 0.3 * t};
    tape.add_output(model(t, x));
  }
  EXPECT_GT(count(tape, Op::atan2), 0);
  EXPECT_GT(count(tape, Op::asin), 0);
  EXPECT_GT(count(tape, Op::acos), 0);
  EXPECT_GT(count(tape, Op::exp), 0);
  EXPECT_GT(count(tape, Op::log), 0);
  EXPECT_GT(count(tape, Op::pow), 0);
  EXPECT_GT(count(tape, Op::tan), 0);
  TaylorTape tt(std::move(tape), 0, 3);
  for (const double t0 : {0.0, 0.37, 1.5}) {
    ASSERT_EQ(tt.expand(t0, nullptr, true), TaylorStatus::ok);
    const double x[3] = {3.0 + 0.5 * t0, 0.2 + t0, 0.4 - 0.3 * t0};
    const double ref = model(t0, x);
    EXPECT_NEAR(tt.observed_series(0)[0], ref, 1e-14 * std::abs(ref)) << "t0 = " << t0;
  }
}

}  // namespace
}  // namespace trajopt::taylor
