#pragma once
// Taylor coefficients over a recorded tape (tape.hpp), order by order (Jorba & Zou 2005;
// docs/model.md §14). Notation a[k] = a^(k)(t0)/k!.
//
// The tape's inputs are t, x_0, …, x_{N−1}; its first N outputs are dx/dt, the remaining ones
// are "observed" functions (switching functions g_i, or anything a test wants to expand).
// expand(t0, x0) sets t = (t0, 1, 0, …), x_i[0] = x0_i, and for k = 0, 1, …, K−1 evaluates every
// node at order k, then closes the ODE: x_i[k+1] = (dx_i/dt)[k] / (k+1). With N = 0 the tape is
// simply a function of t and expand() yields its Taylor series about t0.
//
// Nodes that do not reach an output are not evaluated (dead-code elimination).
// Polynomial degrees: every node gets a bound d on its degree as a polynomial in τ = t − t0
// (constants 0, t 1, a state whose derivative has degree d: d + 1 — found by a fixed point over
// the states; sums max, products sums, quotients by a degree-0 series keep the numerator's;
// anything else of a non-constant argument is unbounded). Coefficients above d are exact zeros
// (every term of their recurrence has a zero factor), so they are not computed, and the
// convolutions skip the terms that are zero by degree: m/c with a linearly falling mass, the
// spline thrust (a cubic in t), a steering angle linear in t cost O(1) per order, not O(k). Only
// exact zero terms are dropped, so the coefficients are those of the full recurrences up to the
// rounding of the sums (whose lanes, kSumLanes, are formed over the remaining terms).
// Fusion: a unary operation with a constant (c·x, x + c, c − x, x/c, −x) whose argument has no
// other use and is itself a sum, difference, product, square or such a unary operation is
// applied to the argument's value before it is stored (Horner's a·p + c, chains like
// (x − c₁)·c₂·c₃): the same arithmetic in the same order, one node fewer per order. The fused
// arguments' coefficients are then not stored (node_series() is meaningful for the inputs, the
// outputs and every node that is not such a fused argument).
// Storage: one contiguous array [nodes × (K+1)], node-major, allocated by set_order() and reused
// by every expand() — no allocation per step.
//
// Start from rest — a square root of a series with an even-order zero (one-sided series):
// at V_G = 0 exactly (on the pad), f = |V_G|² = V_G·V_G has f[0] = f[1] = 0 and f[2] = |V_G'|²
// > 0. In general, if f = τ^{2m} u with u(0) = f[2m] > 0, then for τ ≥ 0 (a forward step)
// √f = τ^m √u: s[k] = 0 for k < m, s[m] = √f[2m], and for k > m
//   s[k] = (f[k+m] − Σ_{j=m+1..k−1} s[j] s[k+m−j]) / (2 s[m])        (√u's recurrence, shifted)
// — the exact series of the solution for τ ≥ 0, which is what a forward step needs. s[k] needs
// f[k+m], i.e. m orders *ahead* of the order-by-order pass. expand() therefore iterates whole
// sweeps (a fixed point): at pass k a "lagged" sqrt reads f[k+m] as left by the previous sweep
// (0 in the first), m is read off f after the first sweep (f[0..2m−1] are exact zeros because
// the factors' leading coefficients are), and sweeps repeat — each restarting at the lowest
// order that can change — until the state coefficients are bitwise unchanged. This converges
// when the equations use √f only in products with factors that vanish to order m (drag
// −½ρC_D S|V_G|V_G: every term carries a factor V_G = τ^m·(…)), so that state order k+1 never
// needs s[k]: each sweep then makes ≥ 2 more orders exact (about K/2 + 1 sweeps, once per
// propagation; last_sweeps() says how many). If f's first non-zero coefficient has an odd
// order (√τ: no power series), f[2m] < 0, or the sweeps do not settle within K + 2, the
// expansion fails with zero_sqrt as before. Orders k > K − m of a lagged √ (which need f beyond
// order K) are left 0: the states never need them; observed functions that contain the √
// itself are exact only to degree K − m (the ascent's switching functions do not contain it).
// Quotients 0/0 of matching orders are not treated (no model needs them: validate() forbids
// steering along V_G from V_G = 0; Mach = |V_G|/a divides by a > 0).
//
// Failure instead of silent NaN: a recurrence whose divisor is an exact zero at the expansion
// point (x/0, √ of an odd-order zero, a zero base under a real power, log 0, asin/acos at ±1,
// atan2(0, 0)) has no Taylor series there, or not one the order-by-order recurrence can
// produce. expand() stops and reports which node and why (TaylorStatus); the stepper turns
// that into StepStatus::non_finite (or its documented RK4 fallback).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "integrators/taylor/tape.hpp"

