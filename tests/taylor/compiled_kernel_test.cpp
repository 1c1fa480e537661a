// Compiled Taylor kernels (integrators/taylor/compiled_kernel.hpp) against the interpreter they
// replace: every recurrence, ODE tapes, whole propagations — the same coefficients and states
// bit for bit — plus the fall-backs: special cases at order 0 (the kernel declines) and no
// working compiler (the interpreter is used). Each test compiles into its own empty cache.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/scalar.hpp"
#include "integrators/propagate.hpp"
#include "integrators/taylor/compiled_kernel.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "mission/lowthrust_from_scenario.hpp"
#include "mission/systems.hpp"
#include "ode/lowthrust.hpp"
#include "scenario/load.hpp"
#include "taylor/test_systems.hpp"

namespace trajopt::taylor {
namespace {

namespace fs = std::filesystem;

// A fresh kernel cache for one test (removed afterwards), and TRAJOPT_CXX as given.
class KernelEnv {
 public:
  explicit KernelEnv(const char* cxx = nullptr) {
    static int n = 0;
    dir_ = fs::temp_directory_path() / ("trajopt_kernels_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    ::setenv("TRAJOPT_KERNEL_CACHE", dir_.c_str(), 1);
    if (cxx != nullptr) ::setenv("TRAJOPT_CXX", cxx, 1);
  }
  ~KernelEnv() {
    ::unsetenv("TRAJOPT_KERNEL_CACHE");
    ::unsetenv("TRAJOPT_CXX");
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

 private:
  fs::path dir_;
};

// Expands `tape` at (t0, x0) with the interpreter and with the kernel; every coefficient of
// every node must be the same double (orders 0..K of the states, 0..K−1 of the others, and
// order K of the observed functions after complete()).
void expect_same_expansion(const Tape& tape, int num_states, int order, double t0, const double* x0, bool expect_kernel = true) {
  TaylorTape interp(tape, num_states, order), comp(tape, num_states, order);
  comp.set_compiled(true);
  const TaylorStatus si = interp.expand(t0, x0, true), sc = comp.expand(t0, x0, true);
  ASSERT_EQ(si, sc) << to_string(si) << " vs " << to_string(sc);
  EXPECT_EQ(comp.kernel_loaded(), expect_kernel) << comp.kernel_error();
  for (std::int32_t n = 0; n < static_cast<std::int32_t>(tape.size()); ++n)
    for (int k = 0; k < order; ++k)
      ASSERT_EQ(interp.node_series(n)[k], comp.node_series(n)[k]) << "node " << n << " (" << op_name(tape.nodes()[static_cast<std::size_t>(n)].op)
                                                                  << "), order " << k << " of " << order;
  for (int i = 0; i < num_states; ++i) ASSERT_EQ(interp.state_series(i)[order], comp.state_series(i)[order]) << "state " << i;
  for (int j = 0; j < interp.num_observed(); ++j) ASSERT_EQ(interp.observed_series(j)[order], comp.observed_series(j)[order]) << "observed " << j;
}

// One tape of t with every operation the engine has, fused unary chains and a degree-bounded
// product among them.
Tape every_operation() {
  Tape tape;
  {
    Recording rec(tape);
    const Var t = tape.input();
    const Var u = 1.0 + t * t;
    tape.add_output(sm::exp(sm::sin(t)) * sm::log(2.0 + sm::cos(t)));
    tape.add_output(sm::sqrt(u) / (3.0 + t));
    tape.add_output(sm::pow(u, 0.7) + sm::pow(u, -1.5));
    tape.add_output(sm::atan2(t, 2.0 + t) + sm::atan(t / 2.0));
    tape.add_output(sm::asin(t / 3.0) - sm::acos(t / 4.0) + sm::tan(t / 2.0));
    tape.add_output(5.0 / u - (t - 1.0) * 2.0 * 0.5);
    tape.add_output((2.0 * t + 1.0) * u * u);  // (2t + 1): degree 1
  }
  return tape;
}

TEST(CompiledKernel, EveryRecurrenceMatchesTheInterpreterBitForBit) {
  KernelEnv env;
  const Tape tape = every_operation();
  // orders 1…30: at 30 the kernel has more than 3000 terms and sums over 8 terms become loops
  for (const int order : {1, 2, 5, 12, 20, 30}) expect_same_expansion(tape, 0, order, 0.3, nullptr);
}

TEST(CompiledKernel, OdeTapesMatchTheInterpreterBitForBit) {
  KernelEnv env;
  const testing::KeplerOrbit orbit;
  const auto s0 = orbit.state(0);
  double x[6];
  for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(s0[static_cast<std::size_t>(i)]);
  for (const int order : {8, 20}) {
    expect_same_expansion(record_tape(testing::Kepler{}, {}), 6, order, 0.0, x);
    expect_same_expansion(record_tape(testing::KeplerSqrt{}, {}), 6, order, 0.0, x);
  }
}

TEST(CompiledKernel, DeclinesASquareRootOfZeroAndTheInterpreterExpandsOneSided) {
  KernelEnv env;
  Tape tape;
  {
    Recording rec(tape);
    const Var t = tape.input();
    tape.add_output(sm::sqrt(t * t) * t);  // √(t²) at t0 = 0: one-sided series, interpreter only
    tape.add_output(sm::sqrt(1.0 + t));
  }
  expect_same_expansion(tape, 0, 10, 0.0, nullptr);
  expect_same_expansion(tape, 0, 10, 0.5, nullptr);  // and the kernel is used where it can be
}

TEST(CompiledKernel, PropagationsAreTheInterpretersBitForBit) {
  KernelEnv env;
  const auto sc = scenario::load_scenario(std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/lowthrust_tangential_asteroid.yaml");
  auto run = [&]<class Sys>(const Sys& sys, bool compiled) {
    TaylorOptions opt;
    opt.order = 12;
    opt.compiled = compiled;
    integrators::ToleranceSettings tol;
    tol.rtol = 1e-10;
    tol.atol_other = 1e-10;
    TaylorStepper<Sys> st(tol, {}, opt);
    integrators::PropagateOptions o;
    o.t_end = sys.config().end_time_s;
    o.initial_step_s = 100.0;
    return integrators::propagate(sys, st, 0.0, mission::to_state<Sys::N>(sys.initial_state()), o);
  };
  const ode::LowThrustCartesianSystem cart(mission::lowthrust_config(sc));
  const ode::LowThrustUsmSystem usm(mission::lowthrust_config(sc));
  const auto ci = run(cart, false), cc = run(cart, true);
  ASSERT_TRUE(ci.success() && cc.success()) << ci.message << cc.message;
  EXPECT_EQ(ci.x, cc.x);
  EXPECT_EQ(ci.counters.steps, cc.counters.steps);
  const auto ui = run(usm, false), uc = run(usm, true);
  ASSERT_TRUE(ui.success() && uc.success()) << ui.message << uc.message;
  EXPECT_EQ(ui.x, uc.x);
}

TEST(CompiledKernel, WithoutAWorkingCompilerTheInterpreterIsUsed) {
  // order 6: a structure no other test of this process compiles (kernel_for keeps kernels by
  // structure for the whole process)
  KernelEnv env("/nonexistent/c++");
  const Tape tape = every_operation();
  TaylorTape comp(tape, 0, 6);
  comp.set_compiled(true);
  ASSERT_EQ(comp.expand(0.3, nullptr, true), TaylorStatus::ok);
  EXPECT_FALSE(comp.kernel_loaded());
  EXPECT_NE(comp.kernel_error().find("kernel compilation failed"), std::string::npos) << comp.kernel_error();
  expect_same_expansion(tape, 0, 6, 0.3, nullptr, false);
}

TEST(CompiledKernel, KernelsAreKeptInTheCacheByTheirSource) {
  KernelEnv env;
  const Tape tape = every_operation();
  TaylorTape a(tape, 0, 7);
  std::string error;
  ASSERT_NE(load_kernel(a.kernel_source(), error), nullptr) << error;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(kernel_cache_dir())) files += e.path().extension() == ".so" ? 1 : 0;
  EXPECT_EQ(files, 1u);  // one shared object, no temporary left behind
  for (const auto& e : fs::directory_iterator(kernel_cache_dir())) EXPECT_EQ(e.path().extension(), ".so") << e.path();
  EXPECT_EQ(load_kernel(a.kernel_source(), error), load_kernel(a.kernel_source(), error));  // loaded once
}

// Deferred compilation (the warm-up's): the interpreter expands while the kernels compile in the
// background, in parallel; once the compilations are waited for, the kernels are used and give
// the interpreter's coefficients bit for bit. Orders 3 and 4: structures no other test compiles.
TEST(CompiledKernel, DeferredKernelsCompileInTheBackgroundAndAreUsedOnceBuilt) {
  KernelEnv env;
  const Tape tape = every_operation();
  TaylorTape a(tape, 0, 3), b(tape, 0, 4);
  a.set_compiled(true);
  b.set_compiled(true);
  const std::int64_t compiled0 = kernel_compile_stats().compiled;
  defer_kernel_compilation(true);
  ASSERT_EQ(a.expand(0.3, nullptr, true), TaylorStatus::ok);
  ASSERT_EQ(b.expand(0.3, nullptr, true), TaylorStatus::ok);
  EXPECT_FALSE(a.kernel_loaded());  // still compiling: the interpreter expanded
  EXPECT_FALSE(b.kernel_loaded());
  EXPECT_TRUE(a.kernel_error().empty()) << a.kernel_error();
  defer_kernel_compilation(false);  // waits for both
  EXPECT_EQ(kernel_compile_stats().compiled - compiled0, 2);
  ASSERT_EQ(a.expand(0.3, nullptr, true), TaylorStatus::ok);
  ASSERT_EQ(b.expand(0.3, nullptr, true), TaylorStatus::ok);
  EXPECT_TRUE(a.kernel_loaded()) << a.kernel_error();
  EXPECT_TRUE(b.kernel_loaded()) << b.kernel_error();
  expect_same_expansion(tape, 0, 3, 0.3, nullptr);
  expect_same_expansion(tape, 0, 4, 0.3, nullptr);
}

// A kernel that fails to compile in the background: the next expansion reports the failure and
// the interpreter is used from there on (order 9: a structure no other test compiles).
TEST(CompiledKernel, ADeferredKernelThatFailsToCompileFallsBackToTheInterpreter) {
  KernelEnv env("/nonexistent/c++");
  const Tape tape = every_operation();
  TaylorTape interp(tape, 0, 9), comp(tape, 0, 9);
  comp.set_compiled(true);
  defer_kernel_compilation(true);
  ASSERT_EQ(comp.expand(0.3, nullptr, true), TaylorStatus::ok);
  defer_kernel_compilation(false);
  ASSERT_EQ(comp.expand(0.3, nullptr, true), TaylorStatus::ok);
  EXPECT_FALSE(comp.kernel_loaded());
  EXPECT_NE(comp.kernel_error().find("kernel compilation failed"), std::string::npos) << comp.kernel_error();
  ASSERT_EQ(interp.expand(0.3, nullptr, true), TaylorStatus::ok);
  for (std::int32_t n = 0; n < static_cast<std::int32_t>(tape.size()); ++n)
    for (int k = 0; k < 9; ++k) ASSERT_EQ(interp.node_series(n)[k], comp.node_series(n)[k]) << "node " << n << ", order " << k;
}

}  // namespace
}  // namespace trajopt::taylor
