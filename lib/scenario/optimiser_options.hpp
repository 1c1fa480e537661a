#pragma once
// The scenario's `optimiser` section: MBH around a local solver. Defaults are the members'
// initialisers; every key is one row of optimiser_options (docs/architecture.md).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/options.hpp"

namespace trajopt::scenario {

enum class LocalSolver { slsqp, ipopt };
enum class Perturbation { uniform, cauchy, pareto };
// Derivatives for the local solver. automatic: exact (forward sensitivities, docs/formulation.md
// §9) where the problem has them, forward differences otherwise; exact: the same, with a warning
// where it falls back; forward, central: finite differences.
enum class Gradient { automatic, exact, forward, central };
// After the search, program mode only: none, or the free-steering optimum by direct collocation
// started from the best point (docs/formulation.md §11).
enum class Refine { none, collocation };
inline constexpr std::array<std::string_view, 2> local_solver_names{"slsqp", "ipopt"};
inline constexpr std::array<std::string_view, 3> perturbation_names{"uniform", "cauchy", "pareto"};
inline constexpr std::array<std::string_view, 4> gradient_names{"automatic", "exact", "forward", "central"};
inline constexpr std::array<std::string_view, 2> refine_names{"none", "collocation"};
inline std::string_view to_string(LocalSolver v) { return local_solver_names[static_cast<std::size_t>(v)]; }
inline std::string_view to_string(Perturbation v) { return perturbation_names[static_cast<std::size_t>(v)]; }
inline std::string_view to_string(Gradient v) { return gradient_names[static_cast<std::size_t>(v)]; }
inline std::string_view to_string(Refine v) { return refine_names[static_cast<std::size_t>(v)]; }

struct Optimiser {
  LocalSolver local = LocalSolver::slsqp;
  std::uint64_t seed = 1;
  int hops = 100;              // total MBH hops (all chains)
  int stop = 5;                // consecutive non-improving local solves ending a funnel
  std::vector<double> perturb{0.1};  // one value for all active parameters, or one each
  Perturbation perturbation = Perturbation::uniform;
  int chains = 1;
  std::int64_t max_evaluations = 1'000'000;
  double max_wall_s = 50.0;
  double xtol_rel = 1e-8;
  double ftol_rel = 1e-10;
  double constraint_tolerance = 1e-6;
  int local_max_evaluations = 500;
  int local_max_iterations = 0;  // gradients (SQP iterations) per local solve; 0: no limit
  Gradient gradient = Gradient::automatic;
  Refine refine = Refine::none;
  double refine_tolerance = 1e-8;  // largest relative local error of a collocation interval

  // The ranges of optimiser_options (the perturb count against the active parameters and
  // refine's program mode are checked by the loader, which knows the scenario).
  std::optional<core::OptionError> check() const;
  bool IsValid(std::string* error) const { return core::report(check(), error); }
  friend bool operator==(const Optimiser&, const Optimiser&) = default;
};

namespace option_rows {
using O = Optimiser;
inline constexpr double max_count = 100'000'000;
inline const core::Option<O> optimiser_options[] = {
    {.key = "local", .member = core::choice<O, &O::local>(local_solver_names), .doc = "local solver", .subject = "local solver"},
    {.key = "seed", .member = &O::seed, .range = core::at_least(0),
     .doc = "random seed (same seed + threads → identical results)"},
    {.key = "hops", .member = &O::hops, .range = core::between(1, max_count), .doc = "total MBH hop budget"},
    {.key = "stop", .member = &O::stop, .range = core::between(1, max_count),
     .doc = "consecutive non-improving local solves ending a funnel"},
    {.key = "perturb", .member = &O::perturb, .range = core::between(0, 1, true, false),
     .doc = "perturbation half-width as a fraction of (upper − lower); a list has one value per active parameter (in "
            "the order of docs/formulation.md §1), or per design variable in program mode",
     .flags = core::scalar_or_list, .note = "(a fraction of upper − lower)"},
    {.key = "perturbation", .member = core::choice<O, &O::perturbation>(perturbation_names),
     .doc = "perturbation distribution", .subject = "perturbation"},
    {.key = "chains", .member = &O::chains, .range = core::between(1, 1024), .doc = "independent MBH chains"},
    {.key = "max_evaluations", .member = &O::max_evaluations, .range = core::at_least(1),
     .doc = "total objective-evaluation budget"},
    {.key = "max_wall_s", .member = &O::max_wall_s, .range = core::positive(), .unit = "s",
     .doc = "wall-time budget (time spent compiling TSI kernels, `integrator.tsi_compile`, is not charged to it)"},
    {.key = "xtol_rel", .member = &O::xtol_rel, .range = core::positive(), .doc = "local solver relative x tolerance"},
    {.key = "ftol_rel", .member = &O::ftol_rel, .range = core::positive(), .doc = "local solver relative f tolerance"},
    {.key = "constraint_tolerance", .member = &O::constraint_tolerance, .range = core::positive(),
     .doc = "feasibility tolerance (scaled constraints)"},
    {.key = "local_max_evaluations", .member = &O::local_max_evaluations, .range = core::between(1, max_count),
     .doc = "evaluations (propagations, finite-difference ones included) per local solve"},
    {.key = "local_max_iterations", .member = &O::local_max_iterations, .range = core::between(0, max_count),
     .doc = "gradients (SQP iterations) per local solve, however computed; 0 = no limit. With `gradients: exact` an "
            "iteration costs one evaluation, so `local_max_evaluations` alone allows ~9× the iterations of forward "
            "differences on the baseline"},
    {.key = "gradients", .member = core::choice<O, &O::gradient>(gradient_names),
     .doc = "derivatives for the local solver: `exact` = forward sensitivities of the propagation (Runge–Kutta "
            "integrators, parameterised ascent without path limits, element groups or thrust tables; "
            "docs/formulation.md §9; on the baseline the same optimum over ten seeds within 4 mg at half the CPU of "
            "`forward`: docs/performance.md §9), forward differences where they are not available (a warning says so) "
            "or where the ascent does not insert; `automatic` = `exact` where available, forward differences silently "
            "otherwise (TSI, program mode); `forward` / `central` = finite differences. `gradient` is accepted as the "
            "older spelling",
     .subject = "gradients"},
    {.key = "refine", .member = core::choice<O, &O::refine>(refine_names),
     .doc = "program mode only: after the search, the free-steering optimum by Hermite–Simpson collocation with "
            "Ipopt, started from the best point (docs/formulation.md §11); written to `refined_trajectory.csv`, "
            "`refined_controls.csv`, `refine_log.csv` and the `refined_*` keys of summary.csv",
     .flags = core::omit_default_group, .subject = "refinement"},
    {.key = "refine_tolerance", .member = &O::refine_tolerance, .range = core::between(0, 1, true, true),
     .doc = "mesh refinement ends when every interval's relative local error is below it and the final mass changed "
            "by < 0.01 kg since the previous mesh",
     .flags = core::omit_default_group},
};
}  // namespace option_rows
using option_rows::optimiser_options;

inline std::optional<core::OptionError> Optimiser::check() const {
  return core::check_ranges<Optimiser>(*this, optimiser_options);
}

}  // namespace trajopt::scenario
