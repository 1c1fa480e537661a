#pragma once
// Taylor coefficients over a recorded tape (tape.hpp), order by order (Jorba & Zou 2005;
// seed-002 digest §3.9, seed-000 digest §7). Notation a[k] = a^(k)(t0)/k!.
//
// The tape's inputs are t, x_0, …, x_{N−1}; its first N outputs are dx/dt, the remaining ones
// are "observed" functions (switching functions g_i, or anything a test wants to expand).
// expand(t0, x0) sets t = (t0, 1, 0, …), x_i[0] = x0_i, and for k = 0, 1, …, K−1 evaluates every
// node at order k, then closes the ODE: x_i[k+1] = (dx_i/dt)[k] / (k+1). With N = 0 the tape is
// simply a function of t and expand() yields its Taylor series about t0.
//
// Nodes that do not reach an output are not evaluated (dead-code elimination).
// Storage: one contiguous array [nodes × (K+1)], node-major, allocated by set_order() and reused
// by every expand() — no allocation per step.
//
// Failure instead of silent NaN: a recurrence whose divisor is an exact zero at the expansion
// point (x/0, √0 — e.g. |V_G| = √(V_G·V_G) on the pad —, a zero base under a real power, log 0,
// asin/acos at ±1, atan2(0, 0)) has no Taylor series there, or not one the order-by-order
// recurrence can produce. expand() stops and reports which node and why (TaylorStatus); the
// stepper turns that into StepStatus::non_finite. The system designer avoids such expansion
// points (e.g. start from rest with the drag term written so that it does not need |V_G| at
// V_G = 0, or step from a point slightly after t = 0).
#include <cstdint>
#include <string_view>
#include <vector>

#include "integrators/taylor/tape.hpp"

namespace trajopt::taylor {

enum class TaylorStatus {
  ok,
  zero_divisor,   // x / y or c / y with y = 0, or atan2(0, 0)
  zero_sqrt,      // √a with a = 0 (also asin/acos at ±1)
  zero_pow_base,  // a^α, α not a small integer, with a = 0
  domain,         // √ of a negative number, log of a non-positive one, |asin/acos argument| > 1
  non_finite,     // a value or a state coefficient is NaN/Inf
};

std::string_view to_string(TaylorStatus s);

class TaylorTape {
 public:
  TaylorTape() = default;
  // `tape` must have 1 + num_states inputs (t, x…) and at least num_states outputs.
  TaylorTape(Tape tape, int num_states, int order);

  void set_order(int order);  // K ≥ 1; (re)allocates the coefficient array
  int order() const { return order_; }
  int num_states() const { return num_states_; }
  int num_observed() const { return static_cast<int>(tape_.outputs().size()) - num_states_; }
  const Tape& tape() const { return tape_; }
  // Operation nodes evaluated per order (those that reach an output; dead code is skipped).
  std::size_t num_live_operations() const { return program_.size(); }

  // Coefficients of every state to order K and of every other node to order K − 1 (K too when
  // all_nodes_to_order_K; or call complete() later). x0 may be null when num_states() == 0.
  TaylorStatus expand(double t0, const double* x0, bool all_nodes_to_order_K = false);
  // Evaluates all nodes at order K (observed functions then have degree-K polynomials).
  TaylorStatus complete();
  bool complete_to_order_K() const { return complete_; }

  double expansion_time() const { return t0_; }
  const double* node_series(std::int32_t node) const { return coef_.data() + static_cast<std::size_t>(node) * stride_; }
  const double* state_series(int i) const { return node_series(tape_.inputs()[static_cast<std::size_t>(1 + i)]); }
  const double* derivative_series(int i) const { return node_series(tape_.outputs()[static_cast<std::size_t>(i)]); }
  const double* observed_series(int j) const {
    return node_series(tape_.outputs()[static_cast<std::size_t>(num_states_ + j)]);
  }
  // The node that made the last expand() fail (−1 if none).
  std::int32_t failed_node() const { return failed_node_; }

  // Σ_k c[k] dt^k by Horner.
  static double horner(const double* c, int degree, double dt) {
    double s = c[degree];
    for (int k = degree - 1; k >= 0; --k) s = s * dt + c[k];
    return s;
  }

 private:
  TaylorStatus pass(int k);  // every operation node at order k
  TaylorStatus fail(TaylorStatus s, std::int32_t node) {
    failed_node_ = node;
    return s;
  }

  Tape tape_;
  int num_states_ = 0;
  int order_ = 0;
  std::size_t stride_ = 1;
  std::vector<double> coef_;
  std::vector<std::int32_t> program_;  // operation nodes in tape order
  double t0_ = 0.0;
  bool complete_ = false;
  std::int32_t failed_node_ = -1;
};

}  // namespace trajopt::taylor
