#include "collocation/ipopt_adapter.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>

namespace trajopt::collocation {
namespace {

using Ipopt::Index;
using Ipopt::Number;
constexpr Number ipopt_inf = 1e19;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool finite(const Number* v, Index n) {
  return std::all_of(v, v + n, [](Number x) { return std::isfinite(x); });
}

class Tnlp final : public Ipopt::TNLP {
 public:
  Tnlp(const Nlp& nlp, const std::vector<double>& z0) : z_(z0), nlp_(nlp), z0_(z0) {}
  std::vector<double> z_;
  Number objective_ = 0;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = nlp_.variables();
    m = nlp_.constraints();
    nnz_jac = nlp_.nonzeros();
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    nlp_.bounds(xl, xu, gl, gu);
    const Index n = nlp_.variables();
    for (Index i = 0; i < n; ++i) {
      xl[i] = std::max(xl[i], -ipopt_inf);
      xu[i] = std::min(xu[i], ipopt_inf);
    }
    for (Index j = 0; j < m; ++j) {
      gl[j] = std::max(gl[j], -ipopt_inf);
      gu[j] = std::min(gu[j], ipopt_inf);
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    std::copy(z0_.begin(), z0_.begin() + n, x);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = nlp_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    nlp_.objective_gradient(x, g);
    return finite(g, n);
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    nlp_.constraint_values(x, g);
    return finite(g, m);
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      std::copy(nlp_.jacobian_rows().begin(), nlp_.jacobian_rows().end(), rows);
      std::copy(nlp_.jacobian_cols().begin(), nlp_.jacobian_cols().end(), cols);
      return true;
    }
    nlp_.jacobian_values(x, values);
    return finite(values, nele);
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    z_.assign(x, x + n);
    objective_ = obj;
  }

 private:
  const Nlp& nlp_;
  const std::vector<double>& z0_;
};

}  // namespace

IpoptReport solve_with_ipopt(const Nlp& nlp, const std::vector<double>& z0, const IpoptSettings& s) {
  IpoptReport rep;
  rep.z = z0;
  const double cpu0 = cpu_seconds();
  try {
    Ipopt::SmartPtr<Tnlp> tnlp = new Tnlp(nlp, z0);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto& o = *app->Options();
    o.SetIntegerValue("print_level", s.print_level);
    o.SetStringValue("sb", "yes");
    o.SetNumericValue("tol", s.tolerance);
    o.SetNumericValue("constr_viol_tol", s.constraint_tolerance);
    // "acceptable" (L-BFGS often stalls just short of tol) still means feasible to the tolerance
    o.SetNumericValue("acceptable_constr_viol_tol", s.constraint_tolerance);
    o.SetIntegerValue("max_iter", s.max_iterations);
    o.SetStringValue("linear_solver", s.linear_solver);
    o.SetStringValue("hessian_approximation", s.hessian);
    o.SetStringValue("mu_strategy", "adaptive");
    if (s.check_derivatives) o.SetStringValue("derivative_test", "first-order");
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      rep.status = "ipopt initialisation failed";
      return rep;
    }
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(tnlp);
    rep.success = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
    rep.status = st == Ipopt::Solve_Succeeded              ? "solve_succeeded"
                 : st == Ipopt::Solved_To_Acceptable_Level ? "solved_to_acceptable_level"
                 : st == Ipopt::Infeasible_Problem_Detected ? "infeasible_problem_detected"
                 : st == Ipopt::Maximum_Iterations_Exceeded ? "maximum_iterations_exceeded"
                 : st == Ipopt::Restoration_Failed          ? "restoration_failed"
                 : st == Ipopt::Invalid_Number_Detected     ? "invalid_number_detected"
                                                            : "ipopt status " + std::to_string(static_cast<int>(st));
    if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); Ipopt::IsValid(stats))
      rep.iterations = stats->IterationCount();
    rep.z = tnlp->z_;
    rep.objective = tnlp->objective_;
  } catch (const std::exception& e) {
    rep.success = false;
    rep.status = std::string("ipopt threw: ") + e.what();
  }
  rep.cpu_s = cpu_seconds() - cpu0;
  return rep;
}

}  // namespace trajopt::collocation
