#include "optimise/mbh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "optimise/rng.hpp"

namespace trajopt::optimise {

const char* to_string(MbhStatus s) {
  switch (s) {
    case MbhStatus::hop_limit: return "hop_limit";
    case MbhStatus::evaluation_limit: return "evaluation_limit";
    case MbhStatus::time_limit: return "time_limit";
    case MbhStatus::interrupted: return "interrupted";
    case MbhStatus::target_reached: return "target_reached";
  }
  return "unknown";
}

std::string MbhResult::brief_report() const {
  std::ostringstream s;
  s.precision(10);
  s << "MBH " << to_string(status) << ": best " << objective << (feasible ? " (feasible" : " (infeasible")
    << ", violation " << violation << ", chain " << best_chain << "), " << hops << " hops, " << funnels
    << " funnels, " << evaluations << " evaluations, " << wall_s << " s";
  return s.str();
}

std::string format_progress(const MbhProgress& p, const ObjectiveDisplay& shown) {
  std::ostringstream s;
  s.precision(8);
  s << "MBH hop " << p.hops << '/' << p.max_hops;
  if (p.row) s << " chain " << p.row->chain;
  s << " | best ";
  if (!shown.name.empty()) s << shown.name << ' ';
  s << shown.scale * p.best_objective;
  if (!shown.unit.empty()) s << ' ' << shown.unit;
  s << (p.best_feasible ? " feasible" : " infeasible");
  if (!p.best_feasible) s << " (violation " << p.best_violation << ')';
  s << " | evals " << p.evaluations;
  if (p.max_evaluations != std::numeric_limits<std::size_t>::max()) s << '/' << p.max_evaluations;
  s.precision(3);
  s << " | " << p.elapsed_s << " s elapsed, ETA ";
  if (std::isfinite(p.eta_s)) s << p.eta_s << " s"; else s << '?';
  return s.str();
}

namespace {

using Clock = std::chrono::steady_clock;

// Budget share of chain c when `total` is split over `chains` (the first ones get the rest).
std::size_t share(std::size_t total, unsigned chains, unsigned c) {
  if (total == std::numeric_limits<std::size_t>::max()) return total;
  return total / chains + (c < total % chains ? 1 : 0);
}

// What the chains share: totals for the progress line and the serialised callback.
struct Shared {
  std::mutex mutex;
  std::size_t hops = 0, evaluations = 0;
  Assessment best;
  bool have_best = false;
};

class Chain {
 public:
  Chain(const Problem& p, const LocalSolver& local, const MbhOptions& o, unsigned index, std::size_t max_hops,
        std::size_t max_evaluations, Clock::time_point start, Clock::time_point deadline)
      : p_(p), local_(local), o_(o), index_(index), seed_(splitmix64(o.seed + index)), rng_(seed_),
        max_hops_(max_hops), max_evals_(max_evaluations), start_(start), deadline_(deadline),
        lb_(p.lower()), ub_(p.upper()), sigma_(lb_.size()) {
    for (std::size_t i = 0; i < lb_.size(); ++i)
      sigma_[i] = (o.perturb.size() == 1 ? o.perturb[0] : o.perturb[i]) * (ub_[i] - lb_[i]);
  }

  void run(Shared& shared, const std::function<void(const MbhProgress&)>& progress) {
    while (may_continue()) {
      ++funnels_;
      std::vector<double> x = (index_ == 0 && funnels_ == 1 && !o_.x0.empty()) ? o_.x0 : random_point();
      LocalResult current = hop(x, shared, progress, /*from=*/nullptr);
      unsigned not_improved = 0;
      while (not_improved < o_.stop && may_continue()) {
        LocalResult trial = hop(perturbed(current.x), shared, progress, &current);
        if (rows_.back().accepted) {
          if (!significantly_better(assessment(trial), assessment(current), o_.improvement_tolerance))
            ++not_improved;
          else
            not_improved = 0;
          current = std::move(trial);
        } else {
          ++not_improved;
        }
      }
    }
  }