namespace trajopt::taylor {

// Sums of the recurrences (convolutions Σ a[j]·b[k−j] and the like) are formed in this many
// interleaved lanes, added pairwise at the end (taylor_tape.cpp, lane_sum) — by the interpreter
// and by the compiled kernels alike, so both give the same coefficients bit for bit. Lanes break
// the chain of dependent additions (the choice of 4: docs/performance.md §8).
inline constexpr int kSumLanes = 4;
// Divisions: the quotient, reciprocal and square-root recurrences divide every order by the
// same order-0 coefficient; they multiply by its reciprocal instead (1/b₀, −1/a₀, ½/s₀ — in the
// kernels computed once per expansion, off the chain of dependent operations that runs from one
// order to the next; docs/performance.md §8).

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
  // Copies re-resolve their coefficient pointers; moves keep the (moved) storage and pointers.
  TaylorTape(const TaylorTape& o);
  TaylorTape& operator=(const TaylorTape& o);
  TaylorTape(TaylorTape&&) noexcept = default;
  TaylorTape& operator=(TaylorTape&&) noexcept = default;
  ~TaylorTape() = default;

  void set_order(int order);  // K ≥ 1; (re)allocates the coefficient array
  // Gives every node the constant c[i] (a replay's replay_constants(), tape.hpp): the tape of a
  // model that differs only in folded constants, without rebuilding the program (no allocation).
  void update_constants(const std::vector<double>& c);
  int order() const { return order_; }
  int num_states() const { return num_states_; }
  int num_observed() const { return static_cast<int>(tape_.outputs().size()) - num_states_; }
  const Tape& tape() const { return tape_; }
  // Operation nodes evaluated per order (those that reach an output; dead code is skipped).
  std::size_t num_live_operations() const { return program_.size(); }
  // Instructions dispatched per order (the live operations less those fused into others).
  std::size_t num_instructions() const { return fused_.size(); }
  // The bound on the degree of `node` as a polynomial in τ (header comment); unbounded() if none.
  int degree(std::int32_t node) const { return deg_[static_cast<std::size_t>(node)]; }
  static constexpr int unbounded() { return 1 << 29; }

  // Coefficients of every state to order K and of every other node to order K − 1 (K too when
  // all_nodes_to_order_K; or call complete() later). x0 may be null when num_states() == 0.
  TaylorStatus expand(double t0, const double* x0, bool all_nodes_to_order_K = false);
  // Evaluates all nodes at order K (observed functions then have degree-K polynomials).
  TaylorStatus complete();

  // Orders 0..L (L ≤ K) of every node once more, in long double (64-bit significand on x86),
  // at (t0, x0) — x0 may carry bits below a double's (a compensated state). The stepper uses
  // them for the lowest orders of its polynomial when the tolerance is near double round-off:
  // there the rounding of the lowest coefficients (the acceleration and its derivatives), which
  // repeats from step to step on a periodic orbit, is what limits the accuracy
  // (tests/verification_tsi, Kepler order 25).
  // Fails (non-ok, nothing else changed) where the double expansion needed a one-sided √.
  TaylorStatus expand_extended(int L, long double t0, const long double* x0);
  const long double* extended_state_series(int i) const {
    return ext_coef_.data() + static_cast<std::size_t>(tape_.inputs()[static_cast<std::size_t>(1 + i)]) * static_cast<std::size_t>(ext_order_ + 1);
  }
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
  // Sweeps of the last expand(): 1 normally, more when a one-sided √ was found (see above), and
  // the work of the extra (partial) sweeps in whole-expansion equivalents, rounded up.
  int last_sweeps() const { return sweeps_; }
  int last_extra_expansions() const { return (extra_passes_ + order_ - 1) / order_; }
  // Number of square roots expanded one-sidedly in the last expand() (0 normally).
  int num_lagged() const { return static_cast<int>(lagged_.size()); }
  // false: every exact zero under a square root fails with zero_sqrt (no one-sided series).
  void set_one_sided_sqrt(bool on) { one_sided_sqrt_ = on; }

