#include "collocation/derivative_check.hpp"

#include <algorithm>
#include <cmath>

namespace trajopt::collocation {

JacobianCheck check_jacobian(const Nlp& nlp, std::vector<double> z, double h) {
  JacobianCheck c;
  const int n = nlp.variables(), m = nlp.constraints();
  std::vector<double> values(static_cast<std::size_t>(nlp.nonzeros()));
  nlp.jacobian_values(z.data(), values.data());
  // column → (row, value) of the pattern
  std::vector<std::vector<std::pair<int, double>>> col(static_cast<std::size_t>(n));
  for (int k = 0; k < nlp.nonzeros(); ++k) col[nlp.jacobian_cols()[k]].push_back({nlp.jacobian_rows()[k], values[k]});
  std::vector<double> gp(static_cast<std::size_t>(m)), gm(gp.size()), exact(gp.size());
  std::vector<char> in(gp.size());
  for (int j = 0; j < n; ++j) {
    const double z0 = z[j];
    z[j] = z0 + h;
    nlp.constraint_values(z.data(), gp.data());
    z[j] = z0 - h;
    nlp.constraint_values(z.data(), gm.data());
    z[j] = z0;
    std::fill(exact.begin(), exact.end(), 0.0);
    std::fill(in.begin(), in.end(), 0);
    double column = 0;
    for (const auto& [r, v] : col[j]) {
      exact[r] += v;
      in[r] = 1;
      column = std::max(column, std::abs(v));
    }
    for (int r = 0; r < m; ++r) {
      const double fd = (gp[r] - gm[r]) / (2 * h);
      const double abs = std::abs(fd - exact[r]);
      if (!in[r]) {
        if (abs > std::max(1e-7, 1e-4 * column)) ++c.outside;
        continue;
      }
      ++c.entries;
      const double rel = abs / std::max(1.0, std::abs(exact[r]));
      c.max_abs_error = std::max(c.max_abs_error, abs);
      if (rel > c.max_rel_error) {
        c.max_rel_error = rel;
        c.worst_row = r;
        c.worst_col = j;
        c.worst_exact = exact[r];
        c.worst_fd = fd;
      }
    }
  }
  return c;
}

}  // namespace trajopt::collocation
