#include "optimise/ipopt_solver.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <mutex>

namespace trajopt::optimise {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt's infinity (option nlp_upper_bound_inf defaults to 1e19).
constexpr Number kIpoptInf = 1e19;

std::mutex& ipopt_mutex() {
  static std::mutex m;
  return m;
}

// A journal that appends to a string instead of writing to the terminal.
class StringJournal final : public Ipopt::Journal {
 public:
  StringJournal(std::string* out, Ipopt::EJournalLevel level) : Journal("trajopt-log", level), out_(out) {}

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override { out_->append(str); }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* fmt, va_list ap) override {
    char buf[1024];
    va_list copy;
    va_copy(copy, ap);
    const int len = std::vsnprintf(buf, sizeof buf, fmt, copy);
    va_end(copy);
    if (len < 0) return;
    if (static_cast<std::size_t>(len) < sizeof buf) {
      out_->append(buf, static_cast<std::size_t>(len));
    } else {
      std::string big(static_cast<std::size_t>(len) + 1, '\0');
      std::vsnprintf(big.data(), big.size(), fmt, ap);
      big.resize(static_cast<std::size_t>(len));
      out_->append(big);
    }
  }
  void FlushBufferImpl() override {}

 private:
  std::string* out_;
};

class Adapter final : public Ipopt::TNLP {
 public:
  Adapter(detail::TrackedProblem& t, std::vector<double> u0) : t_(t), u0_(std::move(u0)), u_final_(u0_) {}

  LocalStatus stop_reason = LocalStatus::success;
  bool finalized = false;
  Ipopt::SolverReturn solver_return = Ipopt::INTERNAL_ERROR;
  const std::vector<double>& u_final() const { return u_final_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(t_.scaling().size());
    m = static_cast<Index>(t_.problem().n_constraints());
    nnz_jac_g = n * m;  // dense
    nnz_h_lag = 0;      // limited-memory Hessian: no exact Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      x_l[i] = std::max(t_.scaling().u_lower(k), -kIpoptInf);
      x_u[i] = std::min(t_.scaling().u_upper(k), kIpoptInf);
    }
    const auto n_eq = static_cast<Index>(t_.problem().n_eq());
    for (Index j = 0; j < m; ++j) {
      g_l[j] = j < n_eq ? 0.0 : -kIpoptInf;  // h(x) = 0, g(x) <= 0
      g_u[j] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    std::copy(u0_.begin(), u0_.begin() + n, x);
    return true;
  }

  // Returning false from an evaluation makes Ipopt cut its step back, which is the right
  // response to a failed propagation; but a limit hit must stop the run, via the callback.
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    if (!go_on()) return false;
    const Evaluation& e = t_.at(x);
    obj = e.objective;
    return e.ok;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    if (!go_on()) return false;
    const Gradient& g = t_.gradient_at(x);
    std::copy(g.objective.begin(), g.objective.begin() + n, grad);
    return t_.at(x).ok;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    if (!go_on()) return false;
    const Evaluation& e = t_.at(x);
    std::copy(e.eq.begin(), e.eq.end(), g);
    std::copy(e.ineq.begin(), e.ineq.end(), g + e.eq.size());
    (void)m;
    return e.ok;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index r = 0; r < m; ++r)
        for (Index c = 0; c < n; ++c, ++k) {
          rows[k] = r;
          cols[k] = c;
        }
      return true;
    }
    if (!go_on()) return false;
    const Gradient& g = t_.gradient_at(x);
    std::copy(g.jacobian.begin(), g.jacobian.end(), values);
    return t_.at(x).ok;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return go_on();
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    finalized = true;
    solver_return = status;
    if (x) u_final_.assign(x, x + n);
  }

 private:
  bool go_on() {
    const LocalStatus s = t_.limit();
    if (s != LocalStatus::success) {
      stop_reason = s;
      return false;
    }
    return true;
  }

  detail::TrackedProblem& t_;
  std::vector<double> u0_, u_final_;
};

const char* return_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown Ipopt return status";
}

}  // namespace

LocalResult IpoptSolver::solve(const Problem& problem, std::vector<double> x0, const SolveControl& control) const {
  detail::TrackedProblem tracked(problem, options_, control);
  const std::size_t n = problem.dimension();
  if (x0.size() != n) {
    LocalResult r;
    r.x = std::move(x0);
    r.message = "x0 has the wrong dimension";
    return r;
  }
  std::vector<double> u0(n);
  {
    const std::vector<double> lb = problem.lower(), ub = problem.upper();
    for (std::size_t i = 0; i < n; ++i) x0[i] = std::clamp(x0[i], lb[i], ub[i]);
  }
  tracked.scaling().to_u(x0.data(), u0.data());

  std::string log;
  LocalStatus status = LocalStatus::failure;
  std::string message;
  Ipopt::SmartPtr<Adapter> nlp = new Adapter(tracked, u0);
  try {
    std::lock_guard<std::mutex> lock(ipopt_mutex());
    // No console journal: nothing reaches the terminal.
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
    const auto level = static_cast<Ipopt::EJournalLevel>(std::clamp(options_.log_level, 0, 12));
    Ipopt::SmartPtr<Ipopt::Journal> journal = new StringJournal(&log, level);
    journal->SetAllPrintLevels(level);
    app->Jnlst()->AddJournal(journal);
    auto opts = app->Options();
    opts->SetStringValue("hessian_approximation", "limited-memory");
    opts->SetStringValue("sb", "yes");  // no banner
    opts->SetIntegerValue("print_level", 0);
    opts->SetNumericValue("tol", options_.optimality_tolerance);
    opts->SetNumericValue("constr_viol_tol", options_.constraint_tolerance);
    opts->SetIntegerValue("max_iter", options_.max_iterations);
    opts->SetStringValue("honor_original_bounds", "yes");
    // An empty parameter-file name: never read an ipopt.opt lying in the working directory.
    Ipopt::ApplicationReturnStatus st = app->Initialize(std::string());
    if (st != Ipopt::Solve_Succeeded) {
      message = std::string("Ipopt initialisation failed: ") + return_name(st);
    } else {
      st = app->OptimizeTNLP(nlp);
      message = return_name(st);
      switch (st) {
        case Ipopt::Solve_Succeeded:
        case Ipopt::Solved_To_Acceptable_Level:
        case Ipopt::Feasible_Point_Found: status = LocalStatus::success; break;
        case Ipopt::Maximum_Iterations_Exceeded: status = LocalStatus::iteration_limit; break;
        case Ipopt::Maximum_CpuTime_Exceeded: status = LocalStatus::time_limit; break;
        case Ipopt::User_Requested_Stop:
          status = nlp->stop_reason != LocalStatus::success ? nlp->stop_reason : LocalStatus::interrupted;
          break;
        default: status = LocalStatus::failure; break;
      }
      // Limits hit inside an evaluation surface as assorted failures; name the real cause.
      if (nlp->stop_reason != LocalStatus::success) status = nlp->stop_reason;
    }
  } catch (const std::exception& e) {
    status = LocalStatus::failure;
    message = std::string("Ipopt threw: ") + e.what();
  } catch (...) {
    status = LocalStatus::failure;
    message = "Ipopt threw a non-standard exception";
  }
  LocalResult r = tracked.finish(nlp->u_final(), status, message);
  r.log = std::move(log);
  return r;
}

}  // namespace trajopt::optimise