  // Compiled kernels (compiled_kernel.hpp): on, expand() runs this tape's program compiled for
  // its order — the same coefficients bit for bit — loading it on first use, and falls back to
  // the interpreter where the kernel declines (special cases at order 0) or cannot be had
  // (kernel_error() says why; then the interpreter is used from there on).
  void set_compiled(bool on) { compiled_ = on; }
  bool kernel_loaded() const { return kernel_ != nullptr && kernel_order_ == order_; }
  const std::string& kernel_error() const { return kernel_error_; }
  // The C++ source of this tape's kernel at its order (structure only: constants are arguments).
  std::string kernel_source() const;
  // sums of more than max_unrolled terms as loops; *terms = the terms of all sums
  std::string kernel_source(int max_unrolled, long* terms) const;
  std::vector<std::int64_t> kernel_key() const;       // what the source depends on (kernel_for)

  // Σ_k c[k] dt^k by Horner.
  static double horner(const double* c, int degree, double dt) {
    double s = c[degree];
    for (int k = degree - 1; k >= 0; --k) s = s * dt + c[k];
    return s;
  }

 private:
  void close_states(int k);  // x_i[k+1] = (dx_i/dt)[k] / (k+1)
  void link();
  void compute_degrees();
  TaylorStatus resolve_lagged();  // the fixed-point sweeps of a one-sided √
  double lagged_sqrt(std::int32_t id, const double* a, const double* y, int k) const;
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
  std::vector<int> deg_;                // degree bound of every node
  // The program with its coefficient pointers resolved (rebuilt by set_order): the per-node
  // overhead of a pass (index arithmetic, node lookup) dominated the cost at orders ≤ 30.
  template <class T>
  struct InstrT {
    Op op;
    std::int32_t id;
    T* y;
    const T* a;
    const T* b;
    const T* w;
    double c;
    int dy, da, db, dw;  // degree bounds of the node and of its arguments (unbounded() if none)
    // fused unary operations applied to the value, in order, before it is stored (header)
    static constexpr int max_post = 3;
    int npost;
    Op post_op[max_post];
    double post_c[max_post];
  };
  using Instr = InstrT<double>;
  // The live operation nodes in evaluation order, after fusion; `store[i]` is the node whose
  // storage the i-th one writes (itself, or the last unary operation fused into it).
  struct Fused {
    std::int32_t id, store;
    int npost;
    Op post_op[Instr::max_post];
    double post_c[Instr::max_post];
    std::int32_t post_id[Instr::max_post];  // the fused nodes (their constants: update_constants)
  };
  std::vector<Fused> fused_;
  void fuse();
  template <class T>
  static T post(const InstrT<T>& n, int k, T v);
  template <class T>
  TaylorStatus run_pass(int k, const std::vector<InstrT<T>>& program);  // every instruction at order k
  template <class T, int KC>
  TaylorStatus run_pass_at(int k, const std::vector<InstrT<T>>& program);
  template <class T>
  TaylorStatus transcendental(const InstrT<T>& n, int k);  // pow, exp, log, sin, …: one node at order k
  // double passes up to this order have a compile-time order (taylor_tape.cpp, run_pass())
  static constexpr int kMaxUnrolledOrder = 12;
  // extended-precision low orders (expand_extended)
  int ext_order_ = -1;
  std::vector<long double> ext_coef_;
  std::vector<InstrT<long double>> ext_instr_;
  void link_extended(int L);
  template <class T>
  void build_program(T* base, std::size_t stride, std::vector<InstrT<T>>& out) const;
  template <class T>
  void write_constants(T* base, std::size_t stride) const;
  std::vector<Instr> instr_;
  // compiled kernel (set_compiled)
  bool compiled_ = false;
  int (*kernel_)(double*, const double*) = nullptr;
  int kernel_order_ = -1;
  std::vector<double> kernel_q_;  // its instruction constants
  std::string kernel_error_;
  void write_kernel_constants();
  bool run_kernel();  // true: all orders done by the kernel
  double t0_ = 0.0;
  bool complete_ = false;
  std::int32_t failed_node_ = -1;
  // one-sided square roots: lag_[node] = 0 normal, −1 zero of unknown order, m > 0 known
  bool one_sided_sqrt_ = true;
  int sweeps_ = 1;
  int extra_passes_ = 0;
  std::vector<int> lag_;
  bool lag_set_ = false;  // some lag_ entry is not 0
  std::vector<std::int32_t> lagged_;  // capacity reserved at construction: no allocation per step
  std::vector<double> prev_states_;   // state coefficients of the previous sweep
};

}  // namespace trajopt::taylor
