// Cost of the derivatives of the baseline ascent problem (docs/performance.md §9), at the
// nominal start of scenarios/mav_baseline.yaml (7 active parameters + the reserve, RKF7(8) at
// rtol 1e-10):
//   Evaluate/forward     one evaluation as the finite-difference runs make it (no trace)
//   Evaluate/exact       one evaluation that also records its trace (what `exact` evaluates)
//   Gradient/exact/ISA   the exact gradient at the point just evaluated: the configuration's
//                        differences and the dual replay (8 directions), no propagation, with
//                        the dual RK step's variant for ISA (core/vector_isa.hpp; those the CPU
//                        lacks are skipped)
//   Gradient/forward     the forward-difference gradient: 8 perturbed evaluations
//   Gradient/central     16 perturbed evaluations
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "core/vector_isa.hpp"
#include "mission/ascent_problem.hpp"
#include "optimise/gradients.hpp"
#include "scenario/load.hpp"

namespace {

using namespace trajopt;

const std::string baseline = std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/mav_baseline.yaml";

mission::AscentProblem problem(const char* gradients) {
  return mission::AscentProblem(scenario::load_scenario(baseline, {std::string("optimiser.gradients=") + gradients}));
}

void Evaluate(benchmark::State& state, const char* gradients) {
  const auto p = problem(gradients);
  const auto x = p.nominal_point();
  for (auto _ : state) benchmark::DoNotOptimize(p.evaluate(x.data()));
}

void GradientExact(benchmark::State& state, VectorIsa isa) {
  if (!force_vector_isa(isa)) {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  const auto p = problem("exact");
  const auto x = p.nominal_point();
  p.evaluate(x.data());
  optimise::Gradient g;
  for (auto _ : state) {
    if (!p.gradient(x.data(), g)) state.SkipWithError("no exact gradient at the nominal point");
    benchmark::DoNotOptimize(g);
  }
  force_vector_isa(std::nullopt);
}

void GradientFd(benchmark::State& state, optimise::FdScheme scheme) {
  const auto p = problem("forward");
  const auto x = p.nominal_point();
  const auto f0 = p.evaluate(x.data());
  optimise::Gradient g;
  for (auto _ : state) benchmark::DoNotOptimize(optimise::finite_difference_gradient(p, x.data(), f0, scheme, g));
}

BENCHMARK_CAPTURE(Evaluate, forward, "forward")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Evaluate, exact, "exact")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(GradientExact, baseline, VectorIsa::baseline)->Name("Gradient/exact/baseline")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(GradientExact, avx2, VectorIsa::avx2)->Name("Gradient/exact/avx2")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(GradientExact, avx512, VectorIsa::avx512)->Name("Gradient/exact/avx512")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(GradientFd, forward, optimise::FdScheme::forward)->Name("Gradient/forward")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(GradientFd, central, optimise::FdScheme::central)->Name("Gradient/central")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
