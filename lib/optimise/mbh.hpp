#pragma once
// Monotonic Basin Hopping (Leary 2000; docs/formulation.md §4, pseudo-code after Englander &
// Englander 2014), pagmo-style: an algorithm object with options, evolve() on a problem.
//
// A chain: local solve from a random point → the funnel's current point; then repeatedly
// perturb the current point (clipped to the bounds), local solve, and accept the result when it
// is better (feasibility first, problem.hpp). `stop` consecutive solves without a significant
// improvement end the funnel; the chain restarts from a fresh uniform random point, keeping its
// best. Several independent chains run on threads; chain c draws from Rng(splitmix64(seed + c))
// and gets a fixed share of the hop and evaluation budgets, so the same seed and number of
// chains give bit-identical results whatever the number of threads (only the wall-time limit
// and the stop flag can make a run timing-dependent).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "optimise/local_solver.hpp"
#include "optimise/mbh_log.hpp"
#include "optimise/problem.hpp"

namespace trajopt::optimise {

enum class Perturbation {
  uniform,         // x_i + U(−1, 1)·σ_i                                (Leary 2000; pagmo)
  cauchy,          // x_i + σ_i·tan(π(U − ½))                           (Englander & Englander 2014)
  bipolar_pareto,  // x_i ± σ_i·((1 − U)^(−1/α) − 1), sign ±1 equally likely: a Lomax
                   // (Pareto II) magnitude on either side — long tails, most hops small
};

// σ_i = perturb_i·(ub_i − lb_i).
struct MbhOptions {
  unsigned stop = 5;                       // consecutive non-improving local solves end a funnel
  std::vector<double> perturb{0.05};       // one value for all variables, or one per variable
  Perturbation perturbation = Perturbation::uniform;
  double pareto_alpha = 1.4;               // shape α of the bipolar Pareto hop
  std::size_t max_hops = 100;              // local solves in total, shared evenly by the chains
  std::size_t max_evaluations = std::numeric_limits<std::size_t>::max();  // total, shared evenly
  double max_wall_s = std::numeric_limits<double>::infinity();            // timing-dependent!
  // Seconds of wall time since the process started that max_wall_s does not count (compiling
  // TSI kernels): the budget then measures the search, not the state of a kernel cache.
  std::function<double()> uncounted_s;
  unsigned chains = 1;
  unsigned threads = 0;                    // 0: min(chains, hardware threads)
  std::uint64_t seed = 0;
  double constraint_tolerance = 1e-6;      // MBH's own feasibility judgement of local results
  double improvement_tolerance = 1e-9;     // relative; smaller gains do not reset the counter
  std::optional<double> target_objective;  // a chain stops once it holds a feasible f <= target
  std::vector<double> x0;                  // optional start of chain 0's first funnel
  const std::atomic<bool>* stop_flag = nullptr;  // raised (e.g. by SIGINT) → "interrupted"
};

// Passed to the progress callback after every hop (serialised: never two calls at once).
struct MbhProgress {
  const MbhLogRow* row = nullptr;  // the hop just finished
  std::size_t hops = 0, max_hops = 0;
  std::size_t evaluations = 0, max_evaluations = 0;
  double best_objective = 0, best_violation = 0;  // over all chains so far
  bool best_feasible = false;
  double elapsed_s = 0;
  double eta_s = 0;  // from the most consumed budget (hops, evaluations, time); inf if unknown
};

// How the best objective is shown: `scale` × objective, then " unit" when given, after "name "
// when given — e.g. {"GLOM", 100, "kg"} for an objective of GLOM / 100 kg.
struct ObjectiveDisplay {
  std::string name;
  double scale = 1.0;
  std::string unit;
};

// One progress line for stderr, e.g.
//   "MBH hop 37/200 chain 1 | best 227.41 feasible | evals 15234/inf | 12.3 s elapsed, ETA 54 s"
//   "MBH hop 37/200 chain 1 | best GLOM 141.15107 kg feasible | ..."  (with an ObjectiveDisplay)
std::string format_progress(const MbhProgress& p, const ObjectiveDisplay& shown = {});

enum class MbhStatus { hop_limit, evaluation_limit, time_limit, interrupted, target_reached };
const char* to_string(MbhStatus s);

struct MbhChainSummary {
  unsigned chain = 0;
  std::uint64_t seed = 0;
  MbhStatus status = MbhStatus::hop_limit;
  std::size_t hops = 0, funnels = 0, evaluations = 0;
  Assessment best;
};

// The worker threads evolve() uses: `requested` (0: the hardware threads), at most one per chain.
unsigned effective_threads(unsigned requested, unsigned chains);

struct MbhResult {
  std::vector<double> x;  // the best point over all chains
  double objective = HUGE_VAL, violation = HUGE_VAL;
  bool feasible = false;
  unsigned best_chain = 0;
  MbhStatus status = MbhStatus::hop_limit;
  std::size_t hops = 0, funnels = 0, evaluations = 0;
  double wall_s = 0;
  unsigned threads = 0;   // worker threads used (effective_threads)
  std::vector<MbhChainSummary> chains;
  std::vector<MbhLogRow> log;  // chain 0's hops in order, then chain 1's, …

  std::string brief_report() const;
};

// How far apart the chains' bests lie. Independent chains that end at different objectives say
// that the budget did not settle the problem; `disagree` flags a relative spread of the feasible
// bests above `threshold`, or a chain without a feasible best while another has one.
struct ChainSpread {
  unsigned chains = 0, feasible_chains = 0;
  unsigned best_chain = 0, worst_chain = 0;  // among the feasible chains
  double best_objective = HUGE_VAL, worst_objective = HUGE_VAL;
  double relative = 0;  // (worst − best) / max(|best|, 1e-300); 0 with fewer than 2 feasible chains
  bool disagree(double threshold) const {
    return relative > threshold || (feasible_chains > 0 && feasible_chains < chains);
  }
};
// The threshold runs report against: 0.1 % of the objective (0.14 kg of a 141 kg GLOM).
inline constexpr double chain_spread_threshold = 1e-3;
ChainSpread chain_spread(const MbhResult& r);

class Mbh {
 public:
  Mbh(const LocalSolver& local, MbhOptions options) : local_(local), options_(std::move(options)) {}
  void set_progress(std::function<void(const MbhProgress&)> cb) { progress_ = std::move(cb); }
  const MbhOptions& options() const { return options_; }

  // Never throws for problem or solver failures; throws std::invalid_argument for unusable
  // options or bounds (infinite bounds, wrong perturb size).
  MbhResult evolve(const Problem& problem) const;

 private:
  const LocalSolver& local_;
  MbhOptions options_;
  std::function<void(const MbhProgress&)> progress_;
};

}  // namespace trajopt::optimise
