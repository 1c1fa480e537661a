// Fitting the 32 061-row Mars-GRAM table of Petrovic-T: the final sparse least-squares solves and the
// whole automatic fit. Measurements, not tests (docs/performance.md §7). Run: bench_fit_atmosphere.
#include <benchmark/benchmark.h>

#include "../fit/fit_test_util.hpp"
#include "fit/fit.hpp"

namespace {

using namespace trajopt::fit;
using namespace trajopt::fit::testing;

const FitData& table() {
  static const FitData d = make_table(TableSpec{});
  return d;
}

// Fixed seed structure (5 T sections, ln ρ order 10): two joint SPQR solves with leverage.
void BM_PolynomialFixedStructure(benchmark::State& st) {
  FitOptions o;
  o.continuity = static_cast<Continuity>(st.range(0));
  o.temperature_breaks_km = seed().temperature_boundaries_km;
  o.temperature_orders = {3, 3, 6, 8, 3};
  o.density_order = 10;
  for (auto _ : st) benchmark::DoNotOptimize(fit_atmosphere(table(), o));
  st.SetLabel(fmt::format("{} rows, continuity {}", table().rows(), to_string(o.continuity)));
}
BENCHMARK(BM_PolynomialFixedStructure)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Automatic sections and orders under the seed criteria (≈ 100 solves).
void BM_PolynomialAutomatic(benchmark::State& st) {
  FitOptions o;
  o.continuity = Continuity::none;
  int solves = 0;
  for (auto _ : st) solves = fit_atmosphere(table(), o).solves;
  st.counters["solves"] = solves;
}
BENCHMARK(BM_PolynomialAutomatic)->Unit(benchmark::kMillisecond);

// B-splines with 1 km knots (321 intervals, 324 coefficients), no refinement: SPQR vs CHOLMOD.
void BM_BSplineFixedKnots(benchmark::State& st) {
  FitOptions o;
  o.family = ModelFamily::bspline;
  o.solver = static_cast<SparseMethod>(st.range(0));
  o.initial_knot_spacing_km = 1.0;
  o.max_refinements = 0;
  for (auto _ : st) benchmark::DoNotOptimize(fit_atmosphere(table(), o));
  st.SetLabel(to_string(o.solver));
}
BENCHMARK(BM_BSplineFixedKnots)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