  MbhChainSummary summary() const {
    MbhChainSummary s;
    s.chain = index_;
    s.seed = seed_;
    s.status = status_;
    s.hops = rows_.size();
    s.funnels = funnels_;
    s.evaluations = evaluations_;
    s.best = best_;
    return s;
  }
  const std::vector<double>& best_x() const { return best_x_; }
  const Assessment& best() const { return best_; }
  std::vector<MbhLogRow>& rows() { return rows_; }

 private:
  // MBH's own feasibility judgement, with its tolerance.
  Assessment assessment(const LocalResult& r) const {
    Assessment a = r.assessment();
    a.feasible = !a.failed && a.violation <= o_.constraint_tolerance;
    return a;
  }

  bool may_continue() {
    if (o_.stop_flag && o_.stop_flag->load(std::memory_order_relaxed)) return end(MbhStatus::interrupted);
    if (have_best_ && o_.target_objective && best_.feasible && best_.objective <= *o_.target_objective)
      return end(MbhStatus::target_reached);
    if (rows_.size() >= max_hops_) return end(MbhStatus::hop_limit);
    if (evaluations_ >= max_evals_) return end(MbhStatus::evaluation_limit);
    SolveControl budget;
    budget.deadline = deadline_;
    budget.uncounted_s = o_.uncounted_s;
    if (budget.past_deadline()) return end(MbhStatus::time_limit);
    return true;
  }
  bool end(MbhStatus s) {
    status_ = s;
    return false;
  }

  std::vector<double> random_point() {
    std::vector<double> x(lb_.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng_.uniform(lb_[i], ub_[i]);
    return x;
  }

  std::vector<double> perturbed(const std::vector<double>& from) {
    std::vector<double> x(from);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double u = rng_.uniform();
      double step = 0.0;
      switch (o_.perturbation) {
        case Perturbation::uniform: step = (2.0 * u - 1.0) * sigma_[i]; break;
        case Perturbation::cauchy: step = sigma_[i] * std::tan(std::numbers::pi * (u - 0.5)); break;
        case Perturbation::bipolar_pareto: {
          const double sign = rng_.uniform() < 0.5 ? -1.0 : 1.0;
          step = sign * sigma_[i] * (std::pow(1.0 - u, -1.0 / o_.pareto_alpha) - 1.0);
          break;
        }
      }
      x[i] = std::clamp(x[i] + step, lb_[i], ub_[i]);
    }
    return x;
  }

