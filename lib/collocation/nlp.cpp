#include "collocation/nlp.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace trajopt::collocation {
namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
}

Nlp::Nlp(const Problem& problem, const Solution& guess) : p_(problem), n_(problem.states), nu_(problem.controls) {
  p_.validate();
  const int np = static_cast<int>(p_.phases.size());
  if (static_cast<int>(guess.phases.size()) != np || guess.times.size() != p_.times.size())
    throw std::invalid_argument("collocation guess: wrong number of phases or times");
  // variables
  int v = 0;
  for (int p = 0; p < np; ++p) {
    var_offset_.push_back(v);
    v += p_.phases[p].mesh.points() * (n_ + nu_);
  }
  for (const auto& t : p_.times) time_var_.push_back(t.free ? v++ : -1);
  n_var_ = v;
  var_scale_.assign(static_cast<std::size_t>(n_var_), 1.0);
  for (int p = 0; p < np; ++p)
    for (int j = 0; j < p_.phases[p].mesh.points(); ++j) {
      const int o = point_index(p, j);
      for (int i = 0; i < n_; ++i) var_scale_[o + i] = p_.state_scale[i];
      for (int i = 0; i < nu_; ++i) var_scale_[o + n_ + i] = p_.control_scale[i];
    }
  for (int t : time_var_)
    if (t >= 0) var_scale_[t] = p_.time_scale;
  start_ = scaled(guess);

  // constraint rows and the Jacobian pattern
  int row = 0;
  const int pv = n_ + nu_;
  for (int p = 0; p < np; ++p) {
    const int t0 = time_var_[p], t1 = time_var_[p + 1];
    for (int k = 0; k < p_.phases[p].mesh.intervals(); ++k) {
      const int c0 = point_index(p, 2 * k);  // the three points are contiguous
      for (int r = 0; r < 2 * n_; ++r) {
        for (int c = 0; c < 3 * pv; ++c) {
          jac_rows_.push_back(row + r);
          jac_cols_.push_back(c0 + c);
        }
        for (int t : {t0, t1})
          if (t >= 0) {
            jac_rows_.push_back(row + r);
            jac_cols_.push_back(t);
          }
      }
      row += 2 * n_;
    }
  }
  link_row0_ = row;
  for (int p = 0; p + 1 < np; ++p) {
    const int last = point_index(p, p_.phases[p].mesh.points() - 1), first = point_index(p + 1, 0);
    for (int i = 0; i < n_; ++i) {
      jac_rows_.push_back(row);
      jac_cols_.push_back(first + i);
      jac_rows_.push_back(row);
      jac_cols_.push_back(last + i);
      ++row;
    }
  }
  for (int p = 0; p < np; ++p) {
    const int t0 = time_var_[p], t1 = time_var_[p + 1];
    if (t0 < 0 && t1 < 0) {
      duration_rows_.push_back(-1);
      continue;
    }
    duration_rows_.push_back(row);
    for (int t : {t0, t1})
      if (t >= 0) {
        jac_rows_.push_back(row);
        jac_cols_.push_back(t);
      }
    ++row;
  }
  final_row0_ = row;
  if (p_.final_constraints) {
    const int last = point_index(np - 1, p_.phases.back().mesh.points() - 1);
    for (int r = 0; r < p_.final_constraints->size(); ++r)
      for (int i = 0; i < n_; ++i) {
        jac_rows_.push_back(row + r);
        jac_cols_.push_back(last + i);
      }
    row += p_.final_constraints->size();
  }
  path_row0_ = row;
  for (int p = 0; p < np; ++p) {
    const auto& c = p_.phases[p].path;
    if (!c) continue;
    for (int j = 0; j < p_.phases[p].mesh.points(); ++j)
      for (int r = 0; r < c->size(); ++r, ++row) {
        for (int i = 0; i < pv; ++i) {
          jac_rows_.push_back(row);
          jac_cols_.push_back(point_index(p, j) + i);
        }
        for (int t : {time_var_[p], time_var_[p + 1]})
          if (t >= 0) {
            jac_rows_.push_back(row);
            jac_cols_.push_back(t);
          }
      }
  }
  n_con_ = row;
}

