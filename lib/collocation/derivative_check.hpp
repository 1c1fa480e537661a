#pragma once
// The NLP's exact sparse Jacobian against central differences of its constraint values
// (`trajopt run --check-gradients` with optimiser.refine: collocation, and the tests).
#include <vector>

#include "collocation/nlp.hpp"

namespace trajopt::collocation {

struct JacobianCheck {
  double max_abs_error = 0;   // over all entries, structural zeros included
  double max_rel_error = 0;   // |fd − exact| / max(1, |exact|)
  int worst_row = -1, worst_col = -1;
  double worst_exact = 0, worst_fd = 0;
  long long entries = 0;      // pattern entries compared
  long long outside = 0;      // entries outside the pattern whose difference exceeds max(1e-7, 1e-4 |column|)
};

// Step h on the scaled variables (the NLP's are O(1)).
JacobianCheck check_jacobian(const Nlp& nlp, std::vector<double> z, double h = 1e-6);

}  // namespace trajopt::collocation