  // One local solve from x; logs it and updates the chain best. `from` is the funnel's current
  // point (nullptr for a funnel's first solve, which is always accepted).
  LocalResult hop(const std::vector<double>& x, Shared& shared, const std::function<void(const MbhProgress&)>& progress,
                  const LocalResult* from) {
    SolveControl ctl;
    ctl.stop = o_.stop_flag;
    ctl.deadline = deadline_;
    ctl.uncounted_s = o_.uncounted_s;
    ctl.max_evaluations = max_evals_ == std::numeric_limits<std::size_t>::max() ? max_evals_ : max_evals_ - evaluations_;
    LocalResult r;
    try {
      r = local_.solve(p_, x, ctl);
    } catch (const std::exception& e) {  // the solvers promise not to throw; survive anyway
      r = LocalResult{};
      r.x = x;
      r.message = std::string("local solver threw: ") + e.what();
    }
    if (r.x.size() != x.size()) r.x = x;
    evaluations_ += r.evaluations;
    const Assessment a = assessment(r);

    MbhLogRow row;
    row.hop = rows_.size() + 1;
    row.chain = index_;
    row.funnel = funnels_;
    row.start_objective = r.start.objective;
    row.local_objective = a.objective;
    row.constraint_violation = a.violation;
    row.feasible = a.feasible;
    row.accepted = from == nullptr || better(a, assessment(*from));
    row.improved = !have_best_ || significantly_better(a, best_, o_.improvement_tolerance);
    if (!have_best_ || better(a, best_)) {
      best_ = a;
      best_x_ = r.x;
      have_best_ = true;
    }
    row.best_objective = best_.objective;
    row.best_feasible = best_.feasible;
    row.local_evaluations = r.evaluations;
    row.local_status = r.status;
    row.message = r.message;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    row.wall_s = elapsed;
    rows_.push_back(row);

    {
      std::lock_guard<std::mutex> lock(shared.mutex);
      ++shared.hops;
      shared.evaluations += r.evaluations;
      if (!shared.have_best || better(a, shared.best)) {
        shared.best = a;
        shared.have_best = true;
      }
      if (progress) {
        MbhProgress pr;
        pr.row = &rows_.back();
        pr.hops = shared.hops;
        pr.max_hops = o_.max_hops;
        pr.evaluations = shared.evaluations;
        pr.max_evaluations = o_.max_evaluations;
        pr.best_objective = shared.best.objective;
        pr.best_violation = shared.best.violation;
        pr.best_feasible = shared.best.feasible;
        pr.elapsed_s = elapsed;
        double fraction = static_cast<double>(pr.hops) / static_cast<double>(std::max<std::size_t>(1, o_.max_hops));
        if (o_.max_evaluations != std::numeric_limits<std::size_t>::max())
          fraction = std::max(fraction, static_cast<double>(pr.evaluations) / static_cast<double>(o_.max_evaluations));
        if (std::isfinite(o_.max_wall_s) && o_.max_wall_s > 0) fraction = std::max(fraction, elapsed / o_.max_wall_s);
        fraction = std::min(fraction, 1.0);
        pr.eta_s = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : HUGE_VAL;
        try {
          progress(pr);
        } catch (...) {  // a broken progress printer must not end the optimisation
        }
      }
    }
    return r;
  }

  const Problem& p_;
  const LocalSolver& local_;
  const MbhOptions& o_;
  unsigned index_;
  std::uint64_t seed_;
  Rng rng_;
  std::size_t max_hops_, max_evals_;
  Clock::time_point start_, deadline_;
  std::vector<double> lb_, ub_, sigma_;
  std::vector<MbhLogRow> rows_;
  std::size_t funnels_ = 0, evaluations_ = 0;
  Assessment best_;
  std::vector<double> best_x_;
  bool have_best_ = false;
  MbhStatus status_ = MbhStatus::hop_limit;
};

void validate(const Problem& p, const MbhOptions& o) {
  const std::size_t n = p.dimension();
  const std::vector<double> lb = p.lower(), ub = p.upper();
  if (lb.size() != n || ub.size() != n) throw std::invalid_argument("MBH: bounds do not match the dimension");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(lb[i]) || !std::isfinite(ub[i]) || lb[i] > ub[i])
      throw std::invalid_argument("MBH: variable " + std::to_string(i) + " needs finite bounds lower <= upper");
  if (o.perturb.size() != 1 && o.perturb.size() != n)
    throw std::invalid_argument("MBH: perturb must have 1 or " + std::to_string(n) + " values");
  for (double s : o.perturb)
    if (!(s >= 0.0)) throw std::invalid_argument("MBH: perturb must be >= 0");
  if (o.chains == 0) throw std::invalid_argument("MBH: chains must be >= 1");
  if (o.perturbation == Perturbation::bipolar_pareto && !(o.pareto_alpha > 0.0))
    throw std::invalid_argument("MBH: pareto_alpha must be > 0");
  if (!o.x0.empty() && o.x0.size() != n) throw std::invalid_argument("MBH: x0 has the wrong dimension");
}

}  // namespace