std::vector<double> Nlp::scaled(const Solution& s) const {
  std::vector<double> z(static_cast<std::size_t>(n_var_), 0.0);
  for (std::size_t p = 0; p < p_.phases.size(); ++p) {
    const int pts = p_.phases[p].mesh.points();
    const auto& ph = s.phases[p];
    if (static_cast<int>(ph.x.size()) != pts * n_ || static_cast<int>(ph.u.size()) != pts * nu_)
      throw std::invalid_argument("collocation guess: a phase has the wrong number of points");
    for (int j = 0; j < pts; ++j) {
      const int o = point_index(static_cast<int>(p), j);
      for (int i = 0; i < n_; ++i) z[o + i] = ph.x[j * n_ + i] / var_scale_[o + i];
      for (int i = 0; i < nu_; ++i) z[o + n_ + i] = ph.u[j * nu_ + i] / var_scale_[o + n_ + i];
    }
  }
  for (std::size_t b = 0; b < p_.times.size(); ++b)
    if (time_var_[b] >= 0) z[time_var_[b]] = s.times[b] / p_.time_scale;
  return z;
}

Solution Nlp::solution(const double* z) const {
  Solution s;
  for (std::size_t b = 0; b < p_.times.size(); ++b) s.times.push_back(time_value(z, static_cast<int>(b)));
  for (std::size_t p = 0; p < p_.phases.size(); ++p) {
    const int pts = p_.phases[p].mesh.points();
    PhaseSolution ph;
    ph.x.resize(static_cast<std::size_t>(pts * n_));
    ph.u.resize(static_cast<std::size_t>(pts * nu_));
    for (int j = 0; j < pts; ++j) {
      const int o = point_index(static_cast<int>(p), j);
      for (int i = 0; i < n_; ++i) ph.x[j * n_ + i] = z[o + i] * var_scale_[o + i];
      for (int i = 0; i < nu_; ++i) ph.u[j * nu_ + i] = z[o + n_ + i] * var_scale_[o + n_ + i];
    }
    s.phases.push_back(std::move(ph));
  }
  return s;
}

double Nlp::time_value(const double* z, int b) const {
  return time_var_[b] >= 0 ? z[time_var_[b]] * p_.time_scale : p_.times[b].value;
}

void Nlp::bounds(double* xl, double* xu, double* gl, double* gu) const {
  for (int p = 0; p < static_cast<int>(p_.phases.size()); ++p) {
    const auto& ph = p_.phases[p];
    for (int j = 0; j < ph.mesh.points(); ++j) {
      const int o = point_index(p, j);
      for (int i = 0; i < n_; ++i) {
        xl[o + i] = ph.state_lower[i] / var_scale_[o + i];
        xu[o + i] = ph.state_upper[i] / var_scale_[o + i];
        if (p == 0 && j == 0) xl[o + i] = xu[o + i] = p_.initial_state[i] / var_scale_[o + i];
      }
      for (int i = 0; i < nu_; ++i) {
        const int c = o + n_ + i;
        const bool held = ph.controls_fixed || (!ph.controls_held.empty() && ph.controls_held[i]);
        xl[c] = held ? start_[c] : ph.control_lower[i] / var_scale_[c];
        xu[c] = held ? start_[c] : ph.control_upper[i] / var_scale_[c];
      }
    }
  }
  for (std::size_t b = 0; b < p_.times.size(); ++b)
    if (time_var_[b] >= 0) {
      xl[time_var_[b]] = p_.times[b].lower / p_.time_scale;
      xu[time_var_[b]] = p_.times[b].upper / p_.time_scale;
    }
  std::fill(gl, gl + final_row0_, 0.0);
  std::fill(gu, gu + final_row0_, 0.0);
  for (int r : duration_rows_)
    if (r >= 0) gu[r] = inf;
  if (p_.final_constraints)
    for (int r = 0; r < p_.final_constraints->size(); ++r) {
      gl[final_row0_ + r] = p_.final_constraints->lower(r);
      gu[final_row0_ + r] = p_.final_constraints->upper(r);
    }
  int row = path_row0_;
  for (const auto& ph : p_.phases)
    if (ph.path)
      for (int j = 0; j < ph.mesh.points(); ++j)
        for (int r = 0; r < ph.path->size(); ++r, ++row) {
          gl[row] = ph.path->lower(r);
          gu[row] = ph.path->upper(r);
        }
}

