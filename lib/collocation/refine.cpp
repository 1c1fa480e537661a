#include "collocation/refine.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "collocation/hermite_simpson.hpp"
#include "collocation/nlp.hpp"

namespace trajopt::collocation {
namespace {

std::vector<double> state_weights(int n, const PhaseSolution& ph) {
  std::vector<double> w(static_cast<std::size_t>(n), 0.0);
  for (std::size_t j = 0; j < ph.x.size(); ++j) w[j % n] = std::max(w[j % n], std::abs(ph.x[j]));
  return w;
}

// f at every node of a phase.
std::vector<double> node_slopes(const Problem& p, const Solution& s, std::size_t phase) {
  const auto& ph = p.phases[phase];
  const int n = p.states, nu = p.controls;
  const double t0 = s.times[phase], t1 = s.times[phase + 1];
  std::vector<double> f(static_cast<std::size_t>((ph.mesh.intervals() + 1) * n));
  for (int k = 0; k <= ph.mesh.intervals(); ++k)
    ph.dynamics->evaluate(t0 + ph.mesh.tau[k] * (t1 - t0), &s.phases[phase].x[2 * k * n],
                          &s.phases[phase].u[2 * k * nu], &f[k * n], nullptr);
  return f;
}

}  // namespace

std::vector<std::vector<double>> mesh_errors(const Problem& p, const Solution& s) {
  std::vector<std::vector<double>> out;
  const int n = p.states, nu = p.controls;
  for (std::size_t q = 0; q < p.phases.size(); ++q) {
    const auto& ph = p.phases[q];
    const auto& x = s.phases[q].x;
    const auto& u = s.phases[q].u;
    const auto w = state_weights(n, s.phases[q]);
    const auto f = node_slopes(p, s, q);
    const double t0 = s.times[q], d = s.times[q + 1] - s.times[q];
    std::vector<double> e;
    for (int k = 0; k < ph.mesh.intervals(); ++k) {
      const double h = (ph.mesh.tau[k + 1] - ph.mesh.tau[k]) * d;
      e.push_back(interval_error(*ph.dynamics, t0 + ph.mesh.tau[k] * d, h, &x[2 * k * n], &u[2 * k * nu],
                                 &x[(2 * k + 1) * n], &u[(2 * k + 1) * nu], &x[(2 * k + 2) * n],
                                 &u[(2 * k + 2) * nu], &f[k * n], &f[(k + 1) * n], w));
    }
    out.push_back(std::move(e));
  }
  return out;
}

Solution resample(const Problem& from, const Solution& s, const Problem& to) {
  Solution r;
  r.times = s.times;
  const int n = from.states, nu = from.controls;
  for (std::size_t q = 0; q < from.phases.size(); ++q) {
    const auto& m0 = from.phases[q].mesh;
    const auto& m1 = to.phases[q].mesh;
    const auto f = node_slopes(from, s, q);
    const auto& x = s.phases[q].x;
    const auto& u = s.phases[q].u;
    const double d = s.times[q + 1] - s.times[q];
    PhaseSolution ph;
    ph.x.resize(static_cast<std::size_t>(m1.points() * n));
    ph.u.resize(static_cast<std::size_t>(m1.points() * nu));
    std::vector<double> xdot(static_cast<std::size_t>(n));
    for (int j = 0; j < m1.points(); ++j) {
      const double tau = m1.point_tau(j);
      const int k = m0.interval_of(tau);
      const double a = m0.tau[k], b = m0.tau[k + 1];
      const double sl = std::clamp((tau - a) / (b - a), 0.0, 1.0);
      hermite_state(n, sl, (b - a) * d, &x[2 * k * n], &f[k * n], &x[(2 * k + 2) * n], &f[(k + 1) * n],
                    &ph.x[j * n], xdot.data());
      quadratic_control(nu, sl, &u[2 * k * nu], &u[(2 * k + 1) * nu], &u[(2 * k + 2) * nu], &ph.u[j * nu]);
    }
    r.phases.push_back(std::move(ph));
  }
  return r;
}

RefineResult refine(Problem problem, Solution guess, const RefineSettings& settings) {
  RefineResult res;
  double previous = 0;
  for (int it = 1; it <= settings.max_mesh_iterations; ++it) {
    const Nlp nlp(problem, guess);
    const IpoptReport rep = solve_with_ipopt(nlp, nlp.start(), settings.ipopt);
    MeshIteration log;
    log.iteration = it;
    for (const auto& ph : problem.phases) {
      log.phase_intervals.push_back(ph.mesh.intervals());
      log.intervals += ph.mesh.intervals();
    }
    log.variables = nlp.variables();
    log.constraints = nlp.constraints();
    log.nonzeros = nlp.nonzeros();
    log.objective = nlp.objective(rep.z.data());
    log.objective_change = it == 1 ? 0.0 : log.objective - previous;
    log.ipopt_iterations = rep.iterations;
    log.cpu_s = rep.cpu_s;
    log.status = rep.status;
    res.solution = nlp.solution(rep.z.data());
    const auto errors = mesh_errors(problem, res.solution);
    for (const auto& e : errors)
      for (double v : e) log.max_error = std::max(log.max_error, v);
    res.log.push_back(log);
    res.problem = problem;
    if (!rep.success) {
      res.message = fmt::format("mesh iteration {}: Ipopt did not converge ({})", it, rep.status);
      return res;
    }
    const bool errors_ok = log.max_error < settings.error_tolerance;
    const bool objective_ok = it > 1 && std::abs(log.objective_change) < settings.objective_tolerance;
    if (errors_ok && objective_ok) {
      res.success = true;
      return res;
    }
    previous = log.objective;
    // Split: every interval above half the tolerance (aiming below it: the errors of the
    // intervals left alone move a little with the solution); with all below the tolerance (the
    // objective still moving), the worst fifth of each phase in two.
    constexpr double split_below = 0.5;
    Problem next = problem;
    bool any = false;
    for (std::size_t q = 0; q < problem.phases.size(); ++q) {
      const auto& e = errors[q];
      std::vector<int> pieces(e.size(), 1);
      std::vector<double> sorted = e;
      std::sort(sorted.begin(), sorted.end(), std::greater<>());
      const double worst_fifth = sorted[std::min(sorted.size() - 1, sorted.size() / 5)];
      for (std::size_t k = 0; k < e.size(); ++k) {
        if (e[k] > split_below * settings.error_tolerance)
          pieces[k] = std::clamp(static_cast<int>(std::ceil(std::pow(e[k] / (split_below * settings.error_tolerance), 0.25))), 2, 4);
        else if (errors_ok && e[k] >= worst_fifth && e[k] > 0)
          pieces[k] = 2;
      }
      Mesh m = problem.phases[q].mesh.split(pieces);
      if (m.intervals() > settings.max_intervals_per_phase) {
        res.message = fmt::format("phase '{}' would need more than {} intervals", problem.phases[q].name,
                                  settings.max_intervals_per_phase);
        return res;
      }
      any = any || m.intervals() != problem.phases[q].mesh.intervals();
      next.phases[q].mesh = std::move(m);
    }
    if (!any) {
      res.message = "no interval left to split";
      return res;
    }
    guess = resample(problem, res.solution, next);
    problem = std::move(next);
  }
  res.message = fmt::format("not converged in {} mesh iterations", settings.max_mesh_iterations);
  return res;
}

}  // namespace trajopt::collocation