ChainSpread chain_spread(const MbhResult& r) {
  ChainSpread s;
  s.chains = static_cast<unsigned>(r.chains.size());
  double worst = -HUGE_VAL;
  for (const auto& c : r.chains) {
    if (!c.best.feasible) continue;
    if (s.feasible_chains == 0 || c.best.objective < s.best_objective) s.best_objective = c.best.objective, s.best_chain = c.chain;
    if (s.feasible_chains == 0 || c.best.objective > worst) worst = c.best.objective, s.worst_chain = c.chain;
    ++s.feasible_chains;
  }
  if (s.feasible_chains > 0) s.worst_objective = worst;
  if (s.feasible_chains >= 2) s.relative = (worst - s.best_objective) / std::max(std::fabs(s.best_objective), 1e-300);
  return s;
}

unsigned effective_threads(unsigned requested, unsigned chains) {
  const unsigned t = requested ? requested : std::max(1u, std::thread::hardware_concurrency());
  return std::max(1u, std::min(t, chains));
}

MbhResult Mbh::evolve(const Problem& problem) const {
  validate(problem, options_);
  const MbhOptions& o = options_;
  const auto start = Clock::now();
  const auto deadline = std::isfinite(o.max_wall_s)
                            ? start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.max_wall_s))
                            : Clock::time_point::max();

  // Each chain evaluates its own copy of the problem when the problem offers one.
  std::vector<std::unique_ptr<Problem>> copies(o.chains);
  std::vector<std::unique_ptr<Chain>> chains;
  for (unsigned c = 0; c < o.chains; ++c) {
    copies[c] = problem.clone();
    const Problem& p = copies[c] ? *copies[c] : problem;
    chains.push_back(std::make_unique<Chain>(p, local_, o, c, share(o.max_hops, o.chains, c),
                                             share(o.max_evaluations, o.chains, c), start, deadline));
  }

  Shared shared;
  const unsigned threads = effective_threads(o.threads, o.chains);
  std::atomic<unsigned> next{0};
  auto worker = [&] {
    for (unsigned c = next++; c < o.chains; c = next++) chains[c]->run(shared, progress_);
  };
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (unsigned t = 0; t < threads; ++t) {
      // A thread that cannot start (address space, process limits) leaves its chains to the
      // others: the chains are independent, so fewer threads give the same result.
      try {
        pool.emplace_back(worker);
      } catch (const std::system_error&) {
        break;
      }
    }
    if (pool.empty()) worker();
    for (auto& t : pool) t.join();
  }

  // Deterministic merge: chains in index order, the first strictly best wins.
  MbhResult res;
  Assessment best;
  bool have = false;
  bool interrupted = false, timed_out = false, evals_out = false;
  for (unsigned c = 0; c < o.chains; ++c) {
    Chain& ch = *chains[c];
    const MbhChainSummary s = ch.summary();
    res.chains.push_back(s);
    res.hops += s.hops;
    res.funnels += s.funnels;
    res.evaluations += s.evaluations;
    interrupted |= s.status == MbhStatus::interrupted;
    timed_out |= s.status == MbhStatus::time_limit;
    evals_out |= s.status == MbhStatus::evaluation_limit;
    if (!ch.best_x().empty() && (!have || better(ch.best(), best))) {
      best = ch.best();
      res.x = ch.best_x();
      res.objective = ch.best().objective;
      res.violation = ch.best().violation;
      res.feasible = ch.best().feasible;
      res.best_chain = c;
      have = true;
    }
    auto& rows = ch.rows();
    res.log.insert(res.log.end(), std::make_move_iterator(rows.begin()), std::make_move_iterator(rows.end()));
  }
  const bool target = o.target_objective && res.feasible && res.objective <= *o.target_objective;
  res.status = interrupted ? MbhStatus::interrupted
             : target      ? MbhStatus::target_reached
             : timed_out   ? MbhStatus::time_limit
             : evals_out   ? MbhStatus::evaluation_limit
                           : MbhStatus::hop_limit;
  res.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  res.threads = threads;
  return res;
}

}  // namespace trajopt::optimise