void Nlp::path_values(const double* z, double* g, double* jac) const {
  const int pv = n_ + nu_;
  std::vector<double> x(static_cast<std::size_t>(n_)), u(static_cast<std::size_t>(nu_)), c, cj;
  int row = path_row0_, nz = 0;
  for (int p = 0; p < static_cast<int>(p_.phases.size()); ++p) {
    const auto& ph = p_.phases[p];
    if (!ph.path) continue;
    const int m = ph.path->size();
    c.resize(static_cast<std::size_t>(m));
    cj.resize(static_cast<std::size_t>(m * (pv + 1)));
    const double t0 = time_value(z, p), t1 = time_value(z, p + 1);
    for (int j = 0; j < ph.mesh.points(); ++j) {
      const int o = point_index(p, j);
      for (int i = 0; i < n_; ++i) x[i] = z[o + i] * var_scale_[o + i];
      for (int i = 0; i < nu_; ++i) u[i] = z[o + n_ + i] * var_scale_[o + n_ + i];
      const double tau = ph.mesh.point_tau(j);
      ph.path->evaluate(t0 + tau * (t1 - t0), x.data(), u.data(), c.data(), jac ? cj.data() : nullptr);
      for (int r = 0; r < m; ++r, ++row) {
        if (g) g[row] = c[r];
        if (!jac) continue;
        const double* d = &cj[r * (pv + 1)];
        for (int i = 0; i < pv; ++i) jac[nz++] = d[i] * var_scale_[o + i];
        // t = t_start + τ (t_end − t_start)
        if (time_var_[p] >= 0) jac[nz++] = d[pv] * (1 - tau) * p_.time_scale;
        if (time_var_[p + 1] >= 0) jac[nz++] = d[pv] * tau * p_.time_scale;
      }
    }
  }
}

double Nlp::objective(const double* z) const {
  const int last = point_index(static_cast<int>(p_.phases.size()) - 1, p_.phases.back().mesh.points() - 1);
  double f = 0;
  for (int i = 0; i < n_; ++i) f += p_.objective_weights[i] * z[last + i] * var_scale_[last + i];
  return f + p_.objective_time_weight * time_value(z, static_cast<int>(p_.times.size()) - 1);
}

void Nlp::objective_gradient(const double* z, double* grad) const {
  (void)z;
  std::fill(grad, grad + n_var_, 0.0);
  const int last = point_index(static_cast<int>(p_.phases.size()) - 1, p_.phases.back().mesh.points() - 1);
  for (int i = 0; i < n_; ++i) grad[last + i] = p_.objective_weights[i] * var_scale_[last + i];
  if (const int t = time_var_.back(); t >= 0) grad[t] += p_.objective_time_weight * p_.time_scale;
}

void Nlp::evaluate_phase_points(const double* z, int p, bool with_jacobian, std::vector<PointEvaluation>& out,
                                std::vector<double>& x, std::vector<double>& u) const {
  const auto& ph = p_.phases[p];
  const int pts = ph.mesh.points();
  const double t0 = time_value(z, p), t1 = time_value(z, p + 1);
  out.resize(static_cast<std::size_t>(pts));
  x.resize(static_cast<std::size_t>(pts * n_));
  u.resize(static_cast<std::size_t>(pts * nu_));
  for (int j = 0; j < pts; ++j) {
    const int o = point_index(p, j);
    for (int i = 0; i < n_; ++i) x[j * n_ + i] = z[o + i] * var_scale_[o + i];
    for (int i = 0; i < nu_; ++i) u[j * nu_ + i] = z[o + n_ + i] * var_scale_[o + n_ + i];
    auto& e = out[j];
    e.f.resize(static_cast<std::size_t>(n_));
    if (with_jacobian) e.jac.resize(static_cast<std::size_t>(n_ * (n_ + nu_ + 1)));
    const double t = t0 + ph.mesh.point_tau(j) * (t1 - t0);
    ph.dynamics->evaluate(t, &x[j * n_], &u[j * nu_], e.f.data(), with_jacobian ? e.jac.data() : nullptr);
  }
}

void Nlp::constraint_values(const double* z, double* g) const {
  std::vector<PointEvaluation> ev;
  std::vector<double> x, u;
  int row = 0;
  for (int p = 0; p < static_cast<int>(p_.phases.size()); ++p) {
    evaluate_phase_points(z, p, false, ev, x, u);
    const auto& mesh = p_.phases[p].mesh;
    const double duration = time_value(z, p + 1) - time_value(z, p);
    for (int k = 0; k < mesh.intervals(); ++k) {
      const double h = (mesh.tau[k + 1] - mesh.tau[k]) * duration;
      interval_defects(n_, h, &x[2 * k * n_], &x[(2 * k + 1) * n_], &x[(2 * k + 2) * n_], ev[2 * k].f.data(),
                       ev[2 * k + 1].f.data(), ev[2 * k + 2].f.data(), g + row);
      for (int i = 0; i < n_; ++i) {
        g[row + i] /= p_.state_scale[i];
        g[row + n_ + i] /= p_.state_scale[i];
      }
      row += 2 * n_;
    }
  }
  for (int p = 0; p + 1 < static_cast<int>(p_.phases.size()); ++p) {
    const int last = point_index(p, p_.phases[p].mesh.points() - 1), first = point_index(p + 1, 0);
    for (int i = 0; i < n_; ++i)
      g[row++] = (z[first + i] * var_scale_[first + i] - z[last + i] * var_scale_[last + i] - p_.jumps[p][i]) /
                 p_.state_scale[i];
  }
  for (int p = 0; p < static_cast<int>(p_.phases.size()); ++p)
    if (duration_rows_[p] >= 0) g[row++] = (time_value(z, p + 1) - time_value(z, p)) / p_.time_scale;
  if (p_.final_constraints) {
    const int last = point_index(static_cast<int>(p_.phases.size()) - 1, p_.phases.back().mesh.points() - 1);
    std::vector<double> xf(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) xf[i] = z[last + i] * var_scale_[last + i];
    p_.final_constraints->evaluate(xf.data(), g + row, nullptr);
  }
  path_values(z, g, nullptr);
}

void Nlp::jacobian_values(const double* z, double* values) const {
  std::vector<PointEvaluation> ev;
  std::vector<double> x, u;
  const int pv = n_ + nu_, cols = 3 * pv + 2;
  std::vector<double> block(static_cast<std::size_t>(2 * n_ * cols));
  int nz = 0;
  for (int p = 0; p < static_cast<int>(p_.phases.size()); ++p) {
    evaluate_phase_points(z, p, true, ev, x, u);
    const auto& mesh = p_.phases[p].mesh;
    const double duration = time_value(z, p + 1) - time_value(z, p);
    const int t0 = time_var_[p], t1 = time_var_[p + 1];
    for (int k = 0; k < mesh.intervals(); ++k) {
      interval_jacobian(n_, nu_, mesh.tau[k], mesh.tau[k + 1], duration, ev[2 * k], ev[2 * k + 1], ev[2 * k + 2],
                        block.data());
      const int c0 = point_index(p, 2 * k);
      for (int r = 0; r < 2 * n_; ++r) {
        const double rs = p_.state_scale[r % n_];
        const double* b = &block[r * cols];
        for (int c = 0; c < 3 * pv; ++c) values[nz++] = b[c] * var_scale_[c0 + c] / rs;
        if (t0 >= 0) values[nz++] = b[3 * pv] * p_.time_scale / rs;
        if (t1 >= 0) values[nz++] = b[3 * pv + 1] * p_.time_scale / rs;
      }
    }
  }
  for (int p = 0; p + 1 < static_cast<int>(p_.phases.size()); ++p) {
    const int last = point_index(p, p_.phases[p].mesh.points() - 1), first = point_index(p + 1, 0);
    for (int i = 0; i < n_; ++i) {
      values[nz++] = var_scale_[first + i] / p_.state_scale[i];
      values[nz++] = -var_scale_[last + i] / p_.state_scale[i];
    }
  }
  for (int p = 0; p < static_cast<int>(p_.phases.size()); ++p) {
    if (duration_rows_[p] < 0) continue;
    if (time_var_[p] >= 0) values[nz++] = -1.0;
    if (time_var_[p + 1] >= 0) values[nz++] = 1.0;
  }
  if (p_.final_constraints) {
    const int last = point_index(static_cast<int>(p_.phases.size()) - 1, p_.phases.back().mesh.points() - 1);
    const int m = p_.final_constraints->size();
    std::vector<double> xf(static_cast<std::size_t>(n_)), g(static_cast<std::size_t>(m)),
        jac(static_cast<std::size_t>(m * n_));
    for (int i = 0; i < n_; ++i) xf[i] = z[last + i] * var_scale_[last + i];
    p_.final_constraints->evaluate(xf.data(), g.data(), jac.data());
    for (int r = 0; r < m; ++r)
      for (int i = 0; i < n_; ++i) values[nz++] = jac[r * n_ + i] * var_scale_[last + i];
  }
  path_values(z, nullptr, values + nz);
}

}  // namespace trajopt::collocation
